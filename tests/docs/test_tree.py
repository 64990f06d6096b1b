"""The tree itself: ruff-clean and formatted, the vendored DOP853 tableau scipy's own, and an
import of rockassess that imports nothing heavy."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import script

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "records" / "synthetic_ricker.mseed"


def test_the_tree_is_ruff_clean():
    ruff = script("ruff")
    if ruff is None:
        pytest.skip("ruff is not installed (it comes with the test extra)")
    out = subprocess.run([ruff, "check", str(ROOT)], capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 0, out.stdout[-3000:]
    # and formatted by ruff's formatter: `ruff format .` before a commit
    out = subprocess.run([ruff, "format", "--check", str(ROOT)], capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 0, out.stdout[-3000:]


def test_the_vendored_dop853_tableau_is_scipys():
    from rockassess_plugins.solvers import _dop853_tableau as t
    from scipy.integrate._ivp import dop853_coefficients as d

    n = d.N_STAGES
    assert n == t.STAGES
    for ours, theirs in ((t.A, d.A[:n, :n]), (t.B, d.B), (t.C, d.C[:n]), (t.E3, d.E3), (t.E5, d.E5)):
        np.testing.assert_array_equal(ours, theirs)


def test_import_is_lazy():
    code = "import sys, rockassess; print('scipy' in sys.modules, 'numba' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]
