"""The problem's objects: blocks (geometry, alpha_c, p, r), pulses, the piecewise-polynomial
forcing every solver receives, solver results, and fitted fragility curves."""
