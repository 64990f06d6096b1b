"""rocknet: one small network per pulse shape, trained on exact labels, served by onnxruntime.

Inputs are the variables that govern the problem (a_p / (g tan theta_c), w/p, theta_c, r),
so one network serves every block size and any restitution in its ranges. Cases below
uplift (a_p <= g tan theta_c) are answered exactly (probability 0); cases outside the
documented ranges are flagged ``in_domain = False``. torch is not needed here.
"""

from __future__ import annotations

import functools
import json

import numpy as np
from rockassess_models import path as model_path

from rockassess.plugin import RockassessError, Surrogate, read_text
from rockassess.plugin import rocknet_feature_transform as feature_transform
from rockassess.plugin import rocknet_features as FEATURES

PULSES = ("sine", "cosine", "ricker", "tricker", "rect")


def _model_file(pulse: str, suffix: str):
    path = model_path(f"rocknet-{pulse}{suffix}")
    if not path.exists():
        raise RockassessError(
            f"rocknet has no model file for pulse {pulse!r} ({path}); "
            f"train one with: rockassess train --pulse {pulse}"
        )
    return path


@functools.cache
def _session(pulse: str):
    import onnxruntime as ort

    path = _model_file(pulse, ".onnx")
    opts = ort.SessionOptions()
    opts.log_severity_level = 3
    # its threads sleep between calls instead of spinning: a map is answered in a millisecond,
    # and spinning threads took the processor from the solver's own threads
    opts.add_session_config_entry("session.intra_op.allow_spinning", "0")
    return ort.InferenceSession(str(path), opts, providers=["CPUExecutionProvider"])


@functools.cache
def _card(pulse: str) -> dict:
    return json.loads(read_text(_model_file(pulse, ".card.json"), "plugin data"))


class RockNet(Surrogate):
    """Our ONNX networks in the dimensionless variables (one per pulse), any r in range."""

    name = "rocknet"
    pulses = PULSES

    def predict_features(self, pulse: str, features: np.ndarray) -> np.ndarray:
        """P(overturn) for raw features (n, 4): amplification, w/p, theta_c, r."""
        f = feature_transform(features).astype(np.float32)  # logs in float64, outside the graph
        out = _session(pulse).run(None, {"f": f})[0].ravel()
        return out.astype(np.float64)

    def predict_arrays(self, pulse, amplitude_g, omega_rad_s, theta_c, p, r) -> dict:
        theta_c = np.asarray(theta_c, float)
        amp = np.asarray(amplitude_g, float) / np.tan(theta_c)
        ratio = np.asarray(omega_rad_s, float) / np.asarray(p, float)
        r = np.broadcast_to(np.asarray(r, float), amp.shape)
        features = np.column_stack([amp, ratio, theta_c, r])
        ranges = _card(pulse)["input_ranges"]
        inside = np.ones(amp.size, bool)
        for col, key in enumerate(FEATURES):
            lo, hi = ranges[key]
            v = features[:, col]
            inside &= (v >= lo) & (v <= hi) if key != "amplification" else (v <= hi)
        prob = np.zeros(amp.size)
        lifts = amp > 1.0
        if lifts.any():
            prob[lifts] = self.predict_features(pulse, features[lifts])
        return {"probability": prob, "in_domain": inside}

    def card(self) -> dict:
        return {
            "name": self.name,
            "models": {p: _card(p) for p in PULSES if model_path(f"rocknet-{p}.card.json").exists()},
        }


__all__ = ["RockNet"]
