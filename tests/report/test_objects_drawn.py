"""The user's objects drawn: a risk map marks each scene block where it lies
(h/b, 1/p), labelled, with a top axis of size in metres."""

import numpy as np
import pytest
from matplotlib.image import imread

from rockassess.report import plots


@pytest.fixture
def risk_map():
    hb, ip = np.linspace(2, 12, 8), np.linspace(0.1, 1.0, 8)
    over = (hb[:, None] > 6 + 4 * ip[None, :]).tolist()
    return {
        "h_over_b": hb.tolist(),
        "inv_p_s": ip.tolist(),
        "exact_overturned": over,
        "surrogate_probability": None,
        "agreement": None,
    }


def _dark(path) -> int:
    pixels = imread(path)[..., :3]
    return int(np.sum(pixels.max(axis=2) < 0.15))  # black: text, edges, the markers' rims


def test_the_map_marks_each_scene_block_and_says_its_size_in_metres(risk_map, tmp_path, monkeypatch):
    monkeypatch.setenv("ROCKASSESS_CACHE", str(tmp_path / "cache"))
    bare, marked = tmp_path / "bare.png", tmp_path / "marked.png"
    plots.plot_maps(risk_map, str(bare), "c")
    blocks = [("tomb", 6.2, 0.28, True), ("plinth", 3.0, 0.6, False), ("cabinet", 9.0, 0.8, None)]
    plots.plot_maps(risk_map, str(marked), "c", blocks=blocks)
    assert bare.read_bytes() != marked.read_bytes()
    assert _dark(marked) > _dark(bare) + 150  # three rimmed symbols and their labels
    drawn = []
    monkeypatch.setattr(plots, "save_atomically", lambda fig, path, dpi=120: drawn.append(fig))
    plots._draw_maps(plots.as_model(plots.RiskMap, risk_map), str(tmp_path / "again.png"), "c", blocks)
    fig_axes = [a for fig in drawn for a in fig.axes]
    labels = [c.get_xlabel() for a in fig_axes for c in [a, *a.child_axes]]
    texts = [t.get_text() for a in fig_axes for t in a.texts]
    assert any("R (m)" in x for x in labels) and {"tomb", "plinth", "cabinet"} <= set(texts)
