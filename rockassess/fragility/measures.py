"""What a fragility analysis measures and names: the intensity measures (all linear in the
record's amplitude), the limit states and whether a case reaches one, and a block's id as an
OpenQuake taxonomy."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import RockassessError
from ..model.block import Blocks
from ..model.measures import MEASURES, Measure

#: Intensity measures: name -> (unit, description), read from their declarations (model.measures).
IMS = {name: (m.unit, m.description) for name, m in MEASURES.items()}
DEFAULT_THRESHOLDS = (0.1, 0.5, 1.0)


@dataclass(frozen=True)
class IntensityMeasure:
    """An IM by name ('pga', 'pgv', 'pgd', 'sa:T', 'pga-star', 'pgv-star') and its unit."""

    name: str
    period_s: float | None = None

    @classmethod
    def parse(cls, text: str) -> IntensityMeasure:
        key, _, value = text.strip().lower().partition(":")
        if key not in MEASURES:
            written = [f"{k}:{m.parameter}" if m.parameter else k for k, m in MEASURES.items()]
            raise RockassessError(f"--im must be one of {', '.join(written)}; got {text!r}")
        if MEASURES[key].parameter:  # a period T (s): sa:T
            try:
                period = float(value)
            except ValueError:
                period = float("nan")
            if not (math.isfinite(period) and 0.01 <= period <= 20):
                raise RockassessError(f"--im {key}:T needs a period T in [0.01, 20] s, got {text!r}")
            return cls(key, period)
        if value:
            raise RockassessError(f"--im {key} takes no parameter, got {text!r}")
        return cls(key)

    @property
    def label(self) -> str:
        return f"{self.name}:{self.period_s:g}" if self.period_s is not None else self.name

    @property
    def measure(self) -> Measure:
        """Its declaration: unit, label, OpenQuake IMT, how it is computed."""
        return MEASURES[self.name]

    @property
    def unit(self) -> str:
        return self.measure.unit

    def of(self, record, blocks: Blocks) -> np.ndarray:
        """The record's IM for each block (the same for all but the dimensionless ones)."""
        m = self.measure
        if m.source == "response_spectrum":
            from ..io.response import pseudo_acceleration_g

            value = float(pseudo_acceleration_g(record, [self.period_s])[0])
        else:
            from ..io.processing import intensity_measures

            value = float(intensity_measures(record)[m.source]) * m.source_factor
        out = np.full(len(blocks), value)
        return m.per_block(out, blocks.theta_c, blocks.p) if m.per_block else out


def limit_state_names(thresholds=DEFAULT_THRESHOLDS) -> list[str]:
    """'theta>x' for each rocking exceedance, then 'overturn'."""
    return [f"theta>{x:g}" for x in thresholds] + ["overturn"]


def outcome(overturned: np.ndarray, theta_ratio: np.ndarray, name: str) -> np.ndarray:
    """Whether each case reaches the limit state: overturning, or theta_max/theta_c > x."""
    if name == "overturn":
        return np.asarray(overturned, bool)
    x = float(name.split(">", 1)[1])
    return np.asarray(overturned, bool) | (np.asarray(theta_ratio) > x)


def taxonomy_id(name: str) -> str:
    """A block's name as an OpenQuake taxonomy: printable ASCII, no spaces (runs of them become
    '_'), no quotes or '#' ('transformer T1' -> 'transformer_T1')."""
    import re
    import unicodedata

    ascii_name = unicodedata.normalize("NFKD", name).encode("ascii", "ignore").decode()
    return re.sub(r"[^!$-&(-~]+", "_", ascii_name).strip("_") or "block"


def check_fragility_gate(condition, thresholds) -> None:
    """A fragility --fail-on that names a limit state the analysis will not fit is refused before
    any work (``thresholds``: the rocking limit states theta_max/theta_c > x asked for)."""
    if condition is None:
        return
    names = limit_state_names(thresholds)
    ls = condition.limit_state
    if ls not in names and not (ls.startswith("theta>") and _same_threshold(ls, thresholds)):
        raise RockassessError(
            f"--fail-on names limit state {ls!r}; this analysis fits {', '.join(names)} "
            "(add its threshold to --thresholds)"
        )


def _same_threshold(name: str, thresholds) -> bool:
    try:
        x = float(name.partition(">")[2])
    except ValueError:
        return False
    return any(abs(x - t) <= 1e-12 * max(1.0, abs(t)) for t in thresholds)


__all__ = [
    "check_fragility_gate",
    "DEFAULT_THRESHOLDS",
    "IMS",
    "IntensityMeasure",
    "limit_state_names",
    "outcome",
    "taxonomy_id",
]
