"""What a fragility analysis measures and names: the intensity measures (all linear in the
record's amplitude), the limit states and whether a case reaches one, and a block's id as an
OpenQuake taxonomy."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..constants import G
from ..errors import RockassessError
from ..model.block import Blocks

#: Intensity measures: name -> (unit, description). All are linear in the record's amplitude.
IMS = {
    "pga": ("g", "peak ground acceleration"),
    "pgv": ("m/s", "peak ground velocity"),
    "pgd": ("m", "peak ground displacement"),
    "sa": ("g", "5 %-damped pseudo-spectral acceleration at period T (eqsig, Nigam & Jennings), as sa:T"),
    "pga-star": ("-", "PGA / (g tan alpha), Dimitrakopoulos & Paraskeva (2015)"),
    "pgv-star": ("-", "PGV p / (g tan alpha), Dimitrakopoulos & Paraskeva (2015)"),
}
DEFAULT_THRESHOLDS = (0.1, 0.5, 1.0)


@dataclass(frozen=True)
class IntensityMeasure:
    """An IM by name ('pga', 'pgv', 'pgd', 'sa:T', 'pga-star', 'pgv-star') and its unit."""

    name: str
    period_s: float | None = None

    @classmethod
    def parse(cls, text: str) -> IntensityMeasure:
        key, _, value = text.strip().lower().partition(":")
        if key not in IMS:
            raise RockassessError(
                f"--im must be one of {', '.join(k if k != 'sa' else 'sa:T' for k in IMS)}; got {text!r}"
            )
        if key == "sa":
            try:
                period = float(value)
            except ValueError:
                period = float("nan")
            if not (math.isfinite(period) and 0.01 <= period <= 20):
                raise RockassessError(f"--im sa:T needs a period T in [0.01, 20] s, got {text!r}")
            return cls("sa", period)
        if value:
            raise RockassessError(f"--im {key} takes no parameter, got {text!r}")
        return cls(key)

    @property
    def label(self) -> str:
        return f"sa:{self.period_s:g}" if self.name == "sa" else self.name

    @property
    def unit(self) -> str:
        return IMS[self.name][0]

    def of(self, record, blocks: Blocks) -> np.ndarray:
        """The record's IM for each block (the same for all but the dimensionless ones)."""
        from ..io.processing import intensity_measures

        if self.name == "sa":
            from ..io.response import pseudo_acceleration_g

            value = float(pseudo_acceleration_g(record, [self.period_s])[0])
        else:
            ims = intensity_measures(record)
            value = {
                "pga": record.pga_g,
                "pga-star": record.pga_g,
                "pgv": ims["pgv_cm_s"] / 100,
                "pgv-star": ims["pgv_cm_s"] / 100,
                "pgd": ims["pgd_cm"] / 100,
            }[self.name]
        out = np.full(len(blocks), value)
        if self.name == "pga-star":
            out = out / np.tan(blocks.theta_c)
        elif self.name == "pgv-star":
            out = out * blocks.p / (G * np.tan(blocks.theta_c))
        return out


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
    ls = condition[0]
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
