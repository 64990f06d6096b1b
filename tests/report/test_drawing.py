"""Figures drawn beside the work: a helper process draws each component's figures into the figure
cache as the component is done, and the report's writer copies them: the same bytes as the
writer's own drawing, none drawn twice, and a helper that dies leaves the writer to draw."""

import sys
from pathlib import Path

from typer.testing import CliRunner

from rockassess.cli import app
from rockassess.report import drawing, plots

runner = CliRunner()
EXAMPLE = str(Path(__file__).resolve().parents[2] / "records" / "synthetic_ricker.mseed")


def _evaluate(tmp_path, monkeypatch, beside: str) -> tuple[dict, int]:
    """The report's figures (name -> bytes) and how many this process drew."""
    monkeypatch.setenv("ROCKASSESS_DRAW_BESIDE", beside)
    monkeypatch.setenv("ROCKASSESS_CACHE", str(tmp_path / f"cache{beside}"))
    drawn = []
    save = plots.save_atomically
    monkeypatch.setattr(
        plots, "save_atomically", lambda fig, path, **kw: (drawn.append(path), save(fig, path, **kw))
    )
    out = tmp_path / f"out{beside}"
    res = runner.invoke(app, ["evaluate", EXAMPLE, "--grid-size", "10", "--out", str(out)])
    assert res.exit_code == 0, res.output
    return {p.name: p.read_bytes() for p in sorted(out.glob("*.png"))}, len(drawn)


def test_figures_drawn_beside_are_the_writers_own(tmp_path, monkeypatch):
    beside, drawn_here = _evaluate(tmp_path, monkeypatch, "1")
    alone, drawn_alone = _evaluate(tmp_path, monkeypatch, "0")
    assert sorted(beside) == [
        "fit_SYN01.E.png",
        "fit_SYN01.N.png",
        "map_SYN01.E.png",
        "map_SYN01.N.png",
        "spectra_SYN01.E.png",
        "spectra_SYN01.N.png",
    ]
    assert beside == alone  # byte for byte
    assert drawn_here == 0 and drawn_alone == 6  # the helper drew them all, none twice


def test_a_dead_helper_leaves_the_writer_to_draw(tmp_path, monkeypatch):
    monkeypatch.setattr(drawing.Drawer, "command", [sys.executable, "-c", "pass"])  # ends at once
    figures, drawn_here = _evaluate(tmp_path, monkeypatch, "1")
    assert len(figures) == 6 and drawn_here == 6


def test_a_warm_run_starts_no_helper(tmp_path, monkeypatch):
    _evaluate(tmp_path, monkeypatch, "1")
    started = []
    monkeypatch.setattr(drawing.Drawer, "_started", lambda self: started.append(1))
    figures, drawn_here = _evaluate(tmp_path, monkeypatch, "1")
    assert len(figures) == 6 and drawn_here == 0 and not started  # all from the figure cache
