"""Fragility models for risk: a ``fragility.json`` of ``rockassess fragility`` or an OpenQuake NRML
0.5 fragility model (``continuous`` logncdf functions, which take the mean and standard deviation
of the IML; ``discrete`` ones, interpolated linearly between their levels), each as the limit
states' probabilities of exceedance at IM levels in OpenQuake's IMT and unit, as OpenQuake's
``FragilityFunctionContinuous`` and ``FragilityFunctionDiscrete`` evaluate them (a continuous
function is held constant outside [minIML, maxIML], zero at or below its noDamageLimit; a
discrete one is held at its last value beyond its last level, zero below its noDamageLimit)."""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.special import ndtr

from ..errors import RockassessError
from ..files import read_text
from ..fragility import nrml
from ..model.curves import probability
from .hazard import normal_imt

_NRML = "{http://openquake.org/xmlns/nrml/0.5}"


@dataclass(frozen=True)
class FragilityFunction:
    """One taxonomy's (a block's) limit states, in order of increasing damage, and how to
    evaluate them: ``poes(x)`` (limit states x levels) at IM levels x in OpenQuake's unit."""

    taxonomy: str
    imt: str
    limit_states: tuple[str, ...]
    kind: str
    evaluate: tuple[Callable[[np.ndarray], np.ndarray], ...]
    name: str = ""
    imls: tuple[float, ...] = ()
    """A discrete function's levels, or a continuous one's (minIML, maxIML)."""
    no_damage: float = 0.0

    def interpolation_levels(self, steps: int, discretization: int) -> np.ndarray:
        """The levels OpenQuake interpolates the hazard onto with steps_per_interval > 1
        (``build_imls``): a discrete function's levels (its noDamageLimit first where below them),
        each interval cut in ``steps``; a continuous one's minIML to maxIML in ``discretization``."""
        if self.kind != "discrete":
            return np.linspace(self.imls[0], self.imls[-1], discretization)
        points = list(self.imls)
        if self.no_damage and self.no_damage < points[0]:
            points = [self.no_damage, *points]
        if steps < 2:
            return np.asarray(points, float)
        parts = [np.linspace(a, b, steps + 1)[:-1] for a, b in zip(points[:-1], points[1:], strict=True)]
        return np.concatenate([*parts, [points[-1]]])

    def poes(self, levels) -> np.ndarray:
        """P(limit state | IM = x) for each limit state (rows) at each level x (columns)."""
        x = np.asarray(levels, float)
        return np.vstack([np.asarray(f(x.copy()), float) for f in self.evaluate])


def _continuous(mean: float, stddev: float, min_iml, max_iml, no_damage):
    """OpenQuake's continuous logncdf: the IML's mean and standard deviation."""
    sigma = math.sqrt(math.log(stddev**2 / mean**2 + 1.0))
    mu = mean**2 / math.sqrt(stddev**2 + mean**2)

    def f(x):
        x = np.clip(x, min_iml or -np.inf, max_iml or np.inf)
        with np.errstate(divide="ignore"):
            out = ndtr(np.log(x / mu) / sigma)
        if no_damage:
            out = np.where(x <= no_damage, 0.0, out)
        return out

    return f


def _discrete(levels, poes, no_damage):
    levels, poes = np.asarray(levels, float), np.asarray(poes, float)

    def f(x):
        x = np.minimum(x, levels[-1])
        out = np.interp(x, levels, poes)
        if no_damage:
            out = np.where(x < no_damage, 0.0, out)
        return out

    return f


def read_fragility(path) -> list[FragilityFunction]:
    """The fragility functions of a file: fragility.json (rockassess) or NRML (.xml)."""
    path = Path(path)
    text = read_text(path, "fragility model")
    if text.lstrip().startswith("<"):
        return _from_nrml(path, text)
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise RockassessError(f"{path}: neither NRML nor JSON ({exc.msg} at line {exc.lineno})") from None
    return from_fragility_json(data, str(path))


def from_fragility_json(data: dict, where: str) -> list[FragilityFunction]:
    """The blocks of a rockassess fragility analysis in OpenQuake's IMT and unit, evaluated as
    their NRML export is (``fragility.nrml``): where every limit state has a fitted lognormal,
    those, held constant outside the levels run; else our probability at every level, linear
    between them. So ``risk`` on fragility.json and on its export give the same numbers."""
    if not isinstance(data, dict) or "blocks" not in data or "im" not in data:
        raise RockassessError(f"{where}: not a fragility.json of rockassess fragility (no im, no blocks)")
    if data.get("method") == "ida":
        raise RockassessError(f"{where}: an IDA's levels are scale factors, not IMs: use an MSA analysis")
    imt = nrml.imt(data)
    levels = np.asarray(data["levels"], float)
    out = []
    for block in data["blocks"]:
        k = nrml.block_factor(data, block)
        states = block["limit_states"]
        fitted = all(s.get("median") is not None and s.get("beta") for s in states)
        own: tuple[float, ...]
        if fitted:
            funcs = [_lognormal(k * s["median"], s["beta"], k * levels[0], k * levels[-1]) for s in states]
            kind, own = "continuous", (k * levels[0], k * levels[-1])
        else:
            funcs = [_discrete(k * levels, [probability(s, x) for x in levels], 0.0) for s in states]
            kind, own = "discrete", tuple(float(x) for x in k * levels)
        out.append(
            FragilityFunction(
                taxonomy=block.get("taxonomy") or block["name"],
                imt=imt,
                limit_states=tuple(s["name"] for s in states),
                kind=kind,
                evaluate=tuple(funcs),
                name=block["name"],
                imls=own,
            )
        )
    return out


def _lognormal(median: float, beta: float, low: float, high: float):
    """Phi(ln(x / median) / beta), held constant outside [low, high] (OpenQuake's minIML, maxIML)."""

    def f(x):
        return ndtr(np.log(np.clip(x, low, high) / median) / beta)

    return f


def _from_nrml(path, text: str) -> list[FragilityFunction]:
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise RockassessError(f"{path}: not valid XML ({exc})") from None
    model = root.find(f"{_NRML}fragilityModel")
    if model is None:
        raise RockassessError(
            f"{path}: no NRML 0.5 <fragilityModel> (an NRML 0.4 model: upgrade it with 'oq upgrade_nrml')"
        )
    states = tuple((model.findtext(f"{_NRML}limitStates") or "").split())
    if not states:
        raise RockassessError(f"{path}: the fragility model names no limit states")
    out = []
    for ff in model.iter(f"{_NRML}fragilityFunction"):
        fid, fmt = ff.get("id", "?"), ff.get("format")
        where = f"{path}: fragilityFunction {fid!r}"
        imls = ff.find(f"{_NRML}imls")
        if imls is None:
            raise RockassessError(f"{where}: no <imls>")
        imt = normal_imt(imls.get("imt", ""), where)
        no_damage = float(imls.get("noDamageLimit", 0) or 0)
        funcs: dict[str, Callable[[np.ndarray], np.ndarray]] = {}
        try:
            if fmt == "continuous":
                if ff.get("shape", "logncdf") != "logncdf":
                    raise RockassessError(f"{where}: shape {ff.get('shape')!r}: OpenQuake reads logncdf")
                lo, hi = imls.get("minIML"), imls.get("maxIML")
                for p in ff.iter(f"{_NRML}params"):
                    mean, sd = float(p.get("mean", "nan")), float(p.get("stddev", "nan"))
                    if not (mean > 0 and sd > 0):
                        raise RockassessError(
                            f"{where}: limit state {p.get('ls')!r} needs a positive mean and stddev"
                        )
                    funcs[p.get("ls", "")] = _continuous(
                        mean, sd, float(lo) if lo else None, float(hi) if hi else None, no_damage
                    )
            elif fmt == "discrete":
                levels = [float(x) for x in (imls.text or "").split()]
                for p in ff.iter(f"{_NRML}poes"):
                    poes = [float(x) for x in (p.text or "").split()]
                    if len(poes) != len(levels) or len(levels) < 2:
                        raise RockassessError(
                            f"{where}: limit state {p.get('ls')!r}: {len(poes)} poes, {len(levels)} imls"
                        )
                    funcs[p.get("ls", "")] = _discrete(levels, poes, no_damage)
            else:
                raise RockassessError(f"{where}: format {fmt!r}: continuous or discrete")
        except ValueError:
            raise RockassessError(f"{where}: a value is not a number") from None
        missing = [s for s in states if s not in funcs]
        if missing:
            raise RockassessError(f"{where}: no curve for limit state(s) {', '.join(missing)}")
        own: tuple[float, ...] = (
            tuple(float(x) for x in (imls.text or "").split())
            if fmt == "discrete"
            else (float(imls.get("minIML") or 0.0), float(imls.get("maxIML") or 0.0))
        )
        out.append(
            FragilityFunction(
                fid, imt, states, fmt or "", tuple(funcs[s] for s in states), fid, own, no_damage
            )
        )
    if not out:
        raise RockassessError(f"{path}: no <fragilityFunction> in the model")
    return out


__all__ = ["FragilityFunction", "from_fragility_json", "read_fragility"]
