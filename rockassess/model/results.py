"""Plain result objects (attribute access over a dict), as scipy's OptimizeResult."""

from __future__ import annotations

from typing import TypeVar

import numpy as np


def mode_label(code: int):
    """'none' (did not overturn), 'no-impact' (overturned before any impact), or the impact count."""
    code = int(code)
    if code < 0:
        return "none"
    return "no-impact" if code == 0 else code


class Result(dict):
    """A dict whose keys are also attributes; what `simulate` and the spectra return."""

    def __getattr__(self, name):
        try:
            return self[name]
        except KeyError:
            raise AttributeError(name) from None

    def __setattr__(self, name, value):
        self[name] = value

    def __dir__(self):
        return list(self.keys())

    def __repr__(self):
        width = max(map(len, self)) if self else 0
        lines = []
        for key, value in self.items():
            if isinstance(value, np.ndarray) and value.size > 6:
                text = f"array(shape={value.shape}, dtype={value.dtype})"
            else:
                text = repr(value)
            lines.append(f"{key.rjust(width)}: {text}")
        return "\n".join(lines)


_D = TypeVar("_D", bound=dict)


def squeeze(result: _D, keep=()) -> _D:
    """A one-block batch's result as scalars: arrays whose first axis has length 1 lose it
    (in place; the keys in ``keep`` stay as they are)."""
    for key, value in list(result.items()):
        if key not in keep and isinstance(value, np.ndarray) and value.ndim >= 1 and value.shape[0] == 1:
            first = value[0]
            result[key] = first.item() if isinstance(first, np.generic) else first
    return result
