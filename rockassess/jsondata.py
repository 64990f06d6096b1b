"""JSON-ready data, at the base of every layer: numpy values as Python ones, each non-finite number
as null with its JSON pointer, and strict JSON text (no NaN, no Infinity)."""

from __future__ import annotations

import json
import math

import numpy as np


def plain(obj, nulls: dict | None = None, where: str = ""):
    """JSON-ready data: numpy values as Python ones, keys starting with '_' dropped, and each
    non-finite number as null, its JSON pointer and reason ('NaN', 'Infinity') put in ``nulls``."""
    if isinstance(obj, dict):
        return {k: plain(v, nulls, f"{where}/{k}") for k, v in obj.items() if not str(k).startswith("_")}
    if isinstance(obj, (list, tuple)):
        return [plain(v, nulls, f"{where}/{i}") for i, v in enumerate(obj)]
    if isinstance(obj, np.generic):
        return plain(obj.item(), nulls, where)
    if isinstance(obj, np.ndarray):
        return plain(obj.tolist(), nulls, where)
    if isinstance(obj, float) and not math.isfinite(obj):
        if nulls is not None:
            nulls[where] = "NaN" if math.isnan(obj) else ("Infinity" if obj > 0 else "-Infinity")
        return None
    return obj


def dumps(data, **kwargs) -> str:
    """Strict JSON (no NaN or Infinity: a non-finite number is a bug here, not output)."""
    return json.dumps(data, allow_nan=False, **kwargs)


__all__ = ["dumps", "plain"]
