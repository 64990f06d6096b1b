"""recordnet: the record surrogate. It answers any block under a recorded horizontal motion,
without the exact map and without a fitted pulse (``rockassess.recordnet`` trains it).

Two ONNX graphs served by onnxruntime: the branch encodes the record's history once (its
acceleration and velocity per unit PGA, ``rockassess.recordnet_features``); the head reads the
encoding and each block's ln(PGA / g tan theta_c), ln p, theta_c and r. Blocks below uplift are
answered exactly (probability 0). Blocks and records outside the training domain (the model
card's ``input_domain``) are flagged, never silently extrapolated.
"""

from __future__ import annotations

import functools
import json

import numpy as np
from rockassess_models import path as model_path

from rockassess.plugin import RECORDNET_BRANCH_DT_S as BRANCH_DT_S
from rockassess.plugin import RECORDNET_BRANCH_SAMPLES as BRANCH_SAMPLES
from rockassess.plugin import RockassessError, Surrogate, read_text
from rockassess.plugin import recordnet_block_features as block_features
from rockassess.plugin import recordnet_branch_input as branch_input


def _file(name: str):
    path = model_path(name)
    if not path.exists():
        raise RockassessError(
            f"recordnet has no model file {name} ({path}); train one with: rockassess train --record"
        )
    return path


@functools.cache
def _session(name: str):
    import onnxruntime as ort

    opts = ort.SessionOptions()
    opts.log_severity_level = 3
    opts.add_session_config_entry("session.intra_op.allow_spinning", "0")  # as rocknet's
    return ort.InferenceSession(str(_file(name)), opts, providers=["CPUExecutionProvider"])


@functools.cache
def _card() -> dict:
    return json.loads(read_text(_file("recordnet.card.json"), "plugin data"))


class RecordNet(Surrogate):
    """Our record surrogate: a branch over the record's history, a head over each block."""

    name = "recordnet"
    excitations = ("record",)
    pulses = ()

    def encode(self, acc_g, dt: float) -> np.ndarray:
        """The record's encoding (1 x ENCODING, float32), independent of its amplitude."""
        x = branch_input(np.asarray(acc_g, float), float(dt))[None]
        return _session("recordnet-branch.onnx").run(None, {"x": x})[0]

    def predict_encoded(self, encoding, pga_g, theta_c, p, r) -> dict:
        """P(overturn) of each block under the encoded record scaled to ``pga_g`` (g; one value
        or one per block)."""
        theta_c = np.asarray(theta_c, float)
        p = np.asarray(p, float)
        r = np.broadcast_to(np.asarray(r, float), theta_c.shape)
        pga_g = np.broadcast_to(np.asarray(pga_g, float), theta_c.shape)
        prob = np.zeros(theta_c.size)
        lifts = pga_g > np.tan(theta_c)
        if lifts.any():
            b = block_features(pga_g[lifts], theta_c[lifts], p[lifts], r[lifts])
            feed = {"e": np.asarray(encoding, np.float32), "b": b}
            out = _session("recordnet-head.onnx").run(None, feed)[0]
            prob[lifts] = out.ravel().astype(np.float64)
        dom = _card()["input_domain"]
        hb, ip = 1.0 / np.tan(theta_c), 1.0 / p
        eps = 1e-9
        inside = (
            (hb >= dom["h_over_b"][0] - eps)
            & (hb <= dom["h_over_b"][1] + eps)
            & (ip >= dom["inv_p_s"][0] - eps)
            & (ip <= dom["inv_p_s"][1] + eps)
            & (
                (r >= dom["r"][0] - eps) & (r <= dom["r"][1] + eps)
                | np.isclose(r, (1 - 1.5 * np.sin(theta_c) ** 2) ** 2)
            )
            & (dom["pga_g"][0] <= pga_g)
            & (pga_g <= dom["pga_g"][1])
        )
        return {"probability": prob, "in_domain": inside}

    def record_domain(self, acc_g, dt: float) -> list[str]:
        """Why the record lies outside what the branch was trained to read (empty: inside)."""
        acc = np.asarray(acc_g, float)
        out = []
        if dt > BRANCH_DT_S + 1e-12:
            out.append(f"sampled every {dt:g} s, more coarsely than the {BRANCH_DT_S:g} s the network reads")
        energy = np.cumsum(acc * acc)
        if energy[-1] > 0:
            t = dt * np.searchsorted(energy, np.array([1e-3, 0.999]) * energy[-1])
            window = BRANCH_SAMPLES * BRANCH_DT_S
            if t[1] - t[0] > window - 1.0:
                out.append(
                    f"its strong motion lasts {t[1] - t[0]:.0f} s, longer than the {window:.1f} s "
                    "window the network reads"
                )
        return out

    def card(self) -> dict:
        return _card()
