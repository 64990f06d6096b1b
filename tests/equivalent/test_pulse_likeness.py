"""Pulse-likeness as the field defines it: Baker (2007) and Shahi & Baker (2014), checked on
Mavroeidis-Papageorgiou pulses of known period embedded in noise, and on noise alone."""

import numpy as np
import pytest
from scipy.signal import butter, sosfiltfilt

import rockassess as ra
from rockassess.equivalent.pulse_likeness import MIN_PGV_CM_S, PULSE_PI, pulse_indicator

DT, N, T0 = 0.01, 4000, 12.0


def mp_velocity_cm_s(tp_s, gamma=2.5, nu=0.5, amplitude_cm_s=60.0):
    """Mavroeidis & Papageorgiou (2003) velocity pulse of period tp_s centred at T0."""
    t, fp = DT * np.arange(N), 1.0 / tp_s
    inside = np.abs(t - T0) <= gamma / (2 * fp)
    shape = 0.5 * (1 + np.cos(2 * np.pi * fp * (t - T0) / gamma)) * np.cos(2 * np.pi * fp * (t - T0) + nu)
    return np.where(inside, amplitude_cm_s * shape, 0.0)


def noise_g(peak_g, seed):
    """Band-limited (0.5-10 Hz) noise in a Gaussian envelope around T0, peak peak_g."""
    t = DT * np.arange(N)
    w = sosfiltfilt(
        butter(4, [0.5, 10], btype="band", fs=1 / DT, output="sos"),
        np.random.default_rng(seed).standard_normal(N),
    )
    w *= np.exp(-(((t - T0) / 6) ** 2))
    return peak_g * w / np.max(np.abs(w))


def record(acc_g):
    return ra.Record(acc_g=acc_g, dt=DT, component="X")


@pytest.mark.parametrize("tp_s", [0.8, 1.5, 3.0, 5.0])
@pytest.mark.parametrize("gamma, nu", [(2.5, 0.5), (2.0, 0.0), (3.0, 1.5)])
def test_an_embedded_mavroeidis_pulse_is_found_with_its_period(tp_s, gamma, nu):
    acc = np.gradient(mp_velocity_cm_s(tp_s, gamma, nu) / 100.0, DT) / ra.G
    like = pulse_indicator([record(acc + noise_g(0.15, seed=int(10 * tp_s)))])
    baker = like["baker_2007"]
    assert baker["is_pulse"] and baker["pulse_indicator"] > PULSE_PI and baker["early_arrival"]
    assert baker["tp_s"] == pytest.approx(tp_s, rel=0.10)
    assert like["is_pulse"]  # Shahi & Baker (2014) agree


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_noise_alone_is_not_a_pulse(seed):
    like = pulse_indicator([record(noise_g(0.3, seed))])
    assert not like["baker_2007"]["is_pulse"] and not like["is_pulse"]


def test_a_weak_pulse_fails_the_pgv_condition():
    acc = np.gradient(mp_velocity_cm_s(2.0, amplitude_cm_s=12.0) / 100.0, DT) / ra.G
    baker = pulse_indicator([record(acc)])["baker_2007"]
    assert baker["pulse_indicator"] > PULSE_PI and baker["pgv_cm_s"] < MIN_PGV_CM_S
    assert not baker["is_pulse"]


def test_a_pulse_in_recorded_noise(shared_dir):
    """The no-pulse El Centro 1940 record (scaled to 0.1 g) as the noise around a 2 s pulse."""
    quiet = ra.read_record(shared_dir / "records/RSN6_IMPVALL_I-ELC180.AT2")[0]
    noise = 0.1 * quiet.acc_g[:N] / quiet.pga_g
    acc = np.gradient(mp_velocity_cm_s(2.0) / 100.0, DT) / ra.G
    like = pulse_indicator([record(acc + noise)])
    assert like["baker_2007"]["is_pulse"] and like["baker_2007"]["tp_s"] == pytest.approx(2.0, rel=0.10)


@pytest.mark.parametrize("seed", range(12))
def test_the_label_and_the_boolean_never_contradict(seed):
    """One boolean and one label per classification; Baker (2007)'s
    label says pulse-like only when all three of its conditions hold."""
    rng = np.random.default_rng(seed)
    pulse = (
        np.gradient(mp_velocity_cm_s(rng.uniform(0.6, 6.0), amplitude_cm_s=rng.uniform(5, 120)) / 100.0, DT)
        / ra.G
    )
    like = pulse_indicator([record(rng.uniform(0, 1.5) * pulse + noise_g(rng.uniform(0.02, 0.4), seed))])
    assert like["classification"].startswith("pulse-like") == like["is_pulse"], like
    baker = like["baker_2007"]
    assert (baker["classification"] == "pulse-like") == baker["is_pulse"], baker


def test_a_pair_is_classified_over_every_orientation_beside_each_component(tmp_path):
    """Two orthogonal horizontals of one station: the pair's verdict (its orientation as an
    azimuth, Tp, the pulse's peak velocity) stands beside each component's own, in evaluate's
    report; the strongest orientation of a pulse written along 30 degrees is found there."""
    from rockassess.assess import pipeline as assess

    v = mp_velocity_cm_s(2.0, amplitude_cm_s=80.0)
    acc = np.gradient(v / 100.0, DT) / ra.G
    along = np.radians(30.0)  # azimuth 30: north 0, east 90
    north = ra.Record(
        acc_g=np.cos(along) * acc + noise_g(0.05, 1), dt=DT, component="N", station="PAIR", azimuth_deg=0.0
    )
    east = ra.Record(
        acc_g=np.sin(along) * acc + noise_g(0.05, 2), dt=DT, component="E", station="PAIR", azimuth_deg=90.0
    )
    report = assess.evaluate([ra.Motion((north, east))], h_over_b=[4.0, 8.0], inv_p_s=[0.5, 1.0], stamp=False)
    pairs = [c["fit"]["pulse_likeness"]["pair"] for c in report["components"]]
    assert len(pairs) == 2 and pairs[0] == pairs[1]
    pair = pairs[0]
    assert pair["is_pulse"] and pair["classification"].startswith("pulse-like")
    assert min(abs(pair["azimuth_deg"] - 30.0), 180 - abs(pair["azimuth_deg"] - 30.0)) <= 3.0
    assert pair["tp_s"] == pytest.approx(2.0, rel=0.25)
    assert pair["pulse_pgv_cm_s"] == pytest.approx(80.0, rel=0.3)


def _synthetic_set():
    """The synthetic cases above: 12 Mavroeidis-Papageorgiou pulses in noise, noise alone (3),
    and 12 random pulse-and-noise mixtures."""
    cases = [
        np.gradient(mp_velocity_cm_s(tp, gamma, nu) / 100.0, DT) / ra.G + noise_g(0.15, seed=int(10 * tp))
        for tp in (0.8, 1.5, 3.0, 5.0)
        for gamma, nu in ((2.5, 0.5), (2.0, 0.0), (3.0, 1.5))
    ]
    cases += [noise_g(0.3, seed) for seed in (1, 2, 3)]
    for seed in range(12):
        rng = np.random.default_rng(seed)
        pulse = (
            np.gradient(
                mp_velocity_cm_s(rng.uniform(0.6, 6.0), amplitude_cm_s=rng.uniform(5, 120)) / 100.0, DT
            )
            / ra.G
        )
        cases.append(rng.uniform(0, 1.5) * pulse + noise_g(rng.uniform(0.02, 0.4), seed))
    return [record(acc) for acc in cases]


def test_mexican_hat_verdicts_agree_with_baker_s_daubechies_4():
    """Shahi & Baker's classifier was calibrated on Daubechies-4
    extractions; on the 27 synthetic cases the Mexican hat's verdicts are the db4 ones, its Tp
    within 12 %, and Baker (2007)'s verdict beside it agrees on at least 23 (measured: 23; db4
    leaves more of a three-cycle pulse in the residual, so its PI falls below 0.85 there)."""
    same_verdict, same_baker = 0, 0
    for rec in _synthetic_set():
        hat, db4 = pulse_indicator([rec]), pulse_indicator([rec], wavelet="db4")
        assert "db4 CWT" in db4["method"]
        same_verdict += hat["is_pulse"] == db4["is_pulse"]
        same_baker += hat["baker_2007"]["is_pulse"] == db4["baker_2007"]["is_pulse"]
        if hat["is_pulse"]:
            assert db4["tp_s"] == pytest.approx(hat["tp_s"], rel=0.12)
    assert same_verdict == 27
    assert same_baker >= 23


def test_a_pairs_pulse_likeness_is_cached_by_content(tmp_path, monkeypatch):
    """A warm run reads a station's pair classification back (its CWT over 180 orientations
    and scipy.signal's import cost a warm evaluate about 1.5 s); other samples recompute it."""
    import warnings
    from pathlib import Path

    from rockassess.equivalent import pulse_likeness as pl

    monkeypatch.setenv("ROCKASSESS_CACHE", str(tmp_path / "cache"))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        motion = ra.read_motion(Path(__file__).resolve().parents[2] / "records" / "synthetic_ricker.mseed")[0]
    a, b = motion.horizontals
    first = pl.cached_pulse_indicator([a, b])
    assert first == pulse_indicator([a, b])
    real, calls = pl.pulse_indicator, []

    def counted(*args, **kwargs):
        calls.append(1)
        return real(*args, **kwargs)

    monkeypatch.setattr(pl, "pulse_indicator", counted)
    assert pl.cached_pulse_indicator([a, b]) == first and calls == []
    stronger = pl.cached_pulse_indicator([a.with_(acc_g=1.5 * a.acc_g), b])
    assert calls == [1] and stronger["pgv_cm_s"] != first["pgv_cm_s"]
