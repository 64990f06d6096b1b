"""Training the record surrogate ``recordnet`` (extra ``train``): synthetic motions from the
published stochastic models (``stochastic``), labelled by the exact solver on random blocks,
a branch network over the record's history and a head over each block, exported to two ONNX
graphs (written with ``onnx.helper`` from the weights: no exporter involved) with a model card
and a dataset card.

The architecture (an operator network, after DeepONet): the branch, five strided 1-D
convolutions over the record's acceleration and velocity (``recordnet_features``), pooled by
mean and max over time, encodes the record once into ENCODING numbers; the head, a small MLP,
reads the encoding and one block's (ln(PGA / g tan theta_c), ln p, theta_c, r) and gives
P(overturn). A map of 3,600 blocks is one branch call and one head call (about 10,000 flops a
block), and a scaled record keeps its encoding: its amplitude enters the head alone.
"""

from __future__ import annotations

import json
import platform
import time
from pathlib import Path

import numpy as np

from .._version import __version__
from ..files import write_atomically
from ..surrogate.features import BRANCH_DT_S, BRANCH_SAMPLES, LOWPASS_HZ, block_features, branch_input

OPSET = 17
ENCODING = 64
CHANNELS = (2, 16, 32, 64, 64, 64)
KERNEL, STRIDE = 7, 2
HEAD = (96, 96)
#: The training domain: blocks over the default map (h/b 2-12, 1/p 0.1-1 s), r Housner's or
#: 0.5-0.95, records scaled to a PGA of 0.08-1.5 g, 30 s at 0.01 s.
DOMAIN = {
    "h_over_b": (2.0, 12.0),
    "inv_p_s": (0.1, 1.0),
    "r": (0.5, 0.95),
    "pga_g": (0.08, 1.5),
    "duration_s": 30.0,
    "dt_s": 0.01,
}


def make_dataset(n_records: int, blocks_per_record: int = 64, seed: int = 0, log=None) -> dict:
    """Synthetic records (unit PGA) scaled to a random PGA, and the exact verdicts of random
    blocks under each (``DOMAIN``)."""
    from ..dynamics.simulate import simulate
    from ..io.records import Record
    from ..model.block import Blocks
    from .stochastic import motion

    rng = np.random.default_rng(seed)
    dt, n = DOMAIN["dt_s"], blocks_per_record
    lo_pga, hi_pga = DOMAIN["pga_g"]
    out = {k: [] for k in ("x", "pga", "theta_c", "p", "r", "y", "pulse_like")}
    t0 = time.perf_counter()
    for i in range(n_records):
        acc, params = motion(rng, duration_s=DOMAIN["duration_s"], dt=dt)
        pga = float(np.exp(rng.uniform(np.log(lo_pga), np.log(hi_pga))))
        hb = rng.uniform(*DOMAIN["h_over_b"], n)
        p = 1.0 / rng.uniform(*DOMAIN["inv_p_s"], n)
        tc = np.arctan(1.0 / hb)
        r = np.where(rng.random(n) < 0.7, (1 - 1.5 * np.sin(tc) ** 2) ** 2, rng.uniform(*DOMAIN["r"], n))
        res = simulate(Blocks(tc, p, r), Record(acc_g=pga * acc, dt=dt), "exact")
        for key, value in (
            ("x", branch_input(acc, dt)),
            ("pga", pga),
            ("theta_c", tc),
            ("p", p),
            ("r", r),
            ("y", np.asarray(res.overturned, bool)),
            ("pulse_like", params["pulse_like"]),
        ):
            out[key].append(value)
        if log and (i + 1) % 500 == 0:
            log(f"{i + 1} of {n_records} records labelled ({time.perf_counter() - t0:.0f} s)")
    return {k: np.asarray(v) for k, v in out.items()}


def _net(torch):
    class Net(torch.nn.Module):
        def __init__(self):
            super().__init__()
            layers = []
            for a, b in zip(CHANNELS[:-1], CHANNELS[1:], strict=True):
                layers += [torch.nn.Conv1d(a, b, KERNEL, stride=STRIDE, padding=KERNEL // 2), torch.nn.ReLU()]
            self.conv = torch.nn.Sequential(*layers)
            self.proj = torch.nn.Linear(2 * CHANNELS[-1], ENCODING)
            widths = (ENCODING + 4, *HEAD)
            head = []
            for a, b in zip(widths[:-1], widths[1:], strict=True):
                head += [torch.nn.Linear(a, b), torch.nn.ReLU()]
            self.head = torch.nn.Sequential(*head, torch.nn.Linear(widths[-1], 1))

        def encode(self, x):
            h = self.conv(x)
            return self.proj(torch.cat([h.mean(-1), h.amax(-1)], 1))

        def forward(self, x, b):  # x: records x 2 x N, b: records x blocks x 4
            e = self.encode(x)[:, None, :].expand(-1, b.shape[1], -1)
            return self.head(torch.cat([e, b], -1)).squeeze(-1)

    return Net()


def train_recordnet(
    n_records: int = 3000,
    blocks_per_record: int = 64,
    seed: int = 0,
    epochs: int = 25,
    log=None,
    data: dict | None = None,
) -> dict:
    """Generate the data (or take ``data``), train, and return the weights, metrics and cards."""
    import torch

    say = log or (lambda _m: None)
    torch.manual_seed(seed)
    t_start = time.perf_counter()
    data = data if data is not None else make_dataset(n_records, blocks_per_record, seed, say)
    t_data = time.perf_counter() - t_start
    x = torch.from_numpy(np.asarray(data["x"], np.float32))
    b = torch.from_numpy(
        np.stack(
            [
                block_features(pg, tc, p, r)
                for pg, tc, p, r in zip(data["pga"], data["theta_c"], data["p"], data["r"], strict=True)
            ]
        )
    )
    y = torch.from_numpy(np.asarray(data["y"], np.float32))
    lifts = torch.from_numpy(np.asarray(data["pga"])[:, None] > np.tan(np.asarray(data["theta_c"])))
    order = np.random.default_rng(seed).permutation(len(x))
    n_val = max(1, len(x) // 10)
    val, train = order[:n_val], order[n_val:]
    net = _net(torch)
    opt = torch.optim.AdamW(net.parameters(), lr=2e-3, weight_decay=1e-4)
    sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, epochs)
    t_train = time.perf_counter()
    for epoch in range(epochs):
        net.train()
        perm = np.random.default_rng(seed + 1 + epoch).permutation(train)
        for s in range(0, len(perm), 32):
            j = torch.from_numpy(perm[s : s + 32])
            m = lifts[j]
            loss = torch.nn.functional.binary_cross_entropy_with_logits(net(x[j], b[j])[m], y[j][m])
            opt.zero_grad()
            loss.backward()
            opt.step()
        sched.step()
        error = _error(net, torch, x, b, y, lifts, val)
        say(f"epoch {epoch + 1} of {epochs}: validation cell error {error:.2%}")
    weights = _weights(net)
    val_error = _error(net, torch, x, b, y, lifts, val)
    return {
        "weights": weights,
        "metrics": {"synthetic_validation_cell_error": val_error, "synthetic_validation_records": int(n_val)},
        "timing_s": {"data": t_data, "training": time.perf_counter() - t_train},
        "seed": seed,
        "n_records": int(len(x)),
        "blocks_per_record": int(b.shape[1]),
        "epochs": epochs,
        "torch_model": net,
    }


def _error(net, torch, x, b, y, lifts, idx) -> float:
    net.eval()
    with torch.no_grad():
        j = torch.from_numpy(idx)
        said = (torch.sigmoid(net(x[j], b[j])) > 0.5) & lifts[j]
        return float((said != y[j].bool()).float().mean())


def _weights(net) -> dict:
    """The trained weights as numpy arrays, by the names the ONNX graphs use."""
    sd = {k: v.detach().numpy().astype(np.float32) for k, v in net.state_dict().items()}
    convs = sorted({int(k.split(".")[1]) for k in sd if k.startswith("conv.")})
    lins = sorted({int(k.split(".")[1]) for k in sd if k.startswith("head.")})
    return {
        "conv": [(sd[f"conv.{i}.weight"], sd[f"conv.{i}.bias"]) for i in convs],
        "proj": (sd["proj.weight"], sd["proj.bias"]),
        "head": [(sd[f"head.{i}.weight"], sd[f"head.{i}.bias"]) for i in lins],
    }


def to_onnx(weights: dict) -> tuple[bytes, bytes]:
    """The branch (x: 1 x 2 x N -> e: 1 x ENCODING) and the head (e, b: n x 4 -> p: n x 1) as
    float32 ONNX graphs; the head's first layer is split so that e enters once, broadcast."""
    import onnx
    from onnx import TensorProto, helper, numpy_helper

    def model(nodes, name, inputs, outputs, inits):
        graph = helper.make_graph(nodes, name, inputs, outputs, inits)
        m = helper.make_model(
            graph,
            opset_imports=[helper.make_opsetid("", OPSET)],
            producer_name="rockassess",
            producer_version=__version__,
        )
        m.ir_version = 8
        onnx.checker.check_model(m)
        return m.SerializeToString()

    inits, nodes, prev = [], [], "x"
    for i, (w, bias) in enumerate(weights["conv"]):
        inits += [numpy_helper.from_array(w, f"C{i}"), numpy_helper.from_array(bias, f"CB{i}")]
        nodes += [
            helper.make_node(
                "Conv",
                [prev, f"C{i}", f"CB{i}"],
                [f"c{i}"],
                kernel_shape=[KERNEL],
                strides=[STRIDE],
                pads=[KERNEL // 2, KERNEL // 2],
            ),
            helper.make_node("Relu", [f"c{i}"], [f"r{i}"]),
        ]
        prev = f"r{i}"
    pw, pb = weights["proj"]
    inits += [numpy_helper.from_array(pw.T.copy(), "PW"), numpy_helper.from_array(pb, "PB")]
    nodes += [
        helper.make_node("ReduceMean", [prev], ["mean"], axes=[2], keepdims=0),
        helper.make_node("ReduceMax", [prev], ["max"], axes=[2], keepdims=0),
        helper.make_node("Concat", ["mean", "max"], ["pooled"], axis=1),
        helper.make_node("Gemm", ["pooled", "PW", "PB"], ["e"]),
    ]
    branch = model(
        nodes,
        "recordnet_branch",
        [helper.make_tensor_value_info("x", TensorProto.FLOAT, [1, 2, BRANCH_SAMPLES])],
        [helper.make_tensor_value_info("e", TensorProto.FLOAT, [1, ENCODING])],
        inits,
    )
    (w0, b0), *rest = weights["head"]
    inits = [
        numpy_helper.from_array(w0[:, :ENCODING].T.copy(), "WE"),
        numpy_helper.from_array(b0, "B0"),
        numpy_helper.from_array(w0[:, ENCODING:].T.copy(), "WB"),
    ]
    nodes = [
        helper.make_node("Gemm", ["e", "WE", "B0"], ["ue"]),
        helper.make_node("MatMul", ["b", "WB"], ["ub"]),
        helper.make_node("Add", ["ub", "ue"], ["z0"]),
        helper.make_node("Relu", ["z0"], ["h0"]),
    ]
    prev = "h0"
    for i, (w, bias) in enumerate(rest, start=1):
        inits += [numpy_helper.from_array(w.T.copy(), f"W{i}"), numpy_helper.from_array(bias, f"B{i}")]
        nodes.append(helper.make_node("Gemm", [prev, f"W{i}", f"B{i}"], [f"z{i}"]))
        prev = f"z{i}"
        if i < len(rest):
            nodes.append(helper.make_node("Relu", [prev], [f"h{i}"]))
            prev = f"h{i}"
    nodes.append(helper.make_node("Sigmoid", [prev], ["p"]))
    head = model(
        nodes,
        "recordnet_head",
        [
            helper.make_tensor_value_info("e", TensorProto.FLOAT, [1, ENCODING]),
            helper.make_tensor_value_info("b", TensorProto.FLOAT, ["n", 4]),
        ],
        [helper.make_tensor_value_info("p", TensorProto.FLOAT, ["n", 1])],
        inits,
    )
    return branch, head


def check_export(result: dict, branch: bytes, head: bytes) -> float:
    """The largest gap in probability between torch and onnxruntime on 20 validation-like
    inputs; the export is refused above 1e-4."""
    import onnxruntime as ort
    import torch

    from .stochastic import motion

    rng = np.random.default_rng(1)
    xb = np.stack([branch_input(motion(rng, 30.0, 0.01)[0], 0.01) for _ in range(4)])
    blocks = block_features(0.4, np.full(50, 0.2), np.linspace(1, 10, 50), np.full(50, 0.8))
    net = result["torch_model"]
    net.eval()
    with torch.no_grad():
        want = torch.sigmoid(net(torch.from_numpy(xb), torch.from_numpy(np.stack([blocks] * 4)))).numpy()
    sb = ort.InferenceSession(branch, providers=["CPUExecutionProvider"])
    sh = ort.InferenceSession(head, providers=["CPUExecutionProvider"])
    got = np.stack(
        [sh.run(None, {"e": sb.run(None, {"x": xb[i : i + 1]})[0], "b": blocks})[0].ravel() for i in range(4)]
    )
    gap = float(np.max(np.abs(got - want)))
    if not gap <= 1e-4:
        raise RuntimeError(f"ONNX and torch disagree by {gap:.3g} (> 1e-4); not exporting")
    return gap


def cards(result: dict, gap: float, validation: dict) -> tuple[dict, dict]:
    """The model card and the dataset card."""
    from .stochastic import CITATIONS, RANGES

    model_card = {
        "name": "recordnet",
        "kind": "record surrogate: P(overturn) of a block under a recorded horizontal motion",
        "architecture": {
            "branch": {
                "input": {
                    "channels": ["acceleration / PGA", "velocity / (PGA x 1 s)"],
                    "dt_s": BRANCH_DT_S,
                    "samples": BRANCH_SAMPLES,
                    "lowpass_hz": LOWPASS_HZ,
                    "lowpass": "zero-phase Butterworth gain, order 4, by FFT",
                },
                "conv1d_channels": list(CHANNELS),
                "kernel": KERNEL,
                "stride": STRIDE,
                "pooling": "mean and max over time",
                "encoding": ENCODING,
            },
            "head": {
                "inputs": ["ln(PGA / (g tan theta_c))", "ln(p x 1 s)", "theta_c (rad)", "r"],
                "hidden": list(HEAD),
                "activation": "relu",
                "output": "sigmoid",
            },
        },
        "input_domain": DOMAIN,
        "training": {
            "seed": result["seed"],
            "records": result["n_records"],
            "blocks_per_record": result["blocks_per_record"],
            "epochs": result["epochs"],
            "labels": "exact solver (rtol 1e-10), overturned or not",
            "data_s": result["timing_s"]["data"],
            "training_s": result["timing_s"]["training"],
            "dataset_card": "recordnet.dataset.json",
        },
        "metrics": {**result["metrics"], **validation},
        "onnx": {
            "opset": OPSET,
            "max_abs_diff_vs_torch": gap,
            "files": ["recordnet-branch.onnx", "recordnet-head.onnx"],
        },
        "not_to_be_trusted": [
            "blocks outside h/b 2-12 or 1/p 0.1-1 s, or records scaled outside a PGA of 0.08-1.5 g (flagged)",
            "records whose strong motion lasts longer than the 30.7 s window the branch reads (flagged)",
            "records sampled more coarsely than 0.02 s (flagged)",
            "vertical shaking (the network knows horizontal motion alone)",
            "motions unlike the stochastic models' (e.g. many strong pulses, very long-period fling)",
        ],
        "versions": _versions(),
    }
    dataset_card = {
        "name": "recordnet training set",
        "generator": "rockassess.training.stochastic.motion (seeded)",
        "models": list(CITATIONS),
        "parameter_ranges": {k: list(v) for k, v in RANGES.items()},
        "pulse_like_share": 0.6,
        "blocks": DOMAIN,
        "records": result["n_records"],
        "blocks_per_record": result["blocks_per_record"],
        "seed": result["seed"],
        "recorded_motions": "none: the shared records are kept out of training and used for validation only",
    }
    return model_card, dataset_card


def map_errors(branch: bytes, head: bytes, records, grid: int = 60) -> dict:
    """Per record component ("file: station.component"), the share of a grid x grid default map's
    cells where the exported network and the exact solver disagree, split into missed overturns
    and false alarms."""
    import onnxruntime as ort

    from ..dynamics import maps

    sb = ort.InferenceSession(branch, providers=["CPUExecutionProvider"])
    sh = ort.InferenceSession(head, providers=["CPUExecutionProvider"])
    hb, ip = maps.grid_axes(n=grid)
    blocks = maps.grid_blocks(hb, ip)
    out = {}
    for rec in records:
        exact = np.asarray(maps.exact_map(rec, hb, ip)["overturned"], bool).ravel()
        e = sb.run(None, {"x": branch_input(rec.acc_g, rec.dt)[None]})[0]
        lifts = rec.pga_g > np.tan(blocks.theta_c)
        said = np.zeros(exact.size, bool)
        if lifts.any():
            b = block_features(rec.pga_g, blocks.theta_c[lifts], blocks.p[lifts], blocks.r[lifts])
            said[lifts] = sh.run(None, {"e": e, "b": b})[0].ravel() > 0.5
        out[f"{Path(rec.source).name}: {rec.name}"] = {
            "error": float(np.mean(said != exact)),
            "missed": float(np.mean(~said & exact)),
            "false_alarm": float(np.mean(said & ~exact)),
            "exact_overturned": float(exact.mean()),
        }
    return out


def build(
    n_records: int, seed: int, epochs: int, validation_records, out, command: str = "", log=None
) -> tuple[dict, list[Path]]:
    """The whole of ``rockassess train --record``: data, training, export (checked against torch),
    errors on the validation records (never trained on), both cards, written to ``out``."""
    result = train_recordnet(n_records, seed=seed, epochs=epochs, log=log)
    branch, head = to_onnx(result["weights"])
    gap = check_export(result, branch, head)
    per_record = map_errors(branch, head, validation_records) if validation_records else {}
    errors = [v["error"] for v in per_record.values()]
    validation = {
        "shared_records": per_record,
        "shared_records_median_cell_error": float(np.median(errors)) if errors else None,
    }
    model_card, dataset_card = cards(result, gap, validation)
    model_card["training"]["command"] = command
    return model_card, write_model(branch, head, model_card, dataset_card, out)


def write_model(branch: bytes, head: bytes, model_card: dict, dataset_card: dict, folder) -> list[Path]:
    """Write the two graphs and the cards atomically into ``folder``."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for name, payload in (
        ("recordnet-branch.onnx", branch),
        ("recordnet-head.onnx", head),
        ("recordnet.card.json", (json.dumps(model_card, indent=2) + "\n").encode()),
        ("recordnet.dataset.json", (json.dumps(dataset_card, indent=2) + "\n").encode()),
    ):
        out.append(write_atomically(folder / name, payload))
    return out


def _versions() -> dict:
    import onnxruntime
    import torch

    return {
        "rockassess": __version__,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "torch": torch.__version__,
        "onnxruntime": onnxruntime.__version__,
        "machine": platform.machine(),
    }


__all__ = [
    "DOMAIN",
    "ENCODING",
    "OPSET",
    "build",
    "cards",
    "check_export",
    "make_dataset",
    "map_errors",
    "to_onnx",
    "train_recordnet",
    "write_model",
]
