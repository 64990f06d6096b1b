"""Benchmarks: work-precision of the solvers against baselines, in one run (`python -m benchmarks`)."""
