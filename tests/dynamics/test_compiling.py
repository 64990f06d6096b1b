"""Compiling on every core: the helpers compile exactly the specializations the exact kernel
calls (else their work is lost and the kernel compiles its own), and a helper that fails costs
only the time it would have saved."""

import sys

import pytest
from rockassess_plugins.solvers import _exact_kernel, _linear_kernel
from rockassess_plugins.solvers.compiling import compile_kernel

import rockassess as ra

KERNELS = {"exact": _exact_kernel, "linear": _linear_kernel}


def _cached_signatures(dispatcher) -> set:
    """The argument types numba's on-disk cache holds compiled code for (fresh entries only)."""
    return {key[0] for key in dispatcher._cache._cache_file._load_index()}


@pytest.mark.parametrize("solver", ["exact", "linear"])
def test_the_helpers_compile_what_the_kernel_calls(solver):
    res = ra.simulate(ra.Block(0.2, 1.0), ra.pulse("ricker", 0.5, 1.0), solver)  # compiled, or loaded
    assert res.success
    groups = KERNELS[solver].compile_groups()
    assert len(groups) == 2 and all(groups)
    for group in groups:
        for dispatcher, signature in group:
            # a specialization the kernels asked for (tests/cli/test_compile_announced.py: the
            # only one, in a fresh cache)
            assert tuple(signature) in _cached_signatures(dispatcher), dispatcher.__name__
    entry, signature = KERNELS[solver].compile_entry()
    assert tuple(signature) in _cached_signatures(entry)


KERNEL = """
from numba import njit, types


@njit(cache=True)
def double(x):
    return 2.0 * x


@njit(cache=True)
def triple(x):
    return 3.0 * x


def compile_groups():
    f8 = types.float64
    return (((double, (f8,)),), ((triple, (f8,)),), ((triple, (f8, f8)),))  # the last cannot compile
"""


def test_a_failed_helper_costs_only_time(tmp_path, monkeypatch):
    (tmp_path / "toy_kernel.py").write_text(KERNEL)
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "numba"))
    monkeypatch.setenv("PYTHONPATH", str(tmp_path))  # the helpers import it too
    monkeypatch.syspath_prepend(str(tmp_path))
    from numba.core import config

    monkeypatch.setattr(config, "CACHE_DIR", str(tmp_path / "numba"))
    import toy_kernel

    compile_kernel("toy_kernel", cores=3)  # this process, a helper that succeeds, one that fails
    assert toy_kernel.double.signatures  # compiled here
    assert _cached_signatures(toy_kernel.triple) == {(_f8(),)}  # compiled by the helper
    assert not toy_kernel.triple.signatures  # not here: the first call loads it
    assert toy_kernel.triple(2.0) == 6.0 and toy_kernel.double(2.0) == 4.0
    sys.modules.pop("toy_kernel", None)


def _f8():
    from numba import types

    return types.float64
