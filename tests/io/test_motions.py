"""Motions: a station's components as one motion, with azimuths (read, assumed and said) and its
vertical; evaluate assesses a motion's horizontals."""

from pathlib import Path

import numpy as np
import pytest

import rockassess as ra
from rockassess.assess import pipeline as assess
from rockassess.io.components import azimuth_from_name
from rockassess.io.records import Motion, group_motions

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "records" / "synthetic_ricker.mseed"


def test_the_example_is_one_motion_with_azimuths_and_a_vertical():
    (motion,) = ra.read_motion(EXAMPLE)
    assert [r.component for r in motion.horizontals] == ["E", "N"] and motion.vertical.component == "Z"
    assert motion.azimuths_deg() == [90.0, 0.0] and not motion.assumed_azimuths
    east, north = motion.horizontals
    np.testing.assert_allclose(motion.along(90.0).acc_g, east.acc_g, atol=1e-15)
    np.testing.assert_allclose(motion.along(0.0).acc_g, north.acc_g, atol=1e-15)
    # rotating the azimuth by 90 degrees swaps the roles of the components
    theta = 30.0
    a, b = motion.along(theta).acc_g, motion.along(theta + 90.0).acc_g
    t = np.radians(theta)
    np.testing.assert_allclose(a, north.acc_g * np.cos(t) + east.acc_g * np.sin(t), atol=1e-15)
    np.testing.assert_allclose(b, -north.acc_g * np.sin(t) + east.acc_g * np.cos(t), atol=1e-15)
    np.testing.assert_allclose(motion.along(theta + 180.0).acc_g, -a, atol=1e-15)


def test_two_peer_files_of_one_station_are_a_pair(shared_dir):
    files = sorted((shared_dir / "records").glob("RSN1158_KOCAELI_DZC*.AT2"))
    (motion,) = ra.read_motion(files)
    assert motion.azimuths_deg() == [180.0, 270.0] and motion.vertical is None
    assert len(ra.read_record(files)) == 2  # read_record keeps giving one Record per component


def test_unknown_azimuths_are_assumed_and_said():
    acc = np.sin(np.linspace(0, 6, 300))
    one = ra.Record(acc_g=acc, dt=0.01, component="1", station="S", source="x")
    two = ra.Record(acc_g=0.5 * acc, dt=0.01, component="2", station="S", source="x")
    (motion,) = group_motions([one, two])
    assert motion.assumed_azimuths and motion.azimuths_deg() == [0.0, 90.0]
    assert "assumed 0 and 90" in motion.along(45.0).provenance[-1]


@pytest.mark.parametrize(
    "name, azimuth",
    [
        ("HNE", 90.0),
        ("EW", 90.0),
        ("NS", 0.0),
        ("180", 180.0),
        ("H-E04230", 230.0),
        ("1", None),
        ("FN", None),
        ("UD", None),
    ],
)
def test_azimuths_from_component_names(name, azimuth):
    assert azimuth_from_name(name) == azimuth


def test_evaluate_takes_motions_and_assesses_their_horizontals():
    motions = ra.read_motion(EXAMPLE)
    report = assess.evaluate(motions, outputs=["exact-map"], h_over_b=[4.0, 8.0], inv_p_s=[0.5])
    assert [c["component"] for c in report["components"]] == ["E", "N"]
    assert [c["record"]["azimuth_deg"] for c in report["components"]] == [90.0, 0.0]


def test_motion_needs_a_component():
    with pytest.raises(ra.RockassessError):
        Motion(())
