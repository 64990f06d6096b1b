"""Hazard curves: annual rates of exceedance of an intensity measure at sites, read from
OpenQuake's hazard-curve CSV (a comment line with ``investigation_time`` and ``imt``, a header
``lon,lat,depth,poe-<iml>,...``, one row per site), OpenQuake's NRML hazard curves, or a plain CSV
of IM level and annual rate of exceedance (a header ``PGA,annual_rate``: the IMT as OpenQuake names
it, in its units: PGA and SA(T) in g, PGV in cm/s, PGD in cm).

A curve that rises, probabilities outside [0, 1], rates below zero or levels out of order are
refused, naming the file, the site and the value. OpenQuake's conversion of a probability of
exceedance in t years to an annual rate, -ln(1 - poe) / t, is kept, poe = 1 included (as the
largest float below 1, flagged)."""

from __future__ import annotations

import dataclasses
import math
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import RockassessError
from ..files import read_text

#: OpenQuake's IMT names (SA(T) with its period).
_IMT = re.compile(r"^(PGA|PGV|PGD|SA\(\s*[0-9.]+\s*\))$")
_NRML = "{http://openquake.org/xmlns/nrml/0.5}"
_GML = "{http://www.opengis.net/gml}"


@dataclass(frozen=True)
class HazardCurve:
    """One site's hazard: IM levels (OpenQuake's unit of ``imt``), their annual rates of
    exceedance (1/yr) and, where the file gives them, the probabilities of exceedance in
    ``investigation_time`` years they came from."""

    site: str
    imt: str
    levels: np.ndarray
    annual_rates: np.ndarray
    poes: np.ndarray | None = None
    investigation_time: float | None = None
    lon: float | None = None
    lat: float | None = None
    flags: tuple[str, ...] = field(default=())


def normal_imt(text: str, where: str) -> str:
    """An IMT as OpenQuake writes it: 'PGA', 'PGV', 'PGD', 'SA(1.0)' (refused otherwise)."""
    t = text.strip().strip("'\"").upper().replace(" ", "")
    if not _IMT.match(t):
        raise RockassessError(f"{where}: intensity measure {text!r} is not one of PGA, PGV, PGD, SA(T)")
    if t.startswith("SA("):
        t = f"SA({float(t[3:-1])})"
    return t


def read_hazard(path) -> list[HazardCurve]:
    """The hazard curves of a file: OpenQuake CSV (poe-<iml> columns), NRML (.xml) or a plain CSV
    of level and annual rate."""
    path = Path(path)
    text = read_text(path, "hazard curve")
    if path.suffix.lower() == ".xml" or text.lstrip().startswith("<"):
        curves = _nrml(path, text)
    else:
        lines = [ln for ln in text.splitlines() if ln.strip()]
        header = next((ln for ln in lines if not ln.lstrip().startswith("#")), "")
        curves = _openquake_csv(path, lines) if "poe-" in header else _plain_csv(path, lines)
    if not curves:
        raise RockassessError(f"{path}: no hazard curve in it")
    return curves


def _annual(path, site: str, levels, poes, t: float) -> HazardCurve:
    levels, poes = np.asarray(levels, float), np.asarray(poes, float)
    _check_levels(path, site, levels)
    bad = np.flatnonzero(~np.isfinite(poes) | (poes < 0) | (poes > 1))
    if bad.size:
        i = bad[0]
        raise RockassessError(
            f"{path}: site {site}: probability of exceedance {poes[i]!r} at {levels[i]:g} is outside [0, 1]"
        )
    _check_falls(path, site, levels, poes, "probability of exceedance")
    flags = []
    ones = poes >= 1.0
    if ones.any():
        flags.append(
            f"site {site}: probability of exceedance 1 at {int(ones.sum())} level(s): taken as the largest "
            "float below 1, as OpenQuake does (its annual rate is then about 37 / t)"
        )
    safe = np.where(ones, np.nextafter(1.0, 0.0), poes)
    rates = -np.log1p(-safe) / t
    return HazardCurve(site, "", levels, rates, poes, t, flags=tuple(flags))


def _check_levels(path, site: str, levels) -> None:
    if levels.size < 2:
        raise RockassessError(f"{path}: site {site}: a hazard curve needs at least two levels")
    if not np.all(np.isfinite(levels) & (levels > 0)):
        raise RockassessError(f"{path}: site {site}: the IM levels must be positive numbers")
    if np.any(np.diff(levels) <= 0):
        raise RockassessError(f"{path}: site {site}: the IM levels must increase")


def _check_falls(path, site: str, levels, values, what: str) -> None:
    rise = np.flatnonzero(np.diff(values) > 1e-12 * np.maximum(np.abs(values[:-1]), 1e-300))
    if rise.size:
        i = rise[0]
        raise RockassessError(
            f"{path}: site {site}: the hazard curve rises: {what} {values[i]:.4g} at {levels[i]:g} "
            f"but {values[i + 1]:.4g} at {levels[i + 1]:g} (exceedance can only fall as the level grows)"
        )


def _openquake_csv(path, lines: list[str]) -> list[HazardCurve]:
    comment = " ".join(ln for ln in lines if ln.lstrip().startswith("#"))
    found = re.search(r"investigation_time\s*=\s*([0-9.eE+-]+)", comment)
    imt = re.search(r"imt\s*=\s*['\"]?([A-Za-z]+(?:\([0-9.\s]+\))?)", comment)
    if not found or not imt:
        raise RockassessError(
            f"{path}: an OpenQuake hazard-curve CSV says its investigation_time and imt on its first "
            "(comment) line; none found"
        )
    t = float(found.group(1))
    if not (math.isfinite(t) and t > 0):
        raise RockassessError(f"{path}: investigation_time must be a positive number of years, got {t!r}")
    rows = [ln for ln in lines if not ln.lstrip().startswith("#")]
    header = [h.strip() for h in rows[0].split(",")]
    cols = [i for i, h in enumerate(header) if h.startswith("poe-")]
    try:
        levels = [float(header[i][4:]) for i in cols]
    except ValueError:
        raise RockassessError(f"{path}: a poe-<level> column does not name a number") from None
    names = {h: i for i, h in enumerate(header)}
    out = []
    for k, row in enumerate(rows[1:], start=1):
        cells = [c.strip() for c in row.split(",")]
        if len(cells) != len(header):
            raise RockassessError(f"{path}: row {k} has {len(cells)} fields; the header has {len(header)}")
        try:
            lon = float(cells[names["lon"]]) if "lon" in names else None
            lat = float(cells[names["lat"]]) if "lat" in names else None
            poes = [float(cells[i]) for i in cols]
        except ValueError:
            raise RockassessError(f"{path}: row {k} holds a value that is not a number") from None
        site = f"{lon:g} {lat:g}" if lon is not None and lat is not None else f"site {k}"
        curve = _annual(path, site, levels, poes, t)
        out.append(dataclasses.replace(curve, imt=normal_imt(imt.group(1), str(path)), lon=lon, lat=lat))
    return out


def _plain_csv(path, lines: list[str]) -> list[HazardCurve]:
    rows = [ln for ln in lines if not ln.lstrip().startswith("#")]
    header = [h.strip() for h in re.split(r"[,;\t]", rows[0])]
    if len(header) != 2 or header[1].lower() not in ("annual_rate", "rate", "annual_rate_of_exceedance"):
        raise RockassessError(
            f"{path}: a plain hazard curve has two columns under a header naming the IMT and "
            "annual_rate (e.g. 'PGA,annual_rate'; PGA and SA(T) in g, PGV in cm/s, PGD in cm)"
        )
    imt = normal_imt(header[0], str(path))
    try:
        data = np.array([[float(x) for x in re.split(r"[,;\t]", r)] for r in rows[1:]])
    except ValueError:
        raise RockassessError(f"{path}: a line below the header is not two numbers") from None
    if data.ndim != 2 or data.shape[1] != 2:
        raise RockassessError(f"{path}: every line below the header holds two numbers: level, annual rate")
    levels, rates = data[:, 0], data[:, 1]
    _check_levels(path, "site", levels)
    if np.any(~np.isfinite(rates) | (rates < 0)):
        raise RockassessError(f"{path}: annual rates of exceedance must be zero or positive numbers")
    _check_falls(path, "site", levels, rates, "annual rate")
    return [HazardCurve("site", imt, levels, rates)]


def _nrml(path, text: str) -> list[HazardCurve]:
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise RockassessError(f"{path}: not valid XML ({exc})") from None
    out = []
    for block in root.iter(f"{_NRML}hazardCurves"):
        name = block.get("IMT", "")
        if name.upper() == "SA":
            name = f"SA({block.get('saPeriod')})"
        imt = normal_imt(name, str(path))
        try:
            t = float(block.get("investigationTime", "nan"))
            levels = [float(x) for x in block.findtext(f"{_NRML}IMLs", "").split()]
        except ValueError:
            raise RockassessError(f"{path}: investigationTime or IMLs is not a number") from None
        if not (math.isfinite(t) and t > 0):
            raise RockassessError(f"{path}: hazardCurves needs a positive investigationTime")
        for k, hc in enumerate(block.iter(f"{_NRML}hazardCurve"), start=1):
            pos = (hc.findtext(f"{_GML}Point/{_GML}pos") or "").split()
            lon, lat = (float(pos[0]), float(pos[1])) if len(pos) >= 2 else (None, None)
            poes = [float(x) for x in (hc.findtext(f"{_NRML}poEs") or "").split()]
            if len(poes) != len(levels):
                raise RockassessError(f"{path}: curve {k} has {len(poes)} poEs for {len(levels)} IMLs")
            site = f"{lon:g} {lat:g}" if lon is not None else f"site {k}"
            out.append(dataclasses.replace(_annual(path, site, levels, poes, t), imt=imt, lon=lon, lat=lat))
    if not out and root.tag.endswith("nrml"):
        raise RockassessError(f"{path}: no <hazardCurves> in this NRML file")
    return out


__all__ = ["HazardCurve", "normal_imt", "read_hazard"]
