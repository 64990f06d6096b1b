"""The paper's network, Eq. (11)-(12), with the published weights of its Tables 1-5.

Inputs A_PG (g), alpha_c (g), omega (rad/s) and p (rad/s), each normalised to [-1, 1] by
the published (min, max); one hidden layer of 20 tanh units and a logistic output. The
paper trained with r = 0.8 only: a case with another r, or any input outside the published
ranges, is flagged ``in_domain = False`` (its probability is still computed, not clipped).
"""

from __future__ import annotations

import functools
import json

import numpy as np
from rockassess_models import path as model_path

from rockassess.plugin import Surrogate, read_text

PAPER_R = 0.8


@functools.cache
def _published():
    """The published weights, read once per process: source, input min, input max, per pulse."""
    data = json.loads(read_text(model_path("paper_mlp_weights.json"), "plugin data"))
    weights = {
        k: {n: np.array(v[n], dtype=float) for n in ("w1", "b1", "w2", "b2")}
        for k, v in data["pulses"].items()
    }
    return (
        data["source"],
        np.array(data["input_min"], dtype=float),
        np.array(data["input_max"], dtype=float),
        weights,
    )


class PaperMLP(Surrogate):
    """The paper's published 4-20-1 network (Tables 1-5), r = 0.8 by construction."""

    name = "paper-mlp"
    pulses = ("sine", "cosine", "ricker", "tricker", "rect")

    def __init__(self):
        self.source, self.lo, self.hi, self.weights = _published()

    def raw(self, pulse: str, x: np.ndarray) -> np.ndarray:
        """Eq. (11) on physical inputs x of shape (n, 4): A_PG, alpha_c, omega, p."""
        w = self.weights[pulse]
        xbar = 2.0 * (x - self.lo) / (self.hi - self.lo) - 1.0  # Eq. (12)
        hidden = np.tanh(xbar @ w["w1"].T + w["b1"])
        z = hidden @ w["w2"] + float(w["b2"])
        return 0.5 * (1.0 + np.tanh(0.5 * z))  # the logistic, without overflow

    def predict_arrays(self, pulse, amplitude_g, omega_rad_s, theta_c, p, r) -> dict:
        x = np.column_stack(
            [
                np.asarray(amplitude_g, float),
                np.tan(np.asarray(theta_c, float)),
                np.asarray(omega_rad_s, float),
                np.asarray(p, float),
            ]
        )
        inside = np.all((x >= self.lo) & (x <= self.hi), axis=1)
        inside &= np.abs(np.asarray(r, float) - PAPER_R) <= 1e-9
        return {"probability": self.raw(pulse, x), "in_domain": inside}

    def card(self) -> dict:
        card = (
            json.loads(read_text(model_path("paper_mlp.card.json"), "plugin data"))
            if model_path("paper_mlp.card.json").exists()
            else {}
        )
        return {"name": self.name, "source": self.source, **card}


__all__ = ["PaperMLP", "PAPER_R"]
