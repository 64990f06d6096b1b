"""Built-in rocking solvers; numba kernels live beside the plugin that owns them."""

from pathlib import Path

from .numba_cache import ensure_cache_dir

ensure_cache_dir(Path(__file__).resolve().parent)
