"""Tidy tables: evaluate, campaign and fragility write CSV beside
their JSON, one row per map cell, scene block, or fragility level and limit state, units in the
column names; pandas reads them back and they agree with the JSON of the same run; Parquet
where asked and pyarrow is installed, refused in one line where it is not."""

import json
import math
import re
from pathlib import Path

import pytest

from rockassess.cli import main
from rockassess.fragility.analysis import probability
from rockassess.report import tables

pd = pytest.importorskip("pandas")

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = [ROOT / "records" / name for name in ("synthetic_ricker.mseed", "synthetic_sine.mseed")]
SCENE = ROOT / "records" / "scene_example.toml"


def _run(args) -> int:
    with pytest.raises(SystemExit) as exit_info:
        main(args)
    return exit_info.value.code


def _same(csv_value, json_value) -> bool:
    """A CSV field as pandas read it against the JSON's value (None: an empty field)."""
    if json_value is None or (isinstance(json_value, float) and not math.isfinite(json_value)):
        return csv_value is None or (isinstance(csv_value, float) and math.isnan(csv_value))
    if isinstance(json_value, bool):
        return bool(csv_value) == json_value
    if isinstance(json_value, int | float) and not isinstance(csv_value, str):
        return float(csv_value) == float(json_value)  # repr round-trips a float exactly
    return str(csv_value) == str(json_value)


@pytest.fixture(scope="module")
def evaluated(tmp_path_factory):
    folder = tmp_path_factory.mktemp("tables")
    scene = folder / "scene.toml"
    scene.write_text(
        re.sub(
            r"^outputs = .*$",
            'outputs = ["blocks", "margin", "surrogate", "exact-map", "surrogate-map"]',
            SCENE.read_text(),
            flags=re.M,
        )
    )
    out = folder / "report"
    assert (
        _run(
            [
                "evaluate",
                str(EXAMPLES[0]),
                "--scene",
                str(scene),
                "--grid-size",
                "6",
                "--out",
                str(out),
                "--no-plots",
                "--parquet",
            ]
        )
        == 0
    )
    return out


def test_the_map_table_has_a_row_per_cell_that_agrees_with_report_json(evaluated):
    report = json.loads((evaluated / "report.json").read_text())
    table = pd.read_csv(evaluated / "map.csv")
    assert tuple(table.columns) == tables.MAP_COLUMNS
    components = [c for c in report["components"] if c.get("map")]
    assert len(table) == sum(len(c["map"]["h_over_b"]) * len(c["map"]["inv_p_s"]) for c in components)
    for c in components:
        m = c["map"]
        rows = table[table.component == c["name"]].reset_index(drop=True)
        for i, hb in enumerate(m["h_over_b"]):
            for j, ip in enumerate(m["inv_p_s"]):
                row = rows.iloc[i * len(m["inv_p_s"]) + j]
                assert row.h_over_b == hb and row.inv_p_s == ip
                for column, key in (
                    ("exact_overturned", "exact_overturned"),
                    ("exact_theta_max_ratio", "exact_theta_max_ratio"),
                    ("surrogate_probability", "surrogate_probability"),
                    ("surrogate_in_domain", "surrogate_in_domain"),
                ):
                    assert _same(row[column], m[key][i][j]), (column, i, j)
                # the block the cell stands for: R = 3 g / (4 p^2), b = R sin theta_c, h = R cos theta_c
                assert row.p_rad_s == pytest.approx(1 / ip)
                assert row.height_m / row.width_m == pytest.approx(hb)
                assert math.hypot(row.width_m, row.height_m) / 2 == pytest.approx(
                    3 * 9.81 / (4 / ip**2), rel=1e-12
                )


def test_the_blocks_table_agrees_with_report_json(evaluated):
    report = json.loads((evaluated / "report.json").read_text())
    table = pd.read_csv(evaluated / "blocks.csv")
    assert tuple(table.columns) == tables.BLOCK_COLUMNS
    blocks = [(c["name"], b) for c in report["components"] for b in c["blocks"]]
    assert len(table) == len(blocks) > 0
    for (component, block), (_, row) in zip(blocks, table.iterrows(), strict=True):
        assert row.component == component and row.block == block["name"]
        assert _same(row.alpha_c, block["alpha_c_g"])
        for column in tables.BLOCK_COLUMNS[2:]:
            if column != "alpha_c":
                assert _same(row[column], block.get(column)), column


def test_parquet_holds_the_same_table(evaluated):
    pytest.importorskip("pyarrow")
    for name in ("map", "blocks"):
        csv, parquet = pd.read_csv(evaluated / f"{name}.csv"), pd.read_parquet(evaluated / f"{name}.parquet")
        assert list(parquet.columns) == list(csv.columns) and len(parquet) == len(csv)
        for column in csv.columns:
            for a, b in zip(csv[column], parquet[column], strict=True):
                assert (pd.isna(a) and pd.isna(b)) or str(a).lower() == str(b).lower() or a == b, column


def test_parquet_without_pyarrow_is_refused_in_one_line_before_any_work(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(tables, "parquet_available", lambda: False)
    out = tmp_path / "report"
    assert _run(["evaluate", str(EXAMPLES[0]), "--out", str(out), "--parquet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--parquet needs pyarrow" in err[0], err
    assert not out.exists()


def test_the_campaign_table_has_a_row_per_record_component_and_block(tmp_path):
    out = tmp_path / "campaign"
    assert (
        _run(["campaign", *map(str, EXAMPLES), "--scene", str(SCENE), "--out", str(out), "--workers", "1"])
        == 0
    )
    data = json.loads((out / "campaign.json").read_text())
    table = pd.read_csv(out / "campaign.csv")
    assert tuple(table.columns) == tables.CAMPAIGN_COLUMNS
    expected = [
        (Path(e["record"]).name, c, b)
        for e in data["records"]
        for c in e["report"]["components"]
        for b in c["blocks"]
    ]
    assert len(table) == len(expected) > 0
    for (record, component, block), (_, row) in zip(expected, table.iterrows(), strict=True):
        assert row.record == record and row.component == component["name"] and row.block == block["name"]
        assert row.pga_g == component["record"]["pga_g"]
        assert _same(row.overturned, block["overturned"]) and _same(row.margin, block.get("margin"))


@pytest.mark.parametrize(
    "im, method, level_column",
    [
        ("pga", "msa", "level_g"),
        ("pgv", "msa", "level_m_s"),
        ("pga-star", "msa", "level"),
        ("pgv", "ida", "factor"),
    ],
)
def test_the_fragility_table_has_a_row_per_block_state_and_level(tmp_path, im, method, level_column):
    out = tmp_path / "fragility"
    levels = (
        {"pga": "0.1:0.7:0.2", "pgv": "0.1:0.9:0.4", "pga-star": "0.5:3:0.5"}[im]
        if method == "msa"
        else "0.5,1,2"
    )
    assert (
        _run(
            [
                "fragility",
                *map(str, EXAMPLES),
                "--scene",
                str(SCENE),
                "--im",
                im,
                "--levels",
                levels,
                "--method",
                method,
                "--out",
                str(out),
                "--executor",
                "serial",
                "--no-plots",
            ]
        )
        == 0
    )
    data = json.loads((out / "fragility.json").read_text())
    table = pd.read_csv(out / "fragility.csv", keep_default_na=False, na_values=[""])
    # the IM's unit in the names; an IDA's levels are scale factors, its medians in the IM's unit
    suffix = {"level_g": "_g", "level_m_s": "_m_s", "level": "", "factor": "_m_s"}[level_column]
    assert tuple(table.columns) == tables.fragility_columns(data)
    assert {level_column, f"median{suffix}", f"median_low{suffix}", f"median_high{suffix}"} <= set(
        table.columns
    )
    expected = [(b, s, e) for b in data["blocks"] for s in b["limit_states"] for e in s["empirical"]]
    states = len(data["blocks"][0]["limit_states"])
    assert len(table) == len(expected) == len(data["blocks"]) * states * len(data["levels"])
    for (block, state, point), (_, row) in zip(expected, table.iterrows(), strict=True):
        assert row.block == block["name"] and row.limit_state == state["name"] and row.im == data["im"]
        assert row[level_column] == point["level"] and row.observed_fraction == point["fraction"]
        assert row.records == point["records"]
        assert _same(row[f"median{suffix}"], state["median"]) and _same(row.beta, state["beta"])
        fitted = None if state["median"] is None or method == "ida" else probability(state, point["level"])
        assert _same(row.fitted_probability, fitted)
