"""Orientations: the envelope over every azimuth covers both components, and a scene block rocks
along its own azimuth where it has one."""

from pathlib import Path

import numpy as np
import pytest

import rockassess as ra
from rockassess.assess import pipeline as assess

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "records" / "synthetic_ricker.mseed"


def test_the_orientation_envelope_covers_every_angle_and_both_components(tmp_path):
    (motion,) = ra.read_motion(EXAMPLE)
    hb, ip = np.linspace(3, 12, 8), np.linspace(0.2, 1.0, 8)
    report = assess.evaluate([motion], outputs=["exact-map"], h_over_b=hb, inv_p_s=ip, orientations=2)
    o = report["orientation"]
    assert o["azimuths_deg"] == [0.0, 90.0] and not o["azimuths_assumed"]
    east, north = (np.asarray(c["map"]["exact_overturned"]) for c in report["components"][:2])
    at = np.asarray(o["overturned"])
    np.testing.assert_array_equal(at[0], north)  # azimuth 0 is the N component, 90 the E one
    np.testing.assert_array_equal(at[1], east)
    envelope = np.asarray(o["envelope_overturned"])
    np.testing.assert_array_equal(envelope, north | east)
    four = assess.evaluate([motion], outputs=["exact-map"], h_over_b=hb, inv_p_s=ip, orientations=4)
    env4 = np.asarray(four["orientation"]["envelope_overturned"])
    assert np.all(env4 >= east) and np.all(env4 >= north)  # never below either component
    gov = four["components"][-1]
    assert gov["governing_orientation"]
    assert gov["record"]["azimuth_deg"] == four["orientation"]["governing_azimuth_deg"]
    with pytest.raises(ra.RockassessError, match="one station's two horizontal components"):
        assess.evaluate(ra.read_record(EXAMPLE, component="E"), outputs=["exact-map"], orientations=4)


def test_scene_blocks_take_their_own_azimuth(tmp_path):
    from rockassess.assess.scenes import load_scene

    scene = tmp_path / "s.toml"
    scene.write_text(
        'outputs = ["blocks"]\n[[block]]\nname = "facing east"\nb = 0.1\nh = 0.6\nazimuth_deg = 90\n'
        '[[block]]\nname = "unknown"\nb = 0.1\nh = 0.6\n'
    )
    (motion,) = ra.read_motion(EXAMPLE)
    report = assess.evaluate([motion], scene=load_scene(scene), orientations=3)
    rows = {b["name"]: b for b in report["orientation"]["blocks"]}
    assert rows["facing east"]["azimuths_deg"] == [90.0] and rows["facing east"]["own_azimuth"]
    assert rows["unknown"]["azimuths_deg"] == [0.0, 60.0, 120.0]
    east = next(c for c in report["components"] if c["component"] == "E")
    assert rows["facing east"]["overturned"] == [east["blocks"][0]["overturned"]]
