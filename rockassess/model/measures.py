"""The intensity measures, each declared once (as OpenQuake's ``imt.py`` declares its IMTs): its
name, unit, label, OpenQuake IMT, whether it is linear in the record's amplitude, and where its
value comes from (a key of ``io.processing.intensity_measures`` times a factor, or the response
spectrum for sa:T). The fragility analysis, its tables and figures, the NRML export and the
CLI's help read this table: adding an IM is one entry here.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass


def _per_tan_alpha(values, theta_c, p):
    """PGA / (g tan alpha): the record's PGA over each block's uplift acceleration."""
    import numpy as np

    return values / np.tan(theta_c)


def _pgv_star(values, theta_c, p):
    """PGV p / (g tan alpha), Dimitrakopoulos & Paraskeva (2015)."""
    import numpy as np

    from ..constants import G

    return values * p / (G * np.tan(theta_c))


def _star_pga_to_physical(theta_c, p):
    return math.tan(theta_c)


def _star_pgv_to_physical(theta_c, p):
    from ..constants import G

    return G * math.tan(theta_c) / p


@dataclass(frozen=True)
class Measure:
    """One intensity measure: what it is, in which unit, and how it is computed.

    ``source`` names where the record's value comes from: a key of
    ``io.processing.intensity_measures`` (times ``source_factor``, to ``unit``), or
    ``"response_spectrum"`` (Sa at the period T, g); ``per_block(values, theta_c, p)``, for the
    dimensionless measures, turns it into each block's; ``to_physical(theta_c, p)``
    turns a block's value back into ``openquake_imt``'s physical quantity (for the export);
    ``openquake_factor`` turns ``unit`` into OpenQuake's unit of that IMT.
    """

    name: str
    unit: str
    description: str
    label: str
    openquake_imt: str
    openquake_factor: float
    linear: bool
    source: str
    source_factor: float = 1.0
    parameter: str | None = None
    per_block: Callable | None = None
    to_physical: Callable | None = None

    def label_of(self, period_s: float | None = None) -> str:
        """The measure written out with its unit: 'PGA (g)', 'Sa(1 s, 5 % damped) (g)'."""
        return self.label.format(T=f"{period_s:g}" if period_s is not None else "T") + f" ({self.unit})"

    def imt_of(self, period_s: float | None = None) -> str:
        """Its OpenQuake IMT: 'PGA', 'SA(1.0)'."""
        return self.openquake_imt.format(T=float(period_s) if period_s is not None else "T")


MEASURES = {
    m.name: m
    for m in (
        Measure("pga", "g", "peak ground acceleration", "PGA", "PGA", 1.0, True, "pga_g"),
        Measure("pgv", "m/s", "peak ground velocity", "PGV", "PGV", 100.0, True, "pgv_cm_s", 0.01),
        Measure("pgd", "m", "peak ground displacement", "PGD", "PGD", 100.0, True, "pgd_cm", 0.01),
        Measure(
            "sa",
            "g",
            "5 %-damped pseudo-spectral acceleration at period T (eqsig, Nigam & Jennings), as sa:T",
            "Sa({T} s, 5 % damped)",
            "SA({T})",
            1.0,
            True,
            "response_spectrum",
            parameter="T",
        ),
        Measure(
            "pga-star",
            "-",
            "PGA / (g tan alpha), Dimitrakopoulos & Paraskeva (2015)",
            "PGA / (g tan theta_c)",
            "PGA",
            1.0,
            True,
            "pga_g",
            per_block=_per_tan_alpha,
            to_physical=_star_pga_to_physical,
        ),
        Measure(
            "pgv-star",
            "-",
            "PGV p / (g tan alpha), Dimitrakopoulos & Paraskeva (2015)",
            "PGV p / (g tan theta_c)",
            "PGV",
            100.0,
            True,
            "pgv_cm_s",
            0.01,
            per_block=_pgv_star,
            to_physical=_star_pgv_to_physical,
        ),
    )
}


def names_help() -> str:
    """The measures as the CLI's --im help lists them: 'pga (g), pgv (m/s), ..., sa:T (g, ...)'."""
    parts = []
    for m in MEASURES.values():
        written = f"{m.name}:{m.parameter}" if m.parameter else m.name
        parts.append(f"{written} ({m.unit if m.unit != '-' else 'dimensionless'}: {m.description})")
    return "; ".join(parts)


__all__ = ["MEASURES", "Measure", "names_help"]
