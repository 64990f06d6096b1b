"""Shipped models (installed as ``rockassess_models``): ONNX networks, model cards, paper weights."""

from pathlib import Path

HERE = Path(__file__).resolve().parent


def path(name: str) -> Path:
    """Absolute path of a file shipped in models/."""
    return HERE / name
