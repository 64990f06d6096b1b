"""rocknet, in one place: its inputs (features and their documented ranges), its training
(exact-labelled data, a torch MLP, an ONNX graph) and its model card.

Training needs the ``train`` extra (torch, imported only there). Prediction does not: the
ONNX graph is written with ``onnx.helper`` from the trained weights (fixed opset, no exporter
involved) and served by onnxruntime (the ``rocknet`` surrogate plugin, which reads its
features from here); the export is checked against torch to 1e-5 before anything is written.
"""

from __future__ import annotations

import datetime
import json
import math
import platform
import time
from pathlib import Path

import numpy as np

from .._version import __version__
from ..files import write_atomically
from .datasets import RANGES, Cases, edge_refined, label_exact, near_edge, sample_uniform

OPSET = 17
#: The raw features, in column order.
FEATURES = ("amplification", "omega_ratio", "theta_c", "r")


def feature_transform(x: np.ndarray) -> np.ndarray:
    """Raw features (amplification, w/p, theta_c, r) to the networks': logs of the first two.

    Parameters
    ----------
    x : numpy.ndarray
        (n, 4) raw features.

    Returns
    -------
    numpy.ndarray
        (n, 4) float64, as the networks read them.
    """
    out = np.array(x, dtype=np.float64, copy=True)
    out[:, :2] = np.log(out[:, :2])
    return out


def _scaling(ranges: dict):
    lo = feature_transform(np.array([[v[0] for v in ranges.values()]]))[0]
    hi = feature_transform(np.array([[v[1] for v in ranges.values()]]))[0]
    return lo, hi


def _split(n: int, seed: int, fractions=(0.8, 0.1)):
    idx = np.random.default_rng(seed).permutation(n)
    a, b = int(fractions[0] * n), int((fractions[0] + fractions[1]) * n)
    return idx[:a], idx[a:b], idx[b:]


def train_rocknet(
    pulse: str,
    n_samples: int = 60000,
    seed: int = 0,
    hidden: tuple = (40, 40, 40),
    max_epochs: int = 300,
    patience: int = 25,
    batch: int = 512,
    lr: float = 3e-3,
    edge_fraction: float = 0.4,
    ranges: dict = RANGES,
    n_test: int = 20000,
    smoothing: float = 0.002,
    weight_decay: float = 1e-3,
    log=None,
) -> dict:
    """Generate data, train, and return the model as arrays plus its metrics and card fields.

    Targets are smoothed to (smoothing, 1 - smoothing), which bounds the logits.
    """
    import torch

    torch.manual_seed(seed)
    torch.set_num_threads(max(1, torch.get_num_threads()))
    t_start = time.perf_counter()
    data = edge_refined(pulse, n_samples, seed, ranges, edge_fraction)
    t_data = time.perf_counter() - t_start
    lo, hi = _scaling(ranges)
    tr, va, te = _split(len(data), seed)

    layers, width = [], 4
    for h in hidden:
        layers += [torch.nn.Linear(width, h), torch.nn.ReLU()]
        width = h
    layers.append(torch.nn.Linear(width, 1))
    net = torch.nn.Sequential(*layers)
    scale = torch.tensor(2.0 / (hi - lo), dtype=torch.float32)
    shift = torch.tensor(lo, dtype=torch.float32)

    def forward(f):
        """Network features (log amplification, log w/p, theta_c, r) to logits, as the ONNX graph."""
        return net((f - shift) * scale - 1.0).squeeze(-1)

    overturned = data.overturned
    assert overturned is not None  # edge_refined labels every case
    xt = torch.tensor(feature_transform(data.features()), dtype=torch.float32)
    yt = torch.tensor(np.where(overturned, 1.0 - smoothing, smoothing).astype(np.float32))
    opt = torch.optim.AdamW(net.parameters(), lr=lr, weight_decay=weight_decay)
    sched = torch.optim.lr_scheduler.ReduceLROnPlateau(opt, factor=0.5, patience=patience // 3)
    loss_fn = torch.nn.BCEWithLogitsLoss()
    best, best_state, stale, epochs = math.inf, None, 0, 0
    gen = torch.Generator().manual_seed(seed)
    t_train = time.perf_counter()
    for epoch in range(max_epochs):
        epochs = epoch + 1
        perm = torch.tensor(tr)[torch.randperm(len(tr), generator=gen)]
        for k in range(0, len(perm), batch):
            b = perm[k : k + batch]
            opt.zero_grad()
            loss = loss_fn(forward(xt[b]), yt[b])
            loss.backward()
            opt.step()
        with torch.no_grad():
            val = float(loss_fn(forward(xt[va]), yt[va]))
        sched.step(val)
        if val < best - 1e-6:
            best, stale = val, 0
            best_state = {k: v.clone() for k, v in net.state_dict().items()}
        else:
            stale += 1
        if log and epoch % 10 == 0:
            log(f"{pulse}: epoch {epoch}, validation loss {val:.4f}")
        if stale >= patience:
            break
    assert best_state is not None  # at least one epoch ran
    net.load_state_dict(best_state)
    train_s = time.perf_counter() - t_train
    linears = [m for m in net if isinstance(m, torch.nn.Linear)]
    weights = [(m.weight.detach().numpy().copy(), m.bias.detach().numpy().copy()) for m in linears]

    def torch_prob(x_raw):
        with torch.no_grad():
            return torch.sigmoid(forward(torch.tensor(feature_transform(x_raw), dtype=torch.float32))).numpy()

    test_split_acc = float(np.mean((torch_prob(data.features()[te]) > 0.5) == overturned[te]))

    model = {"pulse": pulse, "weights": weights, "lo": lo, "hi": hi, "ranges": ranges}
    onnx_bytes = to_onnx(model)
    probe = np.concatenate([data.features()[te[:2000]], sample_uniform(2000, seed + 7, ranges).features()])
    onnx_p = run_onnx(onnx_bytes, probe)
    torch_p = torch_prob(probe)
    onnx_gap = float(np.max(np.abs(onnx_p - torch_p)))
    if not onnx_gap <= 1e-5:
        raise RuntimeError(f"ONNX and torch disagree by {onnx_gap:.3g} (> 1e-5); not exporting")

    test = label_exact(pulse, sample_uniform(n_test, seed + 1000, ranges))
    metrics = measure(onnx_bytes, pulse, test)
    return {
        "model": model,
        "onnx": onnx_bytes,
        "card": {
            "name": f"rocknet-{pulse}",
            "pulse": pulse,
            "kind": "binary classifier: P(overturn)",
            "inputs": ["amplification a_p/(g tan theta_c)", "omega_ratio w/p", "theta_c [rad]", "r"],
            "input_ranges": {k: list(v) for k, v in ranges.items()},
            "architecture": f"4 -> {' -> '.join(map(str, hidden))} -> 1, ReLU, logistic output; "
            "inputs log(amplification), log(w/p), theta_c, r scaled to [-1, 1]",
            "dataset": {
                "size": len(data),
                "sampling": f"uniform in the ranges, plus {edge_fraction:.0%} "
                "drawn as verdict-changing neighbour pairs at the overturning boundary",
                "labels": "exact solver (default tolerances), one similarity batch",
                "split": "80/10/10 train/validation/test by seed",
                "overturned_fraction": float(overturned.mean()),
            },
            "seed": seed,
            "epochs": epochs,
            "early_stopping": f"patience {patience} on validation loss",
            "training_time_s": round(train_s, 2),
            "data_time_s": round(t_data, 2),
            "onnx": {"opset": OPSET, "max_abs_diff_vs_torch": onnx_gap},
            "metrics": {"split_test_accuracy": test_split_acc, **metrics},
            "command": (
                f"rockassess train --pulse {pulse} --samples {n_samples} --seed {seed} "
                f"--epochs {max_epochs} --test-size {n_test} --hidden {','.join(map(str, hidden))}"
            ),
            "date": datetime.date.today().isoformat(),
            "versions": _versions(),
        },
    }


def measure(onnx_bytes: bytes, pulse: str, test: Cases) -> dict:
    """Agreement with exact on labelled uniform test cases, overall and near band edges."""
    prob = run_onnx(onnx_bytes, test.features())
    agree = (prob > 0.5) == test.overturned
    edge = near_edge(pulse, test)
    return {
        "uniform_test_size": len(test),
        "uniform_test_accuracy": float(agree.mean()),
        "near_edge_cases": int(edge.sum()),
        "near_edge_accuracy": float(agree[edge].mean()) if edge.any() else None,
        "near_edge_definition": "verdict changes within +-2 % of the amplitude",
    }


def to_onnx(model: dict) -> bytes:
    """The MLP as a float32 ONNX graph: network features in, P(overturn) out (scaling inside).

    The logs of ``feature_transform`` are taken outside the graph, in float64: a sharp
    classifier amplifies the last-bit differences between log implementations (torch's and
    onnxruntime's differ by ~2e-5 in probability near the boundary); without them the two
    agree to ~1e-7.
    """
    import onnx
    from onnx import TensorProto, helper, numpy_helper

    lo, hi = model["lo"], model["hi"]
    inits = [
        numpy_helper.from_array(lo.astype(np.float32), "lo"),
        numpy_helper.from_array((2.0 / (hi - lo)).astype(np.float32), "scale"),
        numpy_helper.from_array(np.array([1.0], np.float32), "one"),
    ]
    nodes = [
        helper.make_node("Sub", ["f", "lo"], ["f0"]),
        helper.make_node("Mul", ["f0", "scale"], ["f1"]),
        helper.make_node("Sub", ["f1", "one"], ["h0"]),
    ]
    prev = "h0"
    for i, (w, b) in enumerate(model["weights"]):
        inits += [
            numpy_helper.from_array(w.T.astype(np.float32), f"W{i}"),
            numpy_helper.from_array(b.astype(np.float32), f"B{i}"),
        ]
        nodes.append(helper.make_node("Gemm", [prev, f"W{i}", f"B{i}"], [f"z{i}"]))
        prev = f"z{i}"
        if i < len(model["weights"]) - 1:
            nodes.append(helper.make_node("Relu", [prev], [f"a{i}"]))
            prev = f"a{i}"
    nodes.append(helper.make_node("Sigmoid", [prev], ["p"]))
    graph = helper.make_graph(
        nodes,
        f"rocknet_{model['pulse']}",
        [helper.make_tensor_value_info("f", TensorProto.FLOAT, ["n", 4])],
        [helper.make_tensor_value_info("p", TensorProto.FLOAT, ["n", 1])],
        inits,
    )
    onnx_model = helper.make_model(
        graph,
        opset_imports=[helper.make_opsetid("", OPSET)],
        producer_name="rockassess",
        producer_version=__version__,
    )
    onnx_model.ir_version = 8
    onnx.checker.check_model(onnx_model)
    return onnx_model.SerializeToString()


def run_onnx(onnx_bytes: bytes, features: np.ndarray) -> np.ndarray:
    """P(overturn) of raw features (n, 4) through onnxruntime (logs taken here, in float64)."""
    import onnxruntime as ort

    sess = ort.InferenceSession(onnx_bytes, providers=["CPUExecutionProvider"])
    f = feature_transform(np.asarray(features, dtype=np.float64)).astype(np.float32)
    return sess.run(None, {"f": f})[0].ravel()


def write_model(result: dict, folder) -> list[Path]:
    """Write rocknet-<pulse>.onnx and its card atomically into ``folder``."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    name = result["card"]["name"]
    paths = [folder / f"{name}.onnx", folder / f"{name}.card.json"]
    payloads = [result["onnx"], (json.dumps(result["card"], indent=2) + "\n").encode()]
    for path, payload in zip(paths, payloads, strict=True):
        write_atomically(path, payload)
    return paths


def _versions() -> dict:
    import numba
    import onnxruntime
    import scipy
    import torch

    return {
        "rockassess": __version__,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "numba": numba.__version__,
        "torch": torch.__version__,
        "onnxruntime": onnxruntime.__version__,
        "machine": platform.machine(),
    }


__all__ = [
    "FEATURES",
    "OPSET",
    "RANGES",
    "feature_transform",
    "measure",
    "run_onnx",
    "to_onnx",
    "train_rocknet",
    "write_model",
]
