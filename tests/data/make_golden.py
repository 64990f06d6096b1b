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
from rockassess.block import Blocks
from rockassess.maps import grid_blocks

HERE = Path(__file__).resolve().parent
FIELDS = ("overturned", "impacts", "theta_max_ratio", "t_uplift", "t_overturn", "steps", "t_quiet",
          "friction_ratio")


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
