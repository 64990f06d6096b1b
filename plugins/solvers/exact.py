"""The exact solver: paper Eq. (2) with Eq. (3), adaptive DOP853 in numba (see _exact_kernel)."""

from __future__ import annotations

from rockassess.plugin import Capabilities, Solver, forcing_of

from .common import KERNEL_AT_REST, check_tolerances, compile_on_cores, kernel_cached, run_kernel


class ExactSolver(Solver):
    """Exact nonlinear rocking (paper Eqs. 2-3): adaptive Dormand-Prince 8(5,3), events located
    to machine precision."""

    name = "exact"
    capabilities = Capabilities(
        excitations=("pulse", "record", "forcing"),
        time_history=True,
        vertical=True,
        uplift="tan(theta_c)",
    )
    at_rest = KERNEL_AT_REST
    compile_estimate_s = 18.0  # measured: benchmarks/results/evaluate.md (rockassess compile exact)
    options = {
        "rtol": 1e-10,
        "atol": 1e-14,
        "rest_tol": 1e-8,
        "max_steps": 5_000_000,
        "nodes_per_period": 16,
        "degree": 9,
        "series_cycles": True,
    }
    """rtol/atol: step error tolerances on theta/theta_c and omega/(p theta_c);
    rest_tol: post-impact |omega| below rest_tol * p * theta_c puts the block at rest;
    max_steps: bound on steps per block; nodes_per_period and degree: a pulse's forcing
    segments per period and their polynomial degree (16 x degree 9: within 1e-13 of the pulse);
    series_cycles: take each concave arc of the motion (gravity and ground pulling back: the
    chatter between impacts, the small rocking after the shaking) to the next impact or
    forcing node by the Taylor series of Eq. (2) where it converges, else by steps (on a
    pulse's smooth segments only the cycles after an impact); False: steps only."""

    def compiled(self) -> bool:
        from ._exact_kernel import run_batch  # numba: imported where used

        return kernel_cached(run_batch)

    def compile(self) -> None:
        compile_on_cores("_exact_kernel")

    def solve(
        self,
        blocks,
        excitation,
        scale,
        t_eval,
        rtol=1e-10,
        atol=1e-14,
        rest_tol=1e-8,
        max_steps=5_000_000,
        nodes_per_period=16,
        degree=9,
        series_cycles=True,
        vertical=None,
    ):
        from ._exact_kernel import run_batch

        check_tolerances(self.name, rtol, atol, rest_tol, max_steps)
        forcing = forcing_of(excitation, nodes_per_period, degree)
        return run_kernel(
            run_batch,
            blocks,
            forcing,
            scale,
            t_eval,
            float(rtol),
            float(atol),
            float(rest_tol),
            int(max_steps),
            bool(series_cycles),
            vertical=vertical,
        )
