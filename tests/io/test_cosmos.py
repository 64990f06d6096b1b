"""COSMOS V2 files (CESMD): a building's channels read with their azimuth, unit, interval and the
sensor's floor from the header; counts and a truncated block are refused in one line; a floor
channel is used as it is (the record assessed is the floor's)."""

from pathlib import Path

import numpy as np
import pytest

import rockassess as ra
from rockassess.plugin import RecordError

DT = 0.01


def _ints(az: int, units_code: int) -> list[int]:
    ints = [-999] * 100
    ints[0], ints[1], ints[2], ints[18], ints[53] = 2, 1, units_code, 10, az
    return ints


def _reals(n: int) -> list[float]:
    reals = [-999.0] * 100
    reals[61], reals[62] = DT * 1000.0, n * DT
    return reals


def _channel(acc: np.ndarray, az: int, location: str, units_code: int = 4, chan: int = 1) -> str:
    """One channel as COSMOS Ver. 1.20 writes it: 13 text lines, the headers, the data blocks."""
    text = [
        f"Corrected acceleration    (Format v01.20 with 13 text lines) Src: test{'':<20}",
        "Test event, M6.0".ljust(80),
        "Hypocenter: 34.0 -118.0 H= 10km".ljust(80),
        "Origin: 01/01/2020, 00:00:00.0 UTC".ljust(80),
        "Statn No: 05- 24385  Code:CE-24385  Los Angeles - 7-storey Hotel".ljust(80),
        "Coords: 34.000 -118.000  Site geology: ".ljust(80),
        "Recorder: Etna   s/n 1234 ( 16 Chns of  16 at Sta) Sensor: FBA".ljust(80),
        "Rcrd start time: 1/01/2020, 00:00:05.000 UTC (Q=5) RcrdId: test".ljust(80),
        f"Sta Chan {chan:3d}: {az:3d} deg (Rcrdr Chan {chan:2d}) Location: {location}".ljust(80),
        f"Raw record length = {acc.size * DT:7.3f} sec, Uncor max = 1 c, at 1.0 sec.".ljust(80),
        "Processed: 01/02/20 12:00 PST  Max = 1.0 cm/s/s at 1.0 sec".ljust(80),
        "Record filtered below  0.10 Hz (periods over 10.0 secs), and above 40.0 Hz".ljust(80),
        "Values used when parameter or data value is unknown/unspecified:   -999, -999.0",
    ]
    ints, reals = _ints(az, units_code), _reals(acc.size)
    out = [*text, " 100 Integer-header values follow on  10 lines, Format= (10I8)"]
    out += ["".join(f"{v:8d}" for v in ints[k : k + 10]) for k in range(0, 100, 10)]
    out.append(" 100 Real-header values follow on  20 lines, Format= (5E16.7)")
    out += ["".join(f"{v:16.7E}" for v in reals[k : k + 5]) for k in range(0, 100, 5)]
    out += ['   1 Comment line(s) follow, each starting with a "|":', "| test channel"]
    for what, values in (("acceleration", acc), ("velocity", np.cumsum(acc) * DT)):
        out.append(
            f"{values.size:8d} {what} pts, approx {values.size * DT:4.0f} secs, "
            f"units=cm/sec2 ({units_code:02d}), Format=(8F10.5)"
        )
        out += ["".join(f"{v:10.5f}" for v in values[k : k + 8]) for k in range(0, values.size, 8)]
    out.append(f"End-of-data for Chan {chan:3d} acceleration")
    return "\n".join(out) + "\n"


@pytest.fixture()
def building(tmp_path) -> tuple[Path, np.ndarray, np.ndarray]:
    t = np.arange(1200) * DT
    roof = 150.0 * np.sin(2 * np.pi * t / 0.6) * np.exp(-(((t - 5) / 2.0) ** 2))  # cm/s/s
    up = -20.0 * np.sin(2 * np.pi * t / 0.2) * np.exp(-(((t - 5) / 2.0) ** 2))
    path = tmp_path / "hotel.v2"
    path.write_text(_channel(roof, 90, "Roof", chan=1) + _channel(up, 400, "3rd Floor", chan=2))
    return path, roof, up


def test_a_building_s_channels_are_read_with_their_floor_and_unit(building):
    path, roof, up = building
    recs = ra.read_record(path, vertical=True)
    assert [r.format for r in recs] == ["COSMOS", "COSMOS"]
    horizontal, vertical = recs
    assert horizontal.component == "090" and horizontal.azimuth_deg == 90.0 and horizontal.dt == DT
    assert horizontal.acc_g == pytest.approx(np.round(roof, 5) / 980.665, abs=1e-12)  # cm/s/s as stated
    assert horizontal.meta["floor"] == "roof" and horizontal.meta["structure"] == "building"
    assert "sensor location 'Roof' (the roof)" in horizontal.provenance[0]
    assert vertical.component == "UP" and vertical.meta["floor"] == 3
    assert horizontal.station == "24385"
    assert [r.component for r in ra.read_record(path)] == ["090"]  # the vertical only when asked


def test_a_floor_channel_is_assessed_as_it_is(building):
    from rockassess.assess import pipeline as assess
    from rockassess.assess.scenes import Scene, SceneBlock

    path, _, _ = building
    (rec,) = ra.read_record(path)
    block = ra.Block(b=0.1, h=0.6)
    report = assess.evaluate([rec], scene=Scene("s", [SceneBlock("vase", block)], ("blocks",)), stamp=False)
    (c,) = report.report.components
    assert c.record.pga_g == rec.pga_g and c.record.format == "COSMOS" and not c.floor  # no building applied
    assert c.blocks[0].overturned == bool(ra.simulate(block, rec).overturned)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda text: text.replace("units=cm/sec2 (04)", "units=counts (50)"), "acceleration in counts"),
        (lambda text: "\n".join(text.splitlines()[:-200]) + "\n", "announced"),
    ],
)
def test_counts_and_a_truncated_block_are_refused(change, message, tmp_path):
    acc = np.sin(np.arange(800) * 0.1)
    path = tmp_path / "bad.v2"
    path.write_text(change(_channel(acc, 0 + 360, "Ground Floor")))
    with pytest.raises(RecordError, match=message):
        ra.read_record(path)


def test_the_floor_is_read_from_the_location_words():
    from rockassess_plugins.readers.cosmos import floor_of

    assert floor_of("Roof") == "roof" and floor_of("7th Floor") == 7 and floor_of("2nd flr, NE corner") == 2
    assert floor_of("Ground Floor") == 0 and floor_of("Basement") == 0 and floor_of("Free field") == 0
    assert floor_of("") is None and floor_of("Penthouse mechanical") is None
