"""The record surrogate: a plugin that answers blocks under a recorded
motion without the exact map, trained reproducibly on synthetic motions only, served by
onnxruntime, dispatched on its declaration, and measured against the exact maps of records it
never saw."""

import json
import warnings
from pathlib import Path

import numpy as np
import pytest

import rockassess as ra
from rockassess.cli import main
from rockassess.dynamics import maps
from rockassess.surrogate.contract import get_surrogate, predict_record

REPO = Path(ra.__file__).resolve().parents[1]
EXAMPLES = [REPO / "records" / "synthetic_ricker.mseed", REPO / "records" / "synthetic_sine.mseed"]
CARD = json.loads((REPO / "models" / "recordnet.card.json").read_text())


def test_the_contract_kit_passes_and_the_core_dispatches_on_the_declaration(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["plugins", "check", "recordnet"])
    assert exit_info.value.code == 0, capsys.readouterr()
    model = get_surrogate("recordnet", "record")
    assert model.excitations == ("record",)
    with pytest.raises(ra.RockassessError, match="answers records, not pulses"):
        get_surrogate("recordnet", "pulse")
    with pytest.raises(ra.RockassessError, match="not records"):
        get_surrogate("rocknet", "record")


@pytest.mark.filterwarnings("ignore::rockassess.io.records.DroppedComponentWarning")
def test_a_scaled_record_keeps_its_encoding():
    """Fragility levels and margins scale the record: its encoding does not change, and the
    answer for a factor k equals the answer for the record scaled by k."""
    rec = ra.read_record(EXAMPLES[0], component="E")[0]
    model = get_surrogate("recordnet")
    e1, e2 = model.encode(rec.acc_g, rec.dt), model.encode(2.0 * rec.acc_g, rec.dt)
    np.testing.assert_allclose(e1, e2, rtol=1e-5, atol=1e-6)
    blocks = maps.grid_blocks(np.linspace(2, 12, 8), np.linspace(0.1, 1.0, 8))
    a = predict_record(blocks, rec, amplitude_scale=2.0).probability
    b = predict_record(blocks, rec.with_(acc_g=2.0 * rec.acc_g)).probability
    np.testing.assert_allclose(a, b, atol=1e-5)


def test_the_training_domain_is_flagged_never_silently_extrapolated():
    rec = ra.Record(acc_g=0.3 * np.sin(np.linspace(0, 60, 20001)) * np.hanning(20001), dt=0.01)  # 200 s
    tall = ra.Blocks(np.arctan(np.array([1 / 20.0, 1 / 6.0])), np.array([3.0, 3.0]), np.array([0.8, 0.8]))
    res = predict_record(tall, rec)
    assert list(res.in_domain) == [False, True]  # h/b 20 lies outside 2-12
    assert any("longer than" in why for why in res.record_outside)
    coarse = ra.Record(acc_g=rec.acc_g[::5], dt=0.05)
    assert any("coarsely" in why for why in predict_record(tall, coarse).record_outside)


def test_below_uplift_the_answer_is_exact():
    rec = ra.Record(acc_g=0.05 * np.sin(np.linspace(0, 30, 3000)), dt=0.01)  # lifts no h/b <= 12 block
    res = predict_record(maps.grid_blocks(np.linspace(2, 12, 5), np.linspace(0.1, 1, 5)), rec)
    assert np.all(res.probability == 0)


@pytest.mark.filterwarnings("ignore::rockassess.io.records.DroppedComponentWarning")
def test_evaluate_fast_answers_from_the_record_with_its_card_and_spot_check(tmp_path):
    out = tmp_path / "r"
    with pytest.raises(SystemExit) as exit_info:
        main(["evaluate", str(EXAMPLES[0]), "--fast", "--grid-size", "20", "--no-plots", "--out", str(out)])
    assert exit_info.value.code == 0
    data = json.loads((out / "report.json").read_text())
    for c in data["components"]:
        m = c["map"]
        assert m["surrogate"] == "recordnet" and m["exact_overturned"] is None
        assert c["fit"] is None and c["spectra"] is None  # no fitted pulse, no exact spectra
        assert m["surrogate_validated_error"] == CARD["metrics"]["shared_records_median_cell_error"]
        assert m["surrogate_record_outside"] == [] and m["errors"]["spot_check"]["cells"] == 100
    assert {"exact-map", "surrogate-map", "spectra"} <= set(data["skipped"]["not_computed"])


def test_the_card_and_the_dataset_card_say_what_trained_it():
    dataset = json.loads((REPO / "models" / "recordnet.dataset.json").read_text())
    assert any("Rezaeian" in c for c in dataset["models"]) and any("Dabaghi" in c for c in dataset["models"])
    assert "none" in dataset["recorded_motions"]
    assert CARD["training"]["seed"] == 0 and CARD["onnx"]["max_abs_diff_vs_torch"] <= 1e-4
    assert CARD["not_to_be_trusted"]


def _validation_records(shared_dir) -> list:
    """The shared PEER records' and the bundled examples' components, in the card's order."""
    recs = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for f in [*sorted((shared_dir / "records").glob("*.AT2")), *EXAMPLES]:
            recs += ra.read_record(f)
    return recs


@pytest.mark.slow
def test_on_recorded_motions_it_never_saw(shared_dir):
    """The shared PEER records and the bundled examples, against their exact 60 x 60 maps: the
    card's figures reproduce, and the median beats today's --fast of the previous round
    (rocknet on the kinematic pulse) on the same components (measured in the card)."""
    recs = _validation_records(shared_dir)
    hb, ip = maps.grid_axes(n=60)
    blocks = maps.grid_blocks(hb, ip)
    errors = {}
    for rec in recs:
        exact = np.asarray(maps.exact_map(rec, hb, ip)["overturned"], bool).ravel()
        said = np.asarray(predict_record(blocks, rec).overturned)
        errors[f"{Path(rec.source).name}: {rec.name}"] = float(np.mean(said != exact))
    card = CARD["metrics"]["shared_records"]
    for name, e in errors.items():
        assert e == pytest.approx(card[name]["error"], abs=2e-3), name
    median = CARD["metrics"]["shared_records_median_cell_error"]
    assert np.median(list(errors.values())) == pytest.approx(median, abs=2e-3)


@pytest.mark.slow
def test_the_fast_answer_meets_its_targets_on_recorded_motions_it_never_saw(shared_dir):
    """What evaluate --fast delivers (recordnet, its least sure cells and its mistakes' front
    settled exactly) against the exact 60 x 60 maps of the shared records and the bundled
    examples: below 5 % of cells wrong (median), below rocknet on the rocking pulse (median) and
    never worse than the previous round's --fast (rocknet on the kinematic pulse) on any, both
    as measured in benchmarks/results/fast_records.json on the same components and grid."""
    from rockassess.assess.refine import default_budget, default_ceiling, refine

    bench = json.loads((REPO / "benchmarks" / "results" / "fast_records.json").read_text())
    recs = _validation_records(shared_dir)
    hb, ip = maps.grid_axes(n=60)
    blocks = maps.grid_blocks(hb, ip)
    errors = []
    for i, rec in enumerate(recs):
        exact = np.asarray(maps.exact_map(rec, hb, ip)["overturned"], bool)
        prob = np.asarray(predict_record(blocks, rec).probability).reshape(exact.shape)
        done = refine(rec, blocks, prob, default_budget(prob.size), ceiling=default_ceiling(prob.size))
        error = float(np.mean(done.overturned != exact))
        errors.append(error)
        old_fast = bench["rows"][i]["ways"]["rocknet on the kinematic pulse"]["error"]
        assert bench["rows"][i]["record"] == rec.name  # the benchmark's components, in its order
        assert error <= old_fast, (rec.name, error, old_fast)
    rocking = bench["summary"]["rocknet on the rocking pulse (with its exact map)"]["median_error"]
    assert np.median(errors) < 0.05 and np.median(errors) < rocking, (np.median(errors), rocking)


def test_training_is_seeded_and_the_export_matches_torch(tmp_path):
    """A tiny run (the suite's size): the same seed gives the same weights; the ONNX graphs
    agree with torch; the cards are written beside them."""
    pytest.importorskip("torch")
    from rockassess.training import recordnet as rn

    data = rn.make_dataset(12, blocks_per_record=16, seed=3)
    a = rn.train_recordnet(seed=3, epochs=1, data=data)
    b = rn.train_recordnet(seed=3, epochs=1, data=data)
    for (wa, _), (wb, _) in zip(a["weights"]["conv"], b["weights"]["conv"], strict=True):
        np.testing.assert_array_equal(wa, wb)
    branch, head = rn.to_onnx(a["weights"])
    gap = rn.check_export(a, branch, head)
    model_card, dataset_card = rn.cards(
        a, gap, {"shared_records": {}, "shared_records_median_cell_error": None}
    )
    paths = rn.write_model(branch, head, model_card, dataset_card, tmp_path)
    assert sorted(p.name for p in paths) == [
        "recordnet-branch.onnx",
        "recordnet-head.onnx",
        "recordnet.card.json",
        "recordnet.dataset.json",
    ]
    assert gap <= 1e-4 and len(data["y"]) == 12


def test_fragility_through_the_record_surrogate_encodes_each_record_once(monkeypatch):
    from rockassess.fragility import analysis as frag

    model = get_surrogate("recordnet")
    calls = []
    real = type(model).encode
    monkeypatch.setattr(type(model), "encode", lambda self, a, dt: calls.append(1) or real(self, a, dt))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        rec = ra.read_record(EXAMPLES[0], component="E")[0]
    blocks = ra.Blocks.of([ra.Block(b=0.1, h=0.5), ra.Block(b=0.2, h=0.8)])
    result = frag.analyse_surrogate(
        [rec],
        blocks,
        ["a", "b"],
        frag.IntensityMeasure.parse("pga"),
        np.linspace(0.1, 1.0, 6),
        surrogate=model,
    )
    assert len(calls) == 1 and result["surrogate"]["name"] == "recordnet"


def test_train_record_writes_the_model_and_its_cards(tmp_path, capsys):
    """The command a maintainer runs, at the suite's size: the graphs, both cards, the command
    that made them, and the errors on a validation record it never trained on."""
    pytest.importorskip("torch")
    with pytest.raises(SystemExit) as exit_info:
        main(
            [
                "train",
                "--record",
                "--records",
                "12",
                "--epochs",
                "1",
                "--validate",
                str(EXAMPLES[1]),
                "--out",
                str(tmp_path),
            ]
        )
    assert exit_info.value.code in (0, None), capsys.readouterr().err
    card = json.loads((tmp_path / "recordnet.card.json").read_text())
    assert card["training"]["command"].startswith("rockassess train --record --records 12")
    assert len(card["metrics"]["shared_records"]) == 2  # the example's two horizontals
    assert (tmp_path / "recordnet-head.onnx").exists() and (tmp_path / "recordnet.dataset.json").exists()
