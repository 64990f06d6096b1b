"""The first minute: on a fresh numba cache every compile is announced, with its time on this kind
of machine, before the work; one compiled kernel serves the options (a vertical compiles nothing
more); `rockassess cache info` lists the compiled kernels and `rockassess compile` compiles them
ahead of time."""

import json
import os
import subprocess
import sys

import pytest

SIMULATE = [
    "simulate",
    "--pulse",
    "ricker",
    "--amplitude",
    "0.5",
    "--frequency",
    "1.0",
    "--b",
    "0.2",
    "--h",
    "1.0",
]


SIGNATURES = """
import json
from rockassess_plugins.solvers._exact_kernel import compile_groups
one = all(
    {key[0] for key in d._cache._cache_file._load_index()} == {tuple(sig)}
    for group in compile_groups() for d, sig in group
)
print(json.dumps({"one": one}))
"""


@pytest.mark.slow
def test_every_compile_is_announced_before_the_work(tmp_path):
    env = {
        **os.environ,
        "NUMBA_CACHE_DIR": str(tmp_path / "numba"),
        "ROCKASSESS_CACHE": str(tmp_path / "cache"),
    }

    def cli(*args):
        done = subprocess.run(
            [sys.executable, "-m", "rockassess.cli", *args],
            env=env,
            capture_output=True,
            text=True,
            timeout=600,
        )
        assert done.returncode == 0, done.stderr[-2000:]
        return done

    def kernels():
        return json.loads(cli("cache", "info", "--json").stdout)["kernels"]

    assert kernels() == {
        "exact": {"compiled": False, "compile_estimate_s": 18.0},
        "linear": {"compiled": False, "compile_estimate_s": 7.0},
    }
    first = cli(*SIMULATE)
    said = first.stderr.splitlines()
    assert said[0] == "compiling the exact solver (first run only; about 18 s on 2 cores)..."
    assert any(line.startswith("compiled in ") for line in said[1:])
    assert "OVERTURNS" in first.stdout or "survives" in first.stdout
    # the helpers compiled the very specializations the kernel links: each is cached once
    loaded = subprocess.run(
        [sys.executable, "-c", SIGNATURES], env=env, capture_output=True, text=True, timeout=600
    )
    assert loaded.returncode == 0, loaded.stderr[-2000:]
    assert json.loads(loaded.stdout) == {"one": True}
    vertical = cli(*SIMULATE, "--vertical", "0.2")  # the same kernel: nothing more to compile
    assert "compiling" not in vertical.stderr and vertical.stdout != first.stdout
    assert kernels()["exact"]["compiled"] and not kernels()["linear"]["compiled"]
    ahead = cli("compile", "--all")
    assert "compiling the linear solver (first run only; about 7 s on 2 cores)..." in ahead.stderr
    assert "compiling the exact solver" not in ahead.stderr  # already compiled
    assert ahead.stdout.splitlines() == ["exact: compiled", "linear: compiled"]
    assert all(k["compiled"] for k in kernels().values())
