"""Borderline verdicts: a scene block whose verdict flips within the tolerance
of the record's amplitude is flagged, in the report, the terminal and junit, and --fail-on can
gate on it; a block whose verdict holds over 0.85-1.15x is not. The blocks are found by scanning
amplitude factors with the exact solver, independently of the margin scan that flags them."""

from pathlib import Path

import numpy as np
import pytest

import rockassess as ra
from rockassess.assess import pipeline as assess
from rockassess.assess.scenes import Scene, SceneBlock
from rockassess.cli import main
from rockassess.dynamics.margins import borderline, verdict_band

REPO = Path(__file__).resolve().parents[2]
EXAMPLE = REPO / "records" / "synthetic_ricker.mseed"


def _verdicts(blocks, rec, factors) -> np.ndarray:
    """Exact verdicts (blocks x factors) of each block under the record scaled by each factor."""
    n, k = len(blocks), len(factors)
    many = blocks.take(np.repeat(np.arange(n), k))
    scale = np.tile(np.asarray(factors, float), n)
    return np.asarray(ra.simulate(many, rec, amplitude_scale=scale).overturned, bool).reshape(n, k)


@pytest.fixture(scope="module")
def found():
    """Candidate blocks under the bundled record, sorted by what a fine amplitude scan says."""
    rec = ra.read_record(EXAMPLE, component="E")[0]
    hb = np.repeat(np.linspace(3.0, 7.0, 9), 24)
    size = np.tile(np.geomspace(0.15, 2.5, 24), 9)  # half-diagonal R (m)
    b = size / np.sqrt(1 + hb**2)
    blocks = ra.Blocks.of([ra.Block(b=float(x), h=float(x * s)) for x, s in zip(b, hb, strict=True)])
    near = np.geomspace(0.96, 1.04, 17)  # within 4 % of 1x: a flip here is borderline at 5 %
    wide = np.geomspace(0.8, 1.25, 181)  # 0.25 % apart: a verdict that holds over 0.8-1.25x
    at_one = _verdicts(blocks, rec, [1.0])[:, 0]
    flips = (_verdicts(blocks, rec, near) != at_one[:, None]).any(axis=1)
    holds = ~(_verdicts(blocks, rec, wide) != at_one[:, None]).any(axis=1)
    pick_flip = np.nonzero(flips)[0][:4]
    pick_hold = np.nonzero(holds & (at_one | (np.arange(len(b)) % 5 == 0)))[0][:4]
    assert len(pick_flip) >= 2 and len(pick_hold) >= 2, "the scan found too few blocks of each kind"
    scene_blocks = [
        SceneBlock(name=f"{kind}{i}", block=ra.Block(b=float(b[i]), h=float(b[i] * hb[i])))
        for kind, picks in (("flip", pick_flip), ("hold", pick_hold))
        for i in picks
    ]
    return rec, scene_blocks, at_one


def test_verdicts_that_flip_near_one_are_flagged_and_those_that_hold_are_not(found):
    rec, scene_blocks, _ = found
    report = assess.evaluate([rec], scene=Scene("s", scene_blocks, ("blocks", "margin")), stamp=False)
    rows = report.report.components[0].blocks
    for row in rows:
        low, high = row.verdict_band
        assert row.borderline == row.name.startswith("flip"), (
            row.name,
            row.verdict_band,
            row.borderline_note,
        )
        if row.borderline:
            assert row.borderline_note.endswith(": borderline")
            f = [x for x in (low, high) if x is not None and abs(np.log(x)) <= np.log(1.05)]
            assert f  # the flip it names lies within 5 % of 1x
            # the factor named flips the verdict: just beyond it the exact solver says otherwise
            beyond = min(f, key=lambda x: abs(np.log(x)))
            step = 1.002 if beyond > 1 else 1 / 1.002
            block = ra.Blocks.of([next(s.block for s in scene_blocks if s.name == row.name)])
            flipped = _verdicts(block, rec, [beyond * step])[0, 0]
            assert flipped != row.overturned, (row.name, beyond)
        else:
            assert (low is None or low < 0.85) and (high is None or high > 1.15), row.verdict_band
            assert "borderline" not in row.borderline_note
    summary = report.report.summary
    assert summary.borderline_blocks == [
        f"{report.report.components[0].name}: {r.name}" for r in rows if r.borderline
    ]
    assert report.report.inputs.borderline == 0.05


def test_the_inventories_scan_flags_the_same_blocks(found):
    """The adaptive margin scan (inventories) flags the blocks that flip within 5 % of 1x and not
    those that hold over 0.8-1.25x, as the fine one does; the report names the plan."""
    rec, scene_blocks, _ = found
    scene = Scene("s", scene_blocks, ("blocks", "margin"))
    report = assess.evaluate([rec], scene=scene, stamp=False, margin_scan="adaptive").report
    assert report.inputs.margin_scan == "adaptive"
    assert [r.borderline for r in report.components[0].blocks] == [
        s.name.startswith("flip") for s in scene_blocks
    ]
    assert assess.evaluate([rec], scene=scene, stamp=False).report.inputs.margin_scan == "fine"
    with pytest.raises(ra.RockassessError, match="--margin-scan"):
        assess.evaluate([rec], scene=scene, margin_scan="coarse")


def test_the_tolerance_is_an_option_and_gates_fail_on(found, tmp_path, monkeypatch, capsys):
    rec, scene_blocks, _ = found
    scene = Scene("s", scene_blocks, ("blocks", "margin"))
    strict = assess.evaluate([rec], scene=scene, stamp=False, borderline=1e-6)
    assert not any(b.borderline for b in strict.report.components[0].blocks)  # no flip that near
    gated = assess.evaluate([rec], scene=scene, stamp=False, fail_on="borderline")
    assert gated.report.fail_on.met
    tripped = gated.report.fail_on_detail.tripped_by
    assert tripped and all(": flip" in t and "borderline" in t for t in tripped)
    with pytest.raises(ra.RockassessError, match="margin"):
        assess.evaluate([rec], scene=Scene("s", scene_blocks, ("blocks",)), fail_on="borderline")
    with pytest.raises(ra.RockassessError, match="--borderline"):
        assess.evaluate([rec], scene=scene, borderline=1.5)


def test_the_cli_says_borderline_in_words_and_junit(found, tmp_path, monkeypatch, capsys):
    rec, scene_blocks, _ = found
    monkeypatch.chdir(tmp_path)
    lines = ['outputs = ["blocks", "margin"]']
    for s in scene_blocks[:1] + scene_blocks[-1:]:
        lines += ["[[block]]", f'name = "{s.name}"', f"b = {s.block.b!r}", f"h = {s.block.h!r}"]
    Path("s.toml").write_text("\n".join(lines) + "\n")
    with pytest.raises(SystemExit) as done:
        main(
            [
                "evaluate",
                str(EXAMPLE),
                "--component",
                "E",
                "--scene",
                "s.toml",
                "--fail-on",
                "overturn-or-borderline",
                "--no-plots",
                "--out",
                "o",
            ]
        )
    assert done.value.code == 1
    out = capsys.readouterr()
    said = out.out + out.err
    assert f"{scene_blocks[0].name}: " in said and ": borderline" in said
    assert "BORDERLINE" in said  # the blocks' table
    junit = (tmp_path / "o" / "junit.xml").read_text()
    assert 'name="borderline" value="True"' in junit and ": borderline" in junit  # its case fails, in words


def test_the_band_and_the_words_follow_the_bands():
    assert verdict_band([]) == [None, None]
    assert verdict_band([[0.5, 0.997], [1.005, 3.0]]) == [0.997, 1.005]
    assert verdict_band([[0.4, 20.0]]) == [0.4, None]
    assert borderline([0.997, 1.005], False) == (True, "survives, but overturns at 0.997x: borderline")
    assert borderline([0.5, 1.3], False) == (False, "survives from 0.5x to 1.3x")
    near, words = borderline([0.98, 1.6], True)
    assert near and words == "overturns, but survives just below 0.98x: borderline"
    assert borderline([0.98, 1.6], True, tolerance=0.01)[0] is False
