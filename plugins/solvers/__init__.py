"""Built-in rocking solvers; numba kernels live beside the plugin that owns them."""
