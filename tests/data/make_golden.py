"""Write golden_kernels.npz: the exact and linear kernels' outputs on fixed cases, as they were
before vertical acceleration was added (commit d71327d), so that test_vertical can check that a
forcing without a vertical part gives bit-identical results. The exact solver runs with
``series_cycles=False`` (every rocking cycle by DOP853 steps, as then); the series cycles, added
later, are checked against that path in test_exact_series. Run from the repository root:
python tests/data/make_golden.py (only to re-baseline deliberately)."""

from pathlib import Path

import llvmlite.binding as llvm
import numba
import numpy as np

import rockassess as ra
from rockassess.dynamics.maps import grid_blocks
from rockassess.model.block import Blocks

HERE = Path(__file__).resolve().parent
FIELDS = (
    "overturned",
    "impacts",
    "theta_max_ratio",
    "t_uplift",
    "t_overturn",
    "steps",
    "t_quiet",
    "friction_ratio",
)

# How far another toolchain (CPU, numba, LLVM: fused multiply-adds, vectorised libm) may move each
# value, on the blocks where the last digits are not determined by the physics:
# - Exactly equal everywhere: the verdicts (``overturned``) and the counts (``impacts``, ``steps``).
# - 1e-12 relative (the last few digits) for every value of a block that did not impact: its motion
#   is one smooth arc, and ``t_uplift`` of every block (fixed before any rocking).
# - Blocks that impacted (``impacts > 0``): their later motion, and so ``theta_max_ratio``,
#   ``t_overturn``, ``t_quiet``, ``friction_ratio`` and the histories, carries each step's rounding
#   through every impact, and a chatter of small impacts near upright amplifies it. The solver's
#   error control holds each step's local error below ``rtol`` (relative, 1e-10 for the exact
#   solver, the linear one is exact between samples: its steps are its own rounding, 1e-12); a
#   different rounding of one step is a perturbation below that bound, and over the block's
#   ``steps`` steps they add up to at most ``rtol * steps``: that is the tolerance (1.5e-7 for the
#   record's median block of 1,500 steps). Seen on another machine: 4 of 144 ``theta_max_ratio``
#   of the exact record map off by up to 9e-8 relative, the verdicts identical.
# - ``friction_ratio``, the largest |H|/V over the step ends, is ill-conditioned where the normal
#   force V nears 0 (the pivot's reaction while the block is thrown up): there a rounding of H
#   and V moves the ratio by far more than their own last digits. FRICTION_RTOL bounds it on
#   every block: on an AMD EPYC (znver3) against the file's rocketlake, 11 of 144 ricker blocks
#   moved by up to 4.9e-7 relative while their theta_max_ratio agreed to 3e-14.
# - The linearised solver's chatter: once a block rocks in small impacts near upright, whether
#   one more impact happens before it comes to rest (rest_tol) is decided by the last digits, so
#   on another toolchain an impacted block may count a few impacts (and steps) more or fewer:
#   within CHATTER_COUNT_RTOL, or 3; its other values then move by what those impacts change,
#   within CHATTER_RTOL. On an AMD EPYC (znver3): 12 of 144 record blocks off by up to 18 of
#   about 1,200 impacts (1.5 %), t_overturn up to 5.9e-4 relative; 7 ricker blocks by up to 3
#   impacts. The exact solver's counts stay identical; both solvers' verdicts do everywhere.
STEP_RTOL = {"exact": 1e-10, "linear": 1e-12}
FRICTION_RTOL = 1e-6
CHATTER_COUNT_RTOL, CHATTER_RTOL = 0.05, 1e-3
ROUNDING_RTOL = 1e-12
EXACT_FIELDS = ("overturned", "impacts", "steps")


def tolerance(name: str, key: str, golden) -> np.ndarray | None:
    """The relative tolerance of each block's ``key`` in case ``name`` on another toolchain
    (None: exactly equal), as documented above."""
    solver = name.split("-")[0]
    chatter = solver == "linear"
    if key == "overturned" or (key in EXACT_FIELDS and not chatter):
        return None
    impacts, steps = golden[f"{name}/impacts"], golden[f"{name}/steps"]
    if key in EXACT_FIELDS:  # the linearised solver's counts: an impacted block's chatter
        count = golden[f"{name}/{key}"]
        return np.where(impacts > 0, np.maximum(CHATTER_COUNT_RTOL, 3 / np.maximum(count, 1)), 0.0)
    if key == "t_uplift":
        return np.full(impacts.shape, ROUNDING_RTOL)
    if key == "friction_ratio":
        return np.full(impacts.shape, FRICTION_RTOL)
    per_block = np.where(impacts > 0, np.maximum(STEP_RTOL[solver] * steps, ROUNDING_RTOL), ROUNDING_RTOL)
    if chatter:
        per_block = np.where(impacts > 0, np.maximum(per_block, CHATTER_RTOL), per_block)
    if key in ("theta", "omega"):  # histories: one row per block, the block's tolerance along it
        return np.broadcast_to(
            per_block.reshape(-1, *([1] * (golden[f"{name}/{key}"].ndim - 1))), golden[f"{name}/{key}"].shape
        )
    return per_block


def cases():
    """(name, blocks, excitation, solver, t_eval) of the golden set."""
    rec = ra.read_record(HERE.parents[1] / "records" / "synthetic_ricker.mseed", component="E")[0]
    blocks = grid_blocks(np.linspace(2, 12, 12), np.linspace(0.1, 1.0, 12))
    ricker = ra.pulse("ricker", 0.4, 1.5)
    cosine = ra.pulse("cosine", 0.5, 2.0)
    few = Blocks(np.array([0.15, 0.25]), np.array([2.0, 3.0]), np.array([0.9, 0.8]))
    t = np.linspace(0.0, 4.0, 81)
    for solver in ("exact", "linear"):
        yield f"{solver}-record", blocks, rec, solver, None
        yield f"{solver}-ricker", blocks, ricker, solver, None
        yield f"{solver}-cosine-history", few, cosine, solver, t


def options(solver):
    """The solver options of the golden runs: the step path the file was written with."""
    return {"series_cycles": False} if solver == "exact" else {}


def outputs(res, with_history):
    out = {k: np.asarray(res[k], float) for k in FIELDS if k in res}
    if with_history:
        out["theta"], out["omega"] = np.asarray(res["theta"]), np.asarray(res["omega"])
    return out


def main():
    data = {"numba": np.array(numba.__version__), "cpu": np.array(llvm.get_host_cpu_name())}
    for name, blocks, exc, solver, t in cases():
        res = ra.simulate(blocks, exc, solver, t_eval=t, **options(solver))
        for key, value in outputs(res, t is not None).items():
            data[f"{name}/{key}"] = value
    np.savez_compressed(HERE / "golden_kernels.npz", **data)


if __name__ == "__main__":
    main()
