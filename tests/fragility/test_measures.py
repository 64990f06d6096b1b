"""The intensity measures, each declared once: every one that says it is linear in the record's
amplitude is, and the analysis, the export and the labels read the declarations."""

import numpy as np
import pytest

import rockassess as ra
from rockassess.fragility.measures import IntensityMeasure
from rockassess.model.measures import MEASURES, names_help
from rockassess.report.fragility import im_label


def _record(scale=1.0):
    t = np.arange(0, 20, 0.01)
    acc = 0.3 * np.sin(2 * np.pi * 0.9 * t) * np.exp(-(((t - 6) / 2.5) ** 2))
    return ra.Record(acc_g=scale * acc, dt=0.01, component="X", source="im")


@pytest.mark.parametrize("name", sorted(MEASURES))
def test_a_measure_declared_linear_scales_with_the_record(name):
    m = MEASURES[name]
    im = IntensityMeasure.parse(f"{name}:1.0" if m.parameter else name)
    blocks = ra.Blocks([0.15, 0.3], [1.5, 3.0], [0.85, 0.9])
    base, scaled = im.of(_record(), blocks), im.of(_record(2.5), blocks)
    assert np.all(base > 0)
    if m.linear:
        np.testing.assert_allclose(scaled, 2.5 * base, rtol=1e-9)
    assert m.label_of(1.0).endswith(f"({m.unit})") and m.imt_of(1.0)
    assert name in names_help()


def test_labels_and_the_openquake_imt_come_from_the_declarations():
    assert im_label({"im": "sa:1", "im_unit": "g"}) == "Sa(1 s, 5 % damped) (g)"
    assert im_label({"im": "pga-star", "im_unit": "-"}) == "PGA / (g tan theta_c) (-)"
    assert MEASURES["sa"].imt_of(0.3) == "SA(0.3)" and MEASURES["pgv"].openquake_factor == 100.0
