"""Measured accuracy of the surrogates against the exact solver, for their model cards.

``python -m rockassess.training.modelcards`` rewrites ``models/paper_mlp.card.json`` (the paper gives
no accuracy for its network) and adds the paper-domain comparison to each rocknet card.
The test sets are drawn by seed and documented in the cards.
"""

from __future__ import annotations

import datetime
import json
import sys
from pathlib import Path

import numpy as np

from ..surrogate.contract import get_surrogate
from .datasets import Cases, label_exact

PAPER_LO = np.array([0.05, 0.05, 0.628, 0.5])  # A_PG (g), alpha_c (g), omega (rad/s), p (rad/s)
PAPER_HI = np.array([4.0, 0.3, 41.88, 5.0])
PAPER_R = 0.8


def paper_domain_cases(n: int, seed: int) -> tuple[np.ndarray, Cases]:
    """n cases uniform in the paper's published input ranges (r = 0.8): physical and dimensionless."""
    rng = np.random.default_rng(seed)
    x = PAPER_LO + (PAPER_HI - PAPER_LO) * rng.random((n, 4))
    theta_c = np.arctan(x[:, 1])
    cases = Cases(
        amplification=x[:, 0] / x[:, 1], omega_ratio=x[:, 2] / x[:, 3], theta_c=theta_c, r=np.full(n, PAPER_R)
    )
    return x, cases


def compare_on_paper_domain(pulse: str, n: int, seed: int) -> dict:
    """Agreement with exact of paper-mlp and rocknet on the same paper-domain cases.

    rocknet is scored where it is in its documented ranges (below uplift it is exact);
    both are scored on those same cases, and paper-mlp also on all of them.
    """
    x, cases = paper_domain_cases(n, seed)
    uplift = cases.amplification > 1.0
    lab = label_exact(pulse, cases.subset(np.flatnonzero(uplift)))
    truth = np.zeros(n, bool)
    truth[uplift] = lab.overturned
    args = (x[:, 0], x[:, 2], cases.theta_c, x[:, 3], cases.r)
    paper = get_surrogate("paper-mlp").predict_arrays(pulse, *args)
    ours = get_surrogate("rocknet").predict_arrays(pulse, *args)
    both = ours["in_domain"] & paper["in_domain"]
    agree_p = (paper["probability"] > 0.5) == truth
    agree_o = (ours["probability"] > 0.5) == truth
    return {
        "cases": n,
        "seed": seed,
        "shared_in_domain": int(both.sum()),
        "paper_mlp_accuracy_all": float(agree_p.mean()),
        "paper_mlp_accuracy_shared": float(agree_p[both].mean()),
        "rocknet_accuracy_shared": float(agree_o[both].mean()),
    }


def paper_mlp_card(n: int = 20000, seed: int = 2026) -> dict:
    """The paper-mlp model card: its inputs and the agreement with exact we measured."""
    per_pulse = {}
    for pulse in get_surrogate("paper-mlp").pulses:
        x, cases = paper_domain_cases(n, seed)
        uplift = cases.amplification > 1.0
        lab = label_exact(pulse, cases.subset(np.flatnonzero(uplift)))
        truth = np.zeros(n, bool)
        truth[uplift] = lab.overturned
        prob = get_surrogate("paper-mlp").predict_arrays(
            pulse, x[:, 0], x[:, 2], cases.theta_c, x[:, 3], cases.r
        )["probability"]
        pred = prob > 0.5
        per_pulse[pulse] = {
            "accuracy": float(np.mean(pred == truth)),
            "false_safe": float(np.mean(~pred & truth)),
            "false_overturn": float(np.mean(pred & ~truth)),
            "overturned_fraction": float(truth.mean()),
        }
    return {
        "name": "paper-mlp",
        "kind": "binary classifier: P(overturn), the paper's Eq. (11)-(12)",
        "inputs": ["A_PG [g]", "alpha_c [g]", "omega [rad/s]", "p [rad/s]"],
        "input_ranges": {
            "A_PG_g": [0.05, 4.0],
            "alpha_c_g": [0.05, 0.3],
            "omega_rad_s": [0.628, 41.88],
            "p_rad_s": [0.5, 5.0],
            "r": PAPER_R,
        },
        "weights": "models/paper_mlp_weights.json (Tables 1-5, transcribed; two decimals)",
        "test_set": {
            "size_per_pulse": n,
            "seed": seed,
            "sampling": "uniform in the published input "
            "ranges, r = 0.8; labels from the exact solver at default tolerances",
        },
        "metrics": per_pulse,
        "command": "python -m rockassess.training.modelcards",
        "date": datetime.date.today().isoformat(),
    }


def main(folder: str = "models", n: int = 20000) -> None:
    folder = Path(folder)
    card = paper_mlp_card(n)
    (folder / "paper_mlp.card.json").write_text(json.dumps(card, indent=2) + "\n")
    print(json.dumps(card["metrics"], indent=1))
    for pulse in get_surrogate("paper-mlp").pulses:
        path = folder / f"rocknet-{pulse}.card.json"
        if not path.exists():
            continue
        rc = json.loads(path.read_text())
        rc["metrics"]["paper_domain_comparison"] = compare_on_paper_domain(pulse, n, 2027)
        path.write_text(json.dumps(rc, indent=2) + "\n")
        print(pulse, rc["metrics"]["paper_domain_comparison"])


if __name__ == "__main__":  # pragma: no cover
    main(*sys.argv[1:2])
