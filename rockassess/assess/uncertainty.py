"""Verdicts under uncertainty: a scene block whose restitution, size or friction is known only
within a range or as a distribution gets P(overturn) from seeded exact simulations of blocks
drawn from it, with its 95 % interval, and the parameter that moves it most.

In a scene, any of r, b, h, width, height (or their suffixed lengths, width_mm) and friction
may be a table instead of a number::

    r = {min = 0.75, max = 0.9}          # uniform between min and max
    width = {mean = 0.2, sd = 0.005}     # normal, truncated to its physical bounds

This is exact simulation, batched (every drawn block of every uncertain scene block in one call
per round), not a surrogate. Friction does not change a pure rocking verdict; its spread moves
only whether sliding may govern.
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass

import numpy as np

from ..errors import RockassessError
from ..model.block import Block, Blocks, housner_r
from .spotcheck import wilson

#: The parameters a scene block may give as a spread, and their physical bounds.
BOUNDS = {
    "r": (0.0, 1.0),
    "b": (1e-6, math.inf),
    "h": (1e-6, math.inf),
    "width": (1e-6, math.inf),
    "height": (1e-6, math.inf),
    "friction": (1e-6, math.inf),
}
#: Without --samples: rounds of ROUND_SAMPLES draws until the 95 % interval decides (it lies in
#: one zone of UNCERTAIN_BAND and is at most DECIDED_WIDTH wide, or is at most NARROW_WIDTH wide)
#: or MAX_SAMPLES are drawn.
ROUND_SAMPLES = 200
MAX_SAMPLES = 3200
DECIDED_WIDTH = 0.2
NARROW_WIDTH = 0.05
#: P(overturn) within (UNCERTAIN_BAND) says the verdict depends on what is not known.
UNCERTAIN_BAND = (0.05, 0.95)


@dataclass(frozen=True)
class Spread:
    """A parameter known within a range (``uniform``: a = min, b = max) or as a normal
    (``normal``: a = mean, b = sd), truncated to its physical bounds."""

    name: str
    kind: str
    a: float
    b: float

    @property
    def central(self) -> float:
        """The value the nominal block takes: the middle of the range, or the mean."""
        return 0.5 * (self.a + self.b) if self.kind == "uniform" else self.a

    def draw(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """n values; a normal's draws outside the bounds are drawn again."""
        if self.kind == "uniform":
            return rng.uniform(self.a, self.b, n)
        lo, hi = BOUNDS[self.name]
        out = rng.normal(self.a, self.b, n)
        for _ in range(100):
            bad = (out < lo) | (out > hi)
            if not bad.any():
                break
            out[bad] = rng.normal(self.a, self.b, int(bad.sum()))
        return np.clip(out, lo, hi)

    def words(self, unit: str = "") -> str:
        if self.kind == "uniform":
            return f"uniform {self.a:.4g}-{self.b:.4g}{unit}"
        return f"normal mean {self.a:.4g}{unit}, sd {self.b:.4g}{unit}"


def parse_spread(path, where: str, key: str, name: str, value: dict, scale: float = 1.0) -> Spread:
    """A scene's table {min, max} or {mean, sd} for the parameter ``name`` (lengths divided by
    ``scale`` into metres); a bad one is refused naming the file, the block and the key."""
    keys = set(value)

    def number(k) -> float:
        v = value[k]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise RockassessError(f"{path}: {where}: {key}.{k} must be a number, got {v!r}")
        return float(v)

    lo, hi = BOUNDS[name]
    if keys == {"min", "max"}:
        a, b = number("min") / scale, number("max") / scale
        if not (lo <= a < b <= hi):
            raise RockassessError(
                f"{path}: {where}: {key} needs min < max within [{lo:g}, {hi:g}], got {a:g} and {b:g}"
            )
        return Spread(name, "uniform", a, b)
    if keys == {"mean", "sd"}:
        a, b = number("mean") / scale, number("sd") / scale
        if not (lo <= a <= hi and b > 0):
            raise RockassessError(f"{path}: {where}: {key} needs a mean within [{lo:g}, {hi:g}] and sd > 0")
        return Spread(name, "normal", a, b)
    raise RockassessError(
        f"{path}: {where}: {key} as a table takes {{min, max}} (uniform) or {{mean, sd}} (normal), "
        f"got {', '.join(sorted(keys)) or 'nothing'}"
    )


def seed_of(name: str) -> int:
    """The seed of a block's draws: from its name, so a rerun draws the same blocks."""
    return zlib.crc32(name.encode("utf-8"))


def draw_blocks(block: Block, spreads: dict[str, Spread], rng, n: int) -> tuple[Blocks, dict]:
    """n blocks drawn about ``block`` from its spreads (width and height as full sizes, b and h as
    halves; r beside them; a block whose r is Housner's keeps Housner's for each size drawn), and
    the drawn values per parameter."""
    drawn = {name: s.draw(rng, n) for name, s in spreads.items()}
    b = drawn["b"] if "b" in drawn else drawn["width"] / 2 if "width" in drawn else np.full(n, block.b)
    h = drawn["h"] if "h" in drawn else drawn["height"] / 2 if "height" in drawn else np.full(n, block.h)
    housner = block.r is not None and math.isclose(block.r, housner_r(block.theta_c), rel_tol=1e-12)
    r = drawn.get("r", [None] * n if housner else np.full(n, block.r))
    made = [
        Block(b=float(x), h=float(y), r=None if z is None else float(z))
        for x, y, z in zip(b, h, r, strict=True)
    ]
    return Blocks.of(made), drawn


def _concat(parts: list[Blocks]) -> Blocks:
    return Blocks(
        theta_c=np.concatenate([p.theta_c for p in parts]),
        p=np.concatenate([p.p for p in parts]),
        r=np.concatenate([p.r for p in parts]),
    )


@dataclass
class Estimate:
    """P(overturn) of one uncertain block from its draws: the count, the interval and, per
    parameter, P among the draws below and above its median."""

    name: str
    seed: int
    overturned: np.ndarray
    drawn: dict[str, np.ndarray]
    theta_c: np.ndarray
    friction_ratio: np.ndarray

    @property
    def samples(self) -> int:
        return int(self.overturned.size)

    @property
    def probability(self) -> float:
        return float(self.overturned.mean())

    @property
    def interval(self) -> tuple[float, float]:
        return wilson(int(self.overturned.sum()), self.samples)

    def effects(self) -> list[tuple[str, float, float]]:
        """(parameter, P below its median, P above it), the largest change first."""
        out = []
        for name, values in self.drawn.items():
            below = values <= np.median(values)
            p_lo = float(self.overturned[below].mean()) if below.any() else math.nan
            p_hi = float(self.overturned[~below].mean()) if (~below).any() else math.nan
            out.append((name, p_lo, p_hi))
        return sorted(out, key=lambda e: -abs(np.nan_to_num(e[2] - e[1])))

    def decided(self) -> bool:
        """Whether the interval settles the verdict: it lies within one zone of UNCERTAIN_BAND
        (survives, uncertain, overturns) and is at most DECIDED_WIDTH wide, or it is narrow."""
        lo, hi = self.interval
        one_zone = not any(lo < edge < hi for edge in UNCERTAIN_BAND)
        return (one_zone and hi - lo <= DECIDED_WIDTH) or hi - lo <= NARROW_WIDTH


def estimate(scene_blocks, simulate_blocks, samples: int | None = None) -> list[Estimate]:
    """P(overturn) of each scene block that has spreads, from seeded draws simulated exactly by
    ``simulate_blocks(Blocks) -> Result`` (all uncertain blocks' draws in one call per round):
    ``samples`` draws each, or rounds of ROUND_SAMPLES until each interval decides."""
    todo = [s for s in scene_blocks if s.spreads]
    rngs = {s.name: np.random.default_rng(seed_of(s.name)) for s in todo}
    found = {
        s.name: Estimate(s.name, seed_of(s.name), np.zeros(0, bool), {}, np.zeros(0), np.zeros(0))
        for s in todo
    }
    if samples is not None and samples < 1:
        raise RockassessError(f"--samples must be at least 1, got {samples}")
    while todo:
        per = samples if samples is not None else ROUND_SAMPLES
        batches = [draw_blocks(s.block, s.spreads, rngs[s.name], per) for s in todo]
        blocks = _concat([b for b, _ in batches])
        res = simulate_blocks(blocks)
        over = np.asarray(res.overturned, bool)
        ratio = np.asarray(res.get("friction_ratio", np.full(over.size, np.nan)), float)
        for k, (s, (_, drawn)) in enumerate(zip(todo, batches, strict=True)):
            e, mine = found[s.name], slice(k * per, (k + 1) * per)
            e.overturned = np.concatenate([e.overturned, over[mine]])
            e.theta_c = np.concatenate([e.theta_c, blocks.theta_c[mine]])
            e.friction_ratio = np.concatenate([e.friction_ratio, ratio[mine]])
            e.drawn = {n: np.concatenate([e.drawn.get(n, np.zeros(0)), v]) for n, v in drawn.items()}
        if samples is not None:
            break
        todo = [s for s in todo if not found[s.name].decided() and found[s.name].samples < MAX_SAMPLES]
    return list(found.values())


__all__ = [
    "BOUNDS",
    "MAX_SAMPLES",
    "ROUND_SAMPLES",
    "UNCERTAIN_BAND",
    "Estimate",
    "Spread",
    "draw_blocks",
    "estimate",
    "parse_spread",
    "seed_of",
]
