"""Surrogates: the paper's network exactly as published, rocknet as measured, training end to end."""

import json
import math

import numpy as np
import pytest
from rockassess_models import path as model_path
from typer.testing import CliRunner

import rockassess as ra
from rockassess.cli import app
from rockassess.surrogate.contract import get_surrogate
from rockassess.training.datasets import label_exact, sample_uniform
from rockassess.training.modelcards import compare_on_paper_domain

PULSES = ["sine", "cosine", "ricker", "tricker", "rect"]


def _eq11(weights, lo, hi, x):
    """Eq. (11)-(12) written out term by term, from the shared transcription."""
    xbar = [2 * (x[j] - lo[j]) / (hi[j] - lo[j]) - 1 for j in range(4)]
    total = weights["b2"]
    for i in range(len(weights["b1"])):
        total += weights["w2"][i] * math.tanh(
            sum(weights["w1"][i][j] * xbar[j] for j in range(4)) + weights["b1"][i]
        )
    if total >= 0:  # the logistic 1 / (1 + e^-z), without overflow either side
        return 1.0 / (1.0 + math.exp(-total))
    return math.exp(total) / (1.0 + math.exp(total))


@pytest.mark.parametrize("pulse", PULSES)
def test_paper_mlp_is_equation_11_with_the_published_weights(pulse, shared_dir):
    ref = json.loads((shared_dir / "reference/paper_nn_weights.json").read_text())
    rng = np.random.default_rng(11)
    lo, hi = np.array(ref["input_min"]), np.array(ref["input_max"])
    x = lo + (hi - lo) * rng.random((200, 4))
    got = get_surrogate("paper-mlp").predict_arrays(
        pulse, x[:, 0], x[:, 2], np.arctan(x[:, 1]), x[:, 3], np.full(200, 0.8)
    )
    expect = [_eq11(ref["pulses"][pulse], lo, hi, row) for row in x]
    np.testing.assert_allclose(got["probability"], expect, rtol=1e-12, atol=1e-15)
    assert got["in_domain"].all()


def test_paper_mlp_flags_what_it_was_not_trained_on():
    model = get_surrogate("paper-mlp")
    out = model.predict_arrays(
        "sine",
        np.array([1.0, 5.0, 1.0]),
        np.array([5.0, 5.0, 5.0]),
        np.arctan([0.2, 0.2, 0.2]),
        np.array([2.0, 2.0, 2.0]),
        np.array([0.8, 0.8, 0.9]),
    )
    assert list(out["in_domain"]) == [True, False, False]  # A_PG above 4 g; r is not 0.8
    assert np.all(np.isfinite(out["probability"]))


def test_paper_mlp_card_states_its_measured_accuracy():
    card = get_surrogate("paper-mlp").card()
    assert set(card["metrics"]) == set(PULSES)
    assert all(0.5 < m["accuracy"] < 1 for m in card["metrics"].values())
    assert card["test_set"]["seed"] and card["command"]


@pytest.mark.parametrize("pulse", PULSES)
def test_rocknet_card_meets_its_targets(pulse):
    card = json.loads(model_path(f"rocknet-{pulse}.card.json").read_text())
    m = card["metrics"]
    assert m["uniform_test_accuracy"] >= 0.995 and m["uniform_test_size"] >= 10000
    cmp = m["paper_domain_comparison"]
    assert cmp["rocknet_accuracy_shared"] > cmp["paper_mlp_accuracy_shared"]
    assert card["onnx"]["max_abs_diff_vs_torch"] <= 1e-5
    ranges = card["input_ranges"]
    assert ranges["theta_c"][0] <= 0.05 and ranges["theta_c"][1] >= 0.4
    assert ranges["omega_ratio"] == [0.5, 8.0] and ranges["amplification"] == [1.0, 8.0]
    assert ranges["r"][0] <= 0.5 and ranges["r"][1] >= 0.95
    assert model_path(f"rocknet-{pulse}.onnx").stat().st_size < 1_000_000


@pytest.mark.parametrize("pulse", PULSES)
def test_rocknet_agreement_recomputed_on_a_fresh_sample(pulse):
    """The card's number, recomputed on 1500 new cases (binomial noise: 99 % floor)."""
    cases = label_exact(pulse, sample_uniform(1500, seed=777))
    prob = get_surrogate("rocknet").predict_features(pulse, cases.features())
    assert np.mean((prob > 0.5) == cases.overturned) >= 0.99
    cmp = compare_on_paper_domain(pulse, 3000, seed=778)
    assert cmp["rocknet_accuracy_shared"] > cmp["paper_mlp_accuracy_shared"]


def test_predict_batch_and_single_block():
    pulse = ra.pulse("sine", amplitude=0.5, frequency=0.68)  # w/p = 2 for p = 2.14
    blocks = ra.Blocks.from_alpha_p([0.25, 0.25, 0.25], [2.14, 2.14, 2.14], r=0.8)
    res = ra.predict(blocks, pulse, amplitude_scale=[0.5, 1.0, 3.0])
    assert res.probability.shape == (3,) and res.probability[0] == 0.0  # below uplift: exact zero
    exact = ra.simulate(blocks, pulse, amplitude_scale=[0.5, 1.0, 3.0])
    assert list(res.overturned) == list(exact.overturned)
    one = ra.predict(ra.Block.from_alpha_p(0.25, 2.14, r=0.8), pulse, "paper-mlp")
    assert isinstance(one.probability, float) and isinstance(one.in_domain, bool)
    with pytest.raises(ra.RockassessError, match="idealised pulses"):
        ra.predict(blocks, ra.Record(acc_g=np.zeros(10), dt=0.01))


def test_predict_cli_json():
    res = CliRunner().invoke(
        app,
        [
            "predict",
            "--pulse",
            "ricker",
            "--amplitude",
            "0.6",
            "--frequency",
            "0.8",
            "--alpha-c",
            "0.2",
            "--p",
            "2",
            "--json",
        ],
    )
    assert res.exit_code == 0, res.stderr
    data = json.loads(res.stdout)
    assert 0 <= data["probability"] <= 1 and data["in_domain"] is True


@pytest.mark.slow
def test_a_small_training_run_goes_end_to_end(tmp_path):
    pytest.importorskip("torch")
    from rockassess.training.rocknet import run_onnx, train_rocknet, write_model

    result = train_rocknet("sine", n_samples=3000, seed=5, hidden=(16, 16), max_epochs=15, n_test=400)
    card = result["card"]
    assert card["onnx"]["max_abs_diff_vs_torch"] <= 1e-5 and card["onnx"]["opset"] == 17
    paths = write_model(result, tmp_path)
    assert [p.name for p in paths] == ["rocknet-sine.onnx", "rocknet-sine.card.json"]
    import onnxruntime as ort

    from rockassess.training.rocknet import feature_transform

    x = sample_uniform(300, seed=9).features()
    sess = ort.InferenceSession(str(paths[0]), providers=["CPUExecutionProvider"])
    from_disk = sess.run(None, {"f": feature_transform(x).astype(np.float32)})[0].ravel()
    np.testing.assert_allclose(from_disk, run_onnx(result["onnx"], x), atol=1e-7)
    assert card["metrics"]["uniform_test_accuracy"] > 0.8  # a small run, but a real one
    assert json.loads(paths[1].read_text())["dataset"]["size"] == 3000
