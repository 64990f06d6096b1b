"""The linearised solver: paper Eq. (5)-(6), exact piecewise sinh/cosh solution (see _linear_kernel)."""

from __future__ import annotations

import numpy as np

from rockassess import RockassessError, Solver
from rockassess.simulate import forcing_of

from ._linear_kernel import run_batch_linear
from .exact import check_tolerances, outputs


class LinearSolver(Solver):
    """Piecewise-linearised rocking (paper Eq. 5) for slender blocks, solved exactly between nodes."""

    name = "linear"
    options = {"rest_tol": 1e-8, "max_steps": 5_000_000, "nodes_per_period": 512}
    """rest_tol: post-impact |omega| below rest_tol * p * theta_c puts the block at rest;
    max_steps: bound on sub-intervals per block; nodes_per_period: pulse forcing node density."""

    @staticmethod
    def uplift_acceleration(theta_c):
        """The linearised model lifts off at |a_g| = theta_c g."""
        return np.asarray(theta_c, dtype=float)

    def solve(self, blocks, excitation, scale, t_eval, rest_tol=1e-8, max_steps=5_000_000,
              nodes_per_period=512):
        check_tolerances(self.name, 1e-10, 1e-12, rest_tol, max_steps)
        forcing = forcing_of(excitation, nodes_per_period, degree=3)
        if forcing.degree > 3:
            raise RockassessError(f"{self.name}: needs a forcing of degree 3 at most, got {forcing.degree}")
        forcing = forcing.padded(3)
        t_out = np.empty(0) if t_eval is None else t_eval
        raw = run_batch_linear(blocks.theta_c, blocks.p, blocks.r, np.asarray(scale, float),
                               forcing.t, forcing.c, forcing.peak, forcing.bound,
                               float(rest_tol), int(max_steps), t_out)
        return outputs(blocks, raw, t_eval)
