"""Equivalent pulses: the kinematic fit, pulse-likeness, the rocking equivalent found against the
exact map."""
