"""The typed report model: report.json's schema is generated from it, so the schema
cannot drift from what the code writes; the writers read the model."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import jsonschema
import pytest

from rockassess.cli import main
from rockassess.model import fields
from rockassess.model import report as model
from rockassess.model.codec import ModelError, decode, encode, json_schema, typed
from rockassess.model.glossary import DEFINITIONS
from rockassess.report.writers import SCHEMAS, schema

EXAMPLES = Path(__file__).resolve().parents[2] / "records"


@pytest.fixture(scope="module")
def fast_scene_report(tmp_path_factory):
    """A fast run of the bundled scene with its margins and --fail-on: most of the model's
    optional parts (the spot check, the refinement, the scene's blocks, the gate)."""
    folder = tmp_path_factory.mktemp("model")
    scene = folder / "scene.toml"
    scene.write_text(
        (EXAMPLES / "scene_example.toml")
        .read_text()
        .replace(
            'outputs = ["blocks", "margin", "surrogate"]', 'outputs = ["blocks", "margin", "record-map"]'
        )
        .replace(
            'records = ["synthetic_ricker.mseed"]',
            f"records = [{str(EXAMPLES / 'synthetic_ricker.mseed')!r}]",
        )
    )
    out = folder / "rep"
    code = None
    try:
        main(["evaluate", "--scene", str(scene), "--fast", "--fail-on", "overturn", "--out", str(out)])
    except SystemExit as exc:
        code = exc.code
    assert code in (None, 0, 1)
    return json.loads((out / "report.json").read_text())


def _model_classes():
    seen, todo = {}, [model.Report]
    while todo:
        cls = todo.pop()
        if cls.__name__ in seen:
            continue
        seen[cls.__name__] = cls
        for f in dataclasses.fields(cls):
            text = str(f.type)
            todo += [c for name, c in vars(model).items() if dataclasses.is_dataclass(c) and name in text]
    return seen


def test_the_report_schema_is_generated_from_the_model_and_closed():
    generated = schema("report")
    jsonschema.Draft202012Validator.check_schema(generated)
    assert generated == json_schema(model.Report, title=generated["title"], schema_id=generated["$id"])
    assert generated["additionalProperties"] is False
    assert all(d["additionalProperties"] is False for d in generated["$defs"].values())
    assert set(generated["$defs"]) == set(_model_classes()) - {"Report"}
    # descriptions of glossary fields are the glossary's, word for word
    blocks = generated["$defs"]["BlockVerdict"]["properties"]
    assert blocks["margin"]["description"] == DEFINITIONS["margin"]
    assert generated["$defs"]["RiskMap"]["properties"]["agreement"]["description"] == DEFINITIONS["agreement"]


@pytest.mark.parametrize("name", sorted(SCHEMAS))
def test_every_command_schema_is_generated_closed_and_valid(name):
    generated = schema(name)
    jsonschema.Draft202012Validator.check_schema(generated)
    assert generated["$id"].endswith(f"/{name}-1.json") and generated["description"]
    assert all(d["additionalProperties"] is False for d in generated["$defs"].values())
    assert not (Path(model.__file__).parents[1] / "schemas").exists()  # none written by hand


def test_every_field_is_described():
    from rockassess.report import command_model, fragility_model

    classes = [
        c
        for m in (model, fragility_model, command_model)
        for c in vars(m).values()
        if dataclasses.is_dataclass(c) and c.__module__ == m.__name__
    ]
    assert len(classes) > 40
    for cls in classes:
        for f in dataclasses.fields(cls):
            assert f.metadata.get("description") or f.metadata.get("glossary") in DEFINITIONS, (
                f"{cls.__name__}.{f.name} has no description"
            )


def test_a_report_round_trips_through_the_model_and_validates(fast_scene_report):
    data = fast_scene_report
    rep = typed(data)
    assert encode(rep) == data
    jsonschema.validate(data, schema("report"))
    c = rep.components[0]
    assert c.map.errors.spot_check.cells == 100 and c.map.errors.spot_check.error.low >= 0
    assert [b.name for b in c.blocks] == [b["name"] for b in data["components"][0]["blocks"]]
    assert rep.fail_on.condition == "overturn"
    assert c.map.exact_overturned is None and c.map.exact_theta_max_ratio is fields.ABSENT


def test_a_key_outside_the_model_is_refused_by_both_the_model_and_the_schema(fast_scene_report):
    data = json.loads(json.dumps(fast_scene_report))
    data["components"][0]["map"]["errors"]["spot_check"]["new_figure"] = 1.0
    with pytest.raises(ModelError, match="/components/0/map/errors/spot_check: 'new_figure' not in"):
        typed(data)
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(data, schema("report"))
    del data["components"][0]["map"]["errors"]["spot_check"]["new_figure"]
    del data["summary"]["components"]
    with pytest.raises(ModelError, match="'components' missing"):
        typed(data)


def test_absent_and_null_differ():
    shares = decode(model.Shares, {"fraction": 0.1, "missed": 0.05, "false_alarm": 0.05})
    assert shares.weighted is fields.ABSENT and not fields.given(shares.weighted)
    assert "weighted" not in encode(shares)
    refined = decode(
        model.RiskMap,
        {
            "h_over_b": [2.0],
            "inv_p_s": [1.0],
            "exact_overturned": None,
            "surrogate_probability": [[0.2]],
            "agreement": None,
            "refined": None,
        },
    )
    assert refined.refined is None and encode(refined)["refined"] is None  # present, and null


#: Each command's --json and the schema that holds it (evaluate's is report.json's).
JSON_SCHEMA_OF = {
    "simulate": "simulate",
    "spectrum": "spectrum",
    "floor": "floor",
    "risk": "risk",
    "inspect": "inspect",
    "fit": "fit",
    "train": "train",
    "predict": "predict",
    "evaluate": "report",
    "campaign": "campaign",
    "fragility": "fragility",
    "plugins": "plugins",
}


def test_every_json_command_has_a_generated_schema():
    import click
    import typer.main

    from rockassess.cli import app

    group = typer.main.get_command(app)
    ctx = click.Context(group)
    with_json = {
        name
        for name in group.list_commands(ctx)
        if any("--json" in p.opts for p in group.get_command(ctx, name).params)
    }
    assert with_json == set(JSON_SCHEMA_OF), "a --json command without its schema (or one gone)"
    assert set(JSON_SCHEMA_OF.values()) <= set(SCHEMAS)


@pytest.mark.parametrize(
    "name, argv",
    [
        ("spectrum", ["spectrum", "--pulse", "sine", "--alpha-c", "0.2", "--p", "2", "--json"]),
        ("predict", ["predict", "--pulse", "sine", "--amplitude", "0.3", "--frequency", "1"]),
        ("plugins", ["plugins", "--json"]),
    ],
)
def test_the_json_of_spectrum_predict_and_plugins_validates(name, argv, capsys):
    from rockassess.cli import main

    if name == "predict":
        argv = [*argv, "--b", "0.2", "--h", "1", "--json"]
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    assert exit_info.value.code == 0
    jsonschema.validate(json.loads(capsys.readouterr().out), schema(name))
