"""Rigid rectangular blocks: geometry, the paper's (alpha_c, p) parametrisation, restitution.

A block of half-width b and half-height h (m) rocks about its base corners with
theta_c = atan(b/h) (rad), R = sqrt(b^2 + h^2) (m) and p = sqrt(3 g / (4 R)) (rad/s).
The coefficient of restitution r (paper Eq. 3, ratio of squared angular velocities
after/before impact) defaults to Housner's bound r = (1 - 1.5 sin^2 theta_c)^2 (Eq. 4).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import cast

import numpy as np
import numpy.typing as npt

from ..constants import G
from ..errors import RockassessError

#: The frequency parameters p (rad/s) a block may have: R = 3 g / (4 p^2) from 7e-5 m to 7e6 m.
P_RANGE = (1e-3, 1e3)


def housner_r(theta_c):
    """Housner's restitution bound r = (1 - 1.5 sin^2 theta_c)^2 (paper Eq. 4); theta_c in rad.

    Parameters
    ----------
    theta_c : float or array_like
        Critical angle atan(b/h) (rad).

    Returns
    -------
    float or numpy.ndarray
        The coefficient of restitution (dimensionless, 0-1).
    """
    return (1.0 - 1.5 * np.sin(theta_c) ** 2) ** 2


def _check_positive(name: str, value: float) -> float:
    value = float(value)
    if not math.isfinite(value) or value <= 0.0:
        raise RockassessError(f"{name} must be a positive finite number, got {value!r}")
    return value


def _check_r(r) -> float | None:
    if r is None:
        return None
    r = float(r)
    if not (0.0 <= r <= 1.0):  # also rejects NaN
        raise RockassessError(f"restitution r must lie in [0, 1], got {r!r}")
    return r


def radius_m(p_rad_s):
    """The half-diagonal R (m) of a block of frequency parameter p (rad/s): R = 3 g / (4 p^2)."""
    return 3.0 * G / (4.0 * np.square(p_rad_s))


def p_rad_s(radius):
    """The frequency parameter p (rad/s) of a block of half-diagonal R (m): p = sqrt(3 g / 4 R)."""
    return np.sqrt(3.0 * G / (4.0 * np.asarray(radius, float)))


def half_dimensions_m(theta_c, p):
    """Half-width b and half-height h (m) of blocks of critical angle theta_c (rad) and frequency
    parameter p (rad/s): R = 3 g / (4 p^2), b = R sin(theta_c), h = R cos(theta_c) (paper Eq. 1);
    the batch form of ``Block.from_alpha_p``."""
    radius = radius_m(p)
    return radius * np.sin(theta_c), radius * np.cos(theta_c)


@dataclass(frozen=True)
class Block:
    """A free-standing rigid block: half-width ``b`` and half-height ``h`` in metres, restitution ``r``.

    ``r=None`` means Housner's bound for this block's theta_c (paper Eq. 4).
    """

    b: float
    h: float
    r: float | None = None

    def __post_init__(self):
        object.__setattr__(self, "b", _check_positive("half-width b (m)", self.b))
        object.__setattr__(self, "h", _check_positive("half-height h (m)", self.h))
        r = _check_r(self.r)
        object.__setattr__(self, "r", float(housner_r(self.theta_c)) if r is None else r)

    @classmethod
    def from_alpha_p(cls, alpha_c: float, p: float, r: float | None = None) -> Block:
        """The paper's parametrisation: alpha_c = b/h = tan(theta_c) (in g) and p (rad/s).

        R = 3 g / (4 p^2); b = R sin(theta_c), h = R cos(theta_c).
        """
        alpha_c = _check_positive("alpha_c (= b/h)", alpha_c)
        p = _check_positive("p (rad/s)", p)
        if not P_RANGE[0] <= p <= P_RANGE[1]:
            raise RockassessError(f"p must lie in {P_RANGE[0]:g}-{P_RANGE[1]:g} rad/s, got {p!r}")
        theta_c = math.atan(alpha_c)
        R = 3.0 * G / (4.0 * p * p)
        return cls(b=R * math.sin(theta_c), h=R * math.cos(theta_c), r=r)

    @property
    def theta_c(self) -> float:
        """Critical angle atan(b/h) in rad."""
        return math.atan2(self.b, self.h)

    @property
    def alpha_c(self) -> float:
        """Static uplift acceleration b/h = tan(theta_c), in g (paper Eq. 1)."""
        return self.b / self.h

    @property
    def R(self) -> float:
        """Half-diagonal sqrt(b^2 + h^2) in m."""
        return math.hypot(self.b, self.h)

    @property
    def p(self) -> float:
        """Frequency parameter sqrt(3 g / (4 R)) in rad/s."""
        return math.sqrt(3.0 * G / (4.0 * self.R))

    def as_dict(self) -> dict:
        """Plain description with units in the keys, for reports: the half-dimensions b and h
        (the paper's notation) and the full width and height (2b, 2h)."""
        return {
            "b_m": self.b,
            "h_m": self.h,
            "width_m": 2 * self.b,
            "height_m": 2 * self.h,
            "theta_c_rad": self.theta_c,
            "alpha_c_g": self.alpha_c,
            "R_m": self.R,
            "p_rad_s": self.p,
            "r": self.r,
        }


@dataclass(frozen=True, init=False)
class Blocks:
    """A batch of blocks as arrays (what solvers receive): theta_c (rad), p (rad/s), r; given as
    anything array-like (broadcast together), held as contiguous float64 arrays."""

    theta_c: np.ndarray
    p: np.ndarray
    r: np.ndarray

    def __init__(self, theta_c: npt.ArrayLike, p: npt.ArrayLike, r: npt.ArrayLike):
        tc, p, r = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (theta_c, p, r)))
        if tc.ndim != 1:
            tc, p, r = tc.ravel(), p.ravel(), r.ravel()
        if not np.all(np.isfinite(tc) & (tc > 0) & (tc < math.pi / 2)):
            raise RockassessError("every theta_c must lie in (0, pi/2) rad")
        if not np.all(np.isfinite(p) & (p > 0)):
            raise RockassessError("every p must be a positive finite number (rad/s)")
        if not np.all((p >= P_RANGE[0]) & (p <= P_RANGE[1])):
            bad = p[(p < P_RANGE[0]) | (p > P_RANGE[1])][0]
            raise RockassessError(
                f"p = {bad:.3g} rad/s is outside {P_RANGE[0]:g}-{P_RANGE[1]:g} rad/s "
                "(blocks of R from about 0.07 mm to 7,000 km)"
            )
        if not np.all((r >= 0) & (r <= 1)):
            raise RockassessError("every restitution r must lie in [0, 1]")
        for name, arr in (("theta_c", tc), ("p", p), ("r", r)):
            object.__setattr__(self, name, np.ascontiguousarray(arr, dtype=np.float64))

    @classmethod
    def from_alpha_p(cls, alpha_c, p, r=None) -> Blocks:
        """Batch from alpha_c = b/h (the uplift acceleration in g) and p (rad/s); r=None gives
        Housner's r per block."""
        theta_c = np.arctan(np.asarray(alpha_c, dtype=float))
        return cls(theta_c, p, housner_r(theta_c) if r is None else r)

    @classmethod
    def of(cls, block) -> Blocks:
        """Coerce a Block, a sequence of Blocks or a Blocks into a Blocks."""
        if isinstance(block, Blocks):
            return block
        if isinstance(block, Block):
            return cls([block.theta_c], [block.p], [cast(float, block.r)])  # set by __post_init__
        try:
            items = list(block)
        except TypeError:
            raise RockassessError(f"expected a Block or Blocks, got {type(block).__name__}") from None
        if not items or not all(isinstance(b, Block) for b in items):
            raise RockassessError("expected a non-empty sequence of Block objects")
        return cls([b.theta_c for b in items], [b.p for b in items], [cast(float, b.r) for b in items])

    def __len__(self) -> int:
        return self.theta_c.size

    @property
    def half_dimensions_m(self) -> tuple[np.ndarray, np.ndarray]:
        """(b, h) of every block (m): half-width and half-height."""
        return half_dimensions_m(self.theta_c, self.p)

    def take(self, idx) -> Blocks:
        """The blocks at the given indices (or boolean mask)."""
        return Blocks(self.theta_c[idx], self.p[idx], self.r[idx])


def grid_blocks(h_over_b, inv_p_s, r=None) -> Blocks:
    """The blocks of a map, in row-major order (h/b rows, 1/p columns in s); Housner's r for each
    unless ``r`` is given."""
    hb, ip = np.meshgrid(np.asarray(h_over_b, float), np.asarray(inv_p_s, float), indexing="ij")
    tc = np.arctan(1.0 / hb.ravel())
    return Blocks(tc, 1.0 / ip.ravel(), housner_r(tc) if r is None else r)
