"""The package version (one place, importable without the rest of the package)."""

__version__ = "0.3.0"
