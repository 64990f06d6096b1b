"""Building modes: periods, shapes and participation factors of a uniform shear building (closed
form) and of the Miranda & Taghavi (2005) flexural-shear continuum (its characteristic equation
solved, its shapes written so that they stay exact at any lateral stiffness ratio alpha0)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import RockassessError

#: Gauss-Legendre points on [0, 1] for the continuum's modal integrals.
_GAUSS = 400


@dataclass(frozen=True)
class Modes:
    """A building's modes, each normalised to 1 nowhere in particular: periods (s), the shapes'
    values ``shapes`` (modes x points) at ``heights`` (z/H of each point), participation factors
    Gamma = (phi^T M 1) / (phi^T M phi) and effective mass shares (of the total mass)."""

    periods_s: np.ndarray
    heights: np.ndarray
    shapes: np.ndarray
    participation: np.ndarray
    mass_share: np.ndarray

    def factors_at(self, height_ratio: float) -> np.ndarray:
        """Gamma_j phi_j(z/H) of each mode at one of ``heights``: the share of each mode's
        absolute acceleration in the floor's."""
        i = int(np.argmin(np.abs(self.heights - height_ratio)))
        if abs(self.heights[i] - height_ratio) > 1e-9:
            raise RockassessError(f"no floor at z/H = {height_ratio:g} (floors at {self.heights.tolist()})")
        return self.participation * self.shapes[:, i]


def shear_modes(storeys: int, period_s: float) -> Modes:
    """The N modes of a uniform shear building (equal floor masses and storey stiffnesses, fixed
    base) whose first period is ``period_s``: omega_j = 2 sqrt(k/m) sin((2j-1) pi / (2(2N+1))),
    phi_j(n) = sin((2j-1) n pi / (2N+1)) at floors n = 0 (ground) .. N (roof)."""
    n = int(storeys)
    j = np.arange(1, n + 1)[:, None]
    floors = np.arange(n + 1)[None, :]
    shapes = np.sin((2 * j - 1) * floors * math.pi / (2 * n + 1))
    w = np.sin((2 * j[:, 0] - 1) * math.pi / (2 * (2 * n + 1)))
    periods = period_s * w[0] / w
    above = shapes[:, 1:]  # the masses are at floors 1..N
    gamma = above.sum(axis=1) / (above**2).sum(axis=1)
    share = above.sum(axis=1) ** 2 / ((above**2).sum(axis=1) * n)
    return Modes(periods, floors[0] / n, shapes, gamma, share)


def flexural_shear_gammas(alpha0: float, count: int) -> np.ndarray:
    """The first ``count`` roots gamma_i of Miranda & Taghavi's characteristic equation for the
    lateral stiffness ratio alpha0 (beta_i^2 = gamma_i^2 + alpha0^2): alpha0 -> 0 gives the
    flexural cantilever's 1.8751, 4.6941, 7.8548; a large alpha0 the shear beam's (2i-1) pi/2."""
    from scipy.optimize import brentq

    a0 = float(alpha0)

    def det(g: float) -> float:
        # the boundary determinant over -gamma cosh(beta): 2 b^2 g^2 / cosh b
        # + g b a0^2 sin g tanh b + (g^4 + b^4) cos g (alpha0 = 0: 1 + cos g cosh g = 0)
        b = math.sqrt(g * g + a0 * a0)
        sech = 1.0 / math.cosh(b) if b < 700 else 0.0
        return (
            2 * b * b * g * g * sech
            + g * b * a0 * a0 * math.sin(g) * math.tanh(b)
            + (g**4 + b**4) * math.cos(g)
        )

    roots: list[float] = []
    grid = np.arange(1e-3, (count + 1) * math.pi + 0.05, 0.01)
    vals = [det(g) for g in grid]
    for a, b, fa, fb in zip(grid[:-1], grid[1:], vals[:-1], vals[1:], strict=True):
        if fa == 0.0 or fa * fb < 0:
            roots.append(brentq(det, a, b, xtol=1e-14, rtol=4 * np.finfo(float).eps))
            if len(roots) == count:
                break
    if len(roots) < count:
        raise RockassessError(f"alpha0 = {alpha0:g}: found {len(roots)} of {count} flexural-shear modes")
    return np.array(roots)


def flexural_shear_shape(gamma: float, alpha0: float, x) -> np.ndarray:
    """Mode shape phi(x) at height ratios x of the flexural-shear continuum for the root gamma:
    sin(gx) + eta cos(gx) - ((g/b) sinh(bx) + eta cosh(bx)), eta from the free top's zero moment,
    its hyperbolic part written with decaying exponentials (exact for any alpha0)."""
    g, x = float(gamma), np.asarray(x, float)
    b = math.sqrt(g * g + alpha0 * alpha0)
    eb = math.exp(-b)
    den = g * g * math.cos(g) * eb + 0.5 * b * b * (1.0 + eb * eb)  # (g^2 cos g + b^2 cosh b) e^-b
    eta = -(g * g * math.sin(g) * eb + 0.5 * g * b * (1.0 - eb * eb)) / den
    grow = (g**3 * math.cos(g) / b - g * g * math.sin(g) + g * b * eb) / den  # (g/b + eta) e^b
    hyper = 0.5 * (grow * np.exp(b * (x - 1.0)) + (eta - g / b) * np.exp(-b * x))
    return np.sin(g * x) + eta * np.cos(g * x) - hyper


def flexural_shear_modes(alpha0: float, period_s: float, count: int, heights) -> Modes:
    """``count`` modes of the Miranda & Taghavi (2005) flexural-shear continuum (uniform mass and
    stiffness, fixed base, free top) with first period ``period_s``: T_i = T_1 gamma_1 beta_1 /
    (gamma_i beta_i); shapes at ``heights`` (z/H); Gamma_i = int(phi_i) / int(phi_i^2) and mass
    shares int(phi_i)^2 / int(phi_i^2) over 0 <= z/H <= 1 (Gauss-Legendre)."""
    gammas = flexural_shear_gammas(alpha0, count)
    betas = np.sqrt(gammas**2 + alpha0**2)
    periods = period_s * gammas[0] * betas[0] / (gammas * betas)
    x, w = np.polynomial.legendre.leggauss(_GAUSS)
    x, w = 0.5 * (x + 1.0), 0.5 * w
    heights = np.atleast_1d(np.asarray(heights, float))
    shapes, gamma, share = [], [], []
    for g in gammas:
        phi = flexural_shear_shape(g, alpha0, x)
        first, second = float(w @ phi), float(w @ phi**2)
        shapes.append(flexural_shear_shape(g, alpha0, heights))
        gamma.append(first / second)
        share.append(first**2 / second)
    return Modes(periods, heights, np.array(shapes), np.array(gamma), np.array(share))


__all__ = ["Modes", "flexural_shear_gammas", "flexural_shear_modes", "flexural_shear_shape", "shear_modes"]
