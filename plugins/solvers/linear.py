"""The linearised solver: paper Eq. (5)-(6), exact piecewise sinh/cosh solution (see _linear_kernel)."""

from __future__ import annotations

from rockassess.plugin import Capabilities, RockassessError, Solver, forcing_of

from .common import KERNEL_AT_REST, check_tolerances, compile_on_cores, kernel_cached, run_kernel


class LinearSolver(Solver):
    """Piecewise-linearised rocking (paper Eq. 5) for slender blocks, solved exactly between nodes."""

    name = "linear"
    capabilities = Capabilities(
        excitations=("pulse", "record", "forcing"),
        time_history=True,
        vertical=True,  # held constant over each forcing segment
        uplift="theta_c",
    )  # the linearised model lifts off at theta_c g
    at_rest = KERNEL_AT_REST
    compile_estimate_s = 7.0  # measured: benchmarks/results/evaluate.md (rockassess compile linear)
    options = {"rest_tol": 1e-8, "max_steps": 5_000_000, "nodes_per_period": 512}
    """rest_tol: post-impact |omega| below rest_tol * p * theta_c puts the block at rest;
    max_steps: bound on sub-intervals per block; nodes_per_period: pulse forcing node density."""

    def compiled(self) -> bool:
        from ._linear_kernel import run_batch_linear  # numba: imported where used

        return kernel_cached(run_batch_linear)

    def compile(self) -> None:
        compile_on_cores("_linear_kernel")

    def solve(
        self,
        blocks,
        excitation,
        scale,
        t_eval,
        rest_tol=1e-8,
        max_steps=5_000_000,
        nodes_per_period=512,
        vertical=None,
    ):
        from ._linear_kernel import run_batch_linear

        check_tolerances(self.name, 1e-10, 1e-12, rest_tol, max_steps)
        forcing = forcing_of(excitation, nodes_per_period, degree=3)
        if forcing.degree > 3:
            raise RockassessError(f"{self.name}: needs a forcing of degree 3 at most, got {forcing.degree}")
        return run_kernel(
            run_batch_linear,
            blocks,
            forcing.padded(3),
            scale,
            t_eval,
            float(rest_tol),
            int(max_steps),
            vertical=vertical,
            piecewise_constant_vertical=True,
        )
