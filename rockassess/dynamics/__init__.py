"""Rocking dynamics: simulate() and the solver contract, risk maps, overturning and rotation
spectra."""
