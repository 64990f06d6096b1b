"""The exact solver: paper Eq. (2) with Eq. (3), adaptive DOP853 in numba (see _exact_kernel)."""

from __future__ import annotations

import numpy as np

from rockassess import RockassessError, Solver
from rockassess.simulate import forcing_of

from ._exact_kernel import run_batch


def check_tolerances(name: str, rtol: float, atol: float, rest_tol: float, max_steps: int):
    """Shared checks of accuracy options, with the reason in the message."""
    if not (1e-14 <= rtol <= 1e-2):
        raise RockassessError(f"{name}: rtol must lie in [1e-14, 1e-2], got {rtol!r}")
    if not (0 < atol <= 1e-2):
        raise RockassessError(f"{name}: atol must lie in (0, 1e-2], got {atol!r}")
    if not (0 <= rest_tol < 1e-2):
        raise RockassessError(f"{name}: rest_tol must lie in [0, 1e-2), got {rest_tol!r}")
    if int(max_steps) < 1:
        raise RockassessError(f"{name}: max_steps must be at least 1, got {max_steps!r}")


def outputs(blocks, raw, t_eval) -> dict:
    """Kernel tuple -> the solver contract's dict of arrays."""
    overturned, mode, impacts, umax, t_up, t_ov, status, steps, t_quiet, th, om = raw
    out = dict(overturned=overturned, mode=mode, impacts=impacts,
               theta_max_ratio=umax / blocks.theta_c, t_uplift=t_up, t_overturn=t_ov,
               status=status, steps=steps, t_quiet=t_quiet)
    if t_eval is not None:
        out.update(theta=th, omega=om, t=t_eval)
    return out


class ExactSolver(Solver):
    """Exact nonlinear rocking (paper Eqs. 2-3): adaptive Dormand-Prince 8(5,3), events to machine precision."""

    name = "exact"
    options = {"rtol": 1e-10, "atol": 1e-14, "rest_tol": 1e-8, "max_steps": 5_000_000,
               "nodes_per_period": 16, "degree": 9}
    """rtol/atol: step error tolerances on theta/theta_c and omega/(p theta_c);
    rest_tol: post-impact |omega| below rest_tol * p * theta_c puts the block at rest;
    max_steps: bound on steps per block; nodes_per_period and degree: a pulse's forcing
    segments per period and their polynomial degree (16 x degree 9: within 1e-13 of the pulse)."""

    def solve(self, blocks, excitation, scale, t_eval, rtol=1e-10, atol=1e-14, rest_tol=1e-8,
              max_steps=5_000_000, nodes_per_period=16, degree=9):
        check_tolerances(self.name, rtol, atol, rest_tol, max_steps)
        forcing = forcing_of(excitation, nodes_per_period, degree)
        t_out = np.empty(0) if t_eval is None else t_eval
        raw = run_batch(blocks.theta_c, blocks.p, blocks.r, np.asarray(scale, float),
                        forcing.t, forcing.c, forcing.peak, forcing.bound, float(rtol), float(atol),
                        float(rest_tol), int(max_steps), t_out)
        return outputs(blocks, raw, t_eval)
