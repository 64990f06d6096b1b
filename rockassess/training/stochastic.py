"""Synthetic ground motions from published stochastic models, for training record surrogates.

Ordinary motion: the site-based model of Rezaeian & Der Kiureghian (2008, 2010): white noise
through a second-order filter whose frequency drifts linearly in time (omega_mid at t_mid,
slope omega'), with damping zeta_f, modulated by a gamma envelope q(t) = t^(a2-1) exp(-a3 t)
set by its significant duration D5-95 and its peak time, then high-passed (a critically damped
oscillator at f_c) so that the velocity and displacement return to zero.

Near-fault motion: Dabaghi & Der Kiureghian (2017, 2018): a directivity velocity pulse, the
modified Mavroeidis & Papageorgiou (2003) pulse v(t) = V/2 [1 + cos(2 pi (t - t0)/(gamma Tp))]
cos(2 pi (t - t0)/Tp + nu) for |t - t0| <= gamma Tp / 2, plus a residual from the model above.

Parameter ranges (``RANGES``) are those the two papers fit to the NGA-West2 records (their
Tables: omega_mid/2pi 1-15 Hz, omega'/2pi -2 to 0.5 Hz/s, zeta_f 0.05-0.6, D5-95 5-40 s;
pulse Tp 0.5-8 s, gamma 1.1-3.5, nu 0-2pi, pulse/residual peak velocity ratio 1-5), drawn
uniformly (frequencies log-uniformly); the dataset card names them. No recorded motion enters.
"""

from __future__ import annotations

import numpy as np

RANGES = {
    "f_mid_hz": (1.0, 15.0),
    "f_slope_hz_s": (-2.0, 0.5),
    "zeta_f": (0.05, 0.6),
    "d5_95_s": (5.0, 40.0),
    "t_peak_s": (2.0, 12.0),
    "f_c_hz": (0.05, 0.25),
    "pulse_tp_s": (0.5, 8.0),
    "pulse_gamma": (1.1, 3.5),
    "pulse_nu_rad": (0.0, 2 * np.pi),
    "pulse_to_residual_pgv": (1.0, 5.0),
}
CITATIONS = (
    "Rezaeian S, Der Kiureghian A (2008) A stochastic ground motion model with separable temporal "
    "and spectral nonstationarities. Earthquake Eng Struct Dyn 37:1565-1584",
    "Rezaeian S, Der Kiureghian A (2010) Simulation of synthetic ground motions for specified "
    "earthquake and site characteristics. Earthquake Eng Struct Dyn 39:1155-1180",
    "Dabaghi M, Der Kiureghian A (2017) Stochastic model for simulation of near-fault ground motions. "
    "Earthquake Eng Struct Dyn 46:963-984",
    "Dabaghi M, Der Kiureghian A (2018) Simulation of orthogonal horizontal components of near-fault "
    "ground motion for specified earthquake source and site characteristics. Earthquake Eng Struct "
    "Dyn 47:1369-1393",
    "Mavroeidis GP, Papageorgiou AS (2003) A mathematical representation of near-fault ground motions. "
    "Bull Seismol Soc Am 93:1099-1131",
)


def _uniform(rng, key, log=False):
    lo, hi = RANGES[key]
    return float(np.exp(rng.uniform(np.log(lo), np.log(hi)))) if log else float(rng.uniform(lo, hi))


def residual(
    rng,
    npts: int,
    dt: float,
    f_mid_hz: float,
    f_slope_hz_s: float,
    zeta_f: float,
    d5_95_s: float,
    t_peak_s: float,
    f_c_hz: float,
) -> np.ndarray:
    """Rezaeian & Der Kiureghian's filtered, modulated white noise (unit peak), high-passed."""
    from scipy.signal import lfilter

    t = dt * np.arange(npts)
    # gamma envelope: t^(a2-1) e^(-a3 t) peaks at (a2-1)/a3; its width is set from D5-95
    a3 = 2.0 * 2.5 / max(d5_95_s, 1.0)
    a2 = 1.0 + a3 * t_peak_s
    with np.errstate(divide="ignore"):
        q = np.exp((a2 - 1.0) * np.log(np.maximum(t, 1e-12)) - a3 * t)
    q /= q.max()
    # the time-varying filter: each output sample is the response of a damped oscillator at the
    # instantaneous frequency to the white noise so far (discretised as a slowly varying filter)
    w = rng.standard_normal(npts)
    # below 0.2/dt (20 Hz at 0.01 s) the explicit oscillator below is stable (omega dt < 1.3)
    f_inst = np.clip(f_mid_hz + f_slope_hz_s * (t - t_peak_s), 0.3, min(25.0, 0.2 / dt))
    out = np.empty(npts)
    x = v = 0.0
    for i in range(npts):  # semi-implicit oscillator, forced by the noise
        wn = 2 * np.pi * f_inst[i]
        acc = -2 * zeta_f * wn * v - wn * wn * x + w[i] / np.sqrt(dt)
        v += acc * dt
        x += v * dt
        out[i] = -2 * zeta_f * wn * v - wn * wn * x  # the filter's absolute acceleration
    out *= q
    # high-pass: a critically damped oscillator at f_c (Rezaeian & DK 2010, Eq. 17)
    wc = 2 * np.pi * f_c_hz
    b, a = _bilinear_highpass(wc, dt)
    out = lfilter(b, a, out)
    peak = np.max(np.abs(out))
    return out / peak if peak > 0 else out


def _bilinear_highpass(wc: float, dt: float):
    """A second-order critically damped high-pass s^2 / (s + wc)^2, by the bilinear transform."""
    k = 2.0 / dt
    a0 = (k + wc) ** 2
    b = np.array([k * k, -2 * k * k, k * k]) / a0
    a = np.array([1.0, 2 * (wc * wc - k * k) / a0, (k - wc) ** 2 / a0])
    return b, a


def mp_pulse_velocity(t: np.ndarray, tp_s: float, gamma: float, nu: float, t0: float) -> np.ndarray:
    """The Mavroeidis & Papageorgiou velocity pulse (unit amplitude V = 1)."""
    tau = t - t0
    inside = np.abs(tau) <= 0.5 * gamma * tp_s
    v = 0.5 * (1 + np.cos(2 * np.pi * tau / (gamma * tp_s))) * np.cos(2 * np.pi * tau / tp_s + nu)
    return np.where(inside, v, 0.0)


def motion(rng, duration_s: float = 30.0, dt: float = 0.01, pulse_like: bool | None = None) -> tuple:
    """One synthetic horizontal acceleration (g) at unit PGA, and its parameters."""
    npts = int(round(duration_s / dt)) + 1
    params = {
        "f_mid_hz": _uniform(rng, "f_mid_hz", log=True),
        "f_slope_hz_s": _uniform(rng, "f_slope_hz_s"),
        "zeta_f": _uniform(rng, "zeta_f"),
        "d5_95_s": min(_uniform(rng, "d5_95_s"), 0.8 * duration_s),
        "t_peak_s": _uniform(rng, "t_peak_s"),
        "f_c_hz": _uniform(rng, "f_c_hz"),
    }
    acc = residual(rng, npts, dt, **params)
    if pulse_like is None:
        pulse_like = bool(rng.random() < 0.6)
    params["pulse_like"] = pulse_like
    if pulse_like:
        t = dt * np.arange(npts)
        tp = _uniform(rng, "pulse_tp_s", log=True)
        gamma = _uniform(rng, "pulse_gamma")
        nu = _uniform(rng, "pulse_nu_rad")
        t0 = params["t_peak_s"] + 0.5 * gamma * tp
        vel = mp_pulse_velocity(t, tp, gamma, nu, t0)
        pulse_acc = np.gradient(vel, dt)  # per unit velocity (1/s)
        res_vel = np.cumsum(acc) * dt
        ratio = _uniform(rng, "pulse_to_residual_pgv")
        scale = ratio * np.max(np.abs(res_vel)) / max(np.max(np.abs(vel)), 1e-12)
        acc = acc + scale * pulse_acc
        params.update(
            pulse_tp_s=tp, pulse_gamma=gamma, pulse_nu_rad=nu, pulse_t0_s=t0, pulse_to_residual_pgv=ratio
        )
    acc = acc / np.max(np.abs(acc))
    return acc, params


__all__ = ["CITATIONS", "RANGES", "motion", "mp_pulse_velocity", "residual"]
