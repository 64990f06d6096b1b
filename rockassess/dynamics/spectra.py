"""Overturning-amplification spectra (paper Fig. 3, 9) and rotation spectra (paper Fig. 6).

Overturning is not monotonic in amplitude (verification V7, V9): an amplitude scan
finds every change of verdict, then each band edge is refined by bisection. By
similarity the response depends only on (a_p / a_uplift, w/p, theta_c, r), so a
whole spectrum is one batch call: one pulse, many block sizes p and many
amplitude factors.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import RockassessError
from ..model.block import Block, Blocks, housner_r
from ..model.excitation import vertical_of
from ..model.pulses import pulse as make_pulse
from ..model.results import Result, mode_label
from .simulate import get_solver, simulate


def _label_bands_inside(bands, grid, ov, mode, p, run) -> None:
    """Each band's ``mode_inside`` (the mode that holds over most of it: the commonest among
    the scan points in the band, else the mode at its geometric middle) and ``modes`` (where
    each mode starts on the scan), beside ``mode``, the mode at its lower edge (the minimum
    overturning amplitude's mode, which the literature quotes). At the lower edge a block that
    barely overturns may first rock through many impacts, so the two can differ."""
    pending = []
    for i, row_bands in enumerate(bands):
        for band in row_bands:
            inside = (grid >= band["lower"]) & (grid <= band["upper"]) & ov[i]
            codes, amps = mode[i][inside], grid[inside]
            if codes.size:
                values, counts = np.unique(codes, return_counts=True)
                band["mode_inside"] = mode_label(int(values[np.argmax(counts)]))
                starts = np.r_[0, np.flatnonzero(np.diff(codes)) + 1]
                band["modes"] = [
                    {"from": float(band["lower"] if k == 0 else amps[j]), "mode": mode_label(int(codes[j]))}
                    for k, j in enumerate(starts)
                ]
            else:
                pending.append((i, band))
    if pending:
        mids = np.array([np.sqrt(b["lower"] * b["upper"]) for _, b in pending])
        over, codes = run(p[[i for i, _ in pending]], mids)
        for (_, band), o, code in zip(pending, over, codes, strict=True):
            band["mode_inside"] = mode_label(int(code)) if o else band["mode"]
            band["modes"] = [{"from": band["lower"], "mode": band["mode_inside"]}]


def _theta_c_and_r(block_or_theta_c, r):
    if isinstance(block_or_theta_c, Block):
        tc = block_or_theta_c.theta_c
        r = block_or_theta_c.r if r is None else r
    else:
        tc = float(block_or_theta_c)
        if not (0 < tc < math.pi / 2):
            raise RockassessError(f"theta_c must lie in (0, pi/2) rad, got {tc!r}")
        r = float(housner_r(tc)) if r is None else r
    if not (0 <= float(r) <= 1):
        raise RockassessError(f"restitution r must lie in [0, 1], got {r!r}")
    return tc, float(r)


def amplitude_grid(a_max: float, n: int) -> np.ndarray:
    """Scan amplitudes from 1 (uplift) to a_max, denser near 1 where narrow bands live."""
    x = np.linspace(0.0, 1.0, n)
    return 1.0 + (a_max - 1.0) * x * x


#: The most simulations one overturning spectrum may ask for (w/p values x scan points).
MAX_SPECTRUM_SIMULATIONS = 5_000_000


def check_spectrum_size(n_ratios: int, n_scan: int) -> None:
    """Refuse a spectrum of more than MAX_SPECTRUM_SIMULATIONS simulations, before any work."""
    if n_ratios * n_scan > MAX_SPECTRUM_SIMULATIONS:
        raise RockassessError(
            f"{n_ratios:,} w/p values x {n_scan:,} scan points exceed the limit of "
            f"{MAX_SPECTRUM_SIMULATIONS:,} simulations; give fewer"
        )


def overturning_spectrum(
    pulse_name: str,
    block_or_theta_c,
    omega_ratios,
    r=None,
    solver="exact",
    a_max: float = 10.0,
    n_scan: int = 400,
    edge_rtol: float = 1e-10,
    pulse_shape: dict | None = None,
    polarity: int = 1,
    vertical: float | None = None,
    **options,
) -> Result:
    """Overturning bands in amplitude for each w/p, in units of the model's uplift acceleration.

    The amplification A = a_p / a_uplift, where a_uplift is g tan(theta_c) for the exact
    solver and g theta_c for the linearised ones. For each w/p, ``bands`` lists every
    amplitude interval [lower, upper] in [1, a_max] that overturns, with its mode
    ('no-impact' or the impact count); band edges are refined to ``edge_rtol``.
    ``min_amplification`` is the lower edge of the first band (NaN if none below a_max).
    Bands narrower than the scan spacing near them can be missed: raise ``n_scan``.
    vertical: a constant vertical ground acceleration (g, upwards positive; see ``simulate``):
    the amplification is then in units of the uplift with it, (1 + vertical) times the above.

    Parameters
    ----------
    pulse_name : str
        The pulse plugin.
    block_or_theta_c : Block or float
        The block, or its critical angle (rad).
    omega_ratios : array_like
        The pulse's w/p (dimensionless).
    r : float, optional
        Restitution (default: Housner's, Eq. 4).
    solver : str
        The solver plugin.
    a_max : float
        The largest amplification scanned.
    n_scan : int
        Amplifications scanned per w/p.
    edge_rtol : float
        Relative tolerance of the bands' edges.
    pulse_shape : dict, optional
        The pulse's shape parameters.
    polarity : int
        +1 or -1.
    vertical : float, optional
        A constant vertical ground acceleration (g, upwards positive).
    **options
        The solver's options.

    Returns
    -------
    Result
        Per w/p: ``omega_ratio``, ``bands``, ``min_amplification``; and the settings.
    """
    tc, r = _theta_c_and_r(block_or_theta_c, r)
    ratios = np.atleast_1d(np.asarray(omega_ratios, dtype=float))
    if ratios.size == 0 or not np.all(np.isfinite(ratios) & (ratios > 0)):
        raise RockassessError("omega_ratios must be positive numbers (w/p)")
    if not (a_max > 1):
        raise RockassessError(f"a_max must exceed 1 (the uplift amplitude), got {a_max!r}")
    if n_scan < 3:
        raise RockassessError("n_scan must be at least 3")
    check_spectrum_size(ratios.size, n_scan)
    solver_obj = get_solver(solver)
    model = solver_obj.capabilities.uplift
    unit_g = float(solver_obj.uplift_acceleration(tc))
    if vertical is not None:
        vertical_of(float(vertical), None)  # refuses -1 g or below before any work
        unit_g *= 1.0 + float(vertical)
        model = f"(1 {float(vertical):+g}) {model}"
        options = {**options, "vertical": float(vertical)}
    # one pulse (f = 1 Hz) and blocks of p = w / (w/p): the whole spectrum in one batch
    exc = make_pulse(pulse_name, amplitude=unit_g, frequency=1.0, polarity=polarity, **(pulse_shape or {}))
    p = exc.omega / ratios
    grid = amplitude_grid(a_max, n_scan)

    def run(p_arr, scales):
        res = simulate(
            Blocks(np.full(p_arr.size, tc), p_arr, np.full(p_arr.size, r)),
            exc,
            solver_obj,
            amplitude_scale=scales,
            **options,
        )
        if not np.all(res.success):
            raise RockassessError(f"spectrum: the {solver_obj.name} solver failed: {res.message}")
        return res.overturned, res.mode_code

    ov, mode = run(np.repeat(p, grid.size), np.tile(grid, ratios.size))
    ov, mode = ov.reshape(ratios.size, grid.size), mode.reshape(ratios.size, grid.size)
    # every change of verdict between neighbouring scan points is a band edge to refine
    rows, cols = np.nonzero(ov[:, 1:] != ov[:, :-1])
    lo, hi = grid[cols].copy(), grid[cols + 1].copy()
    lo_ov = ov[rows, cols]
    edge_mode = np.where(lo_ov, mode[rows, cols], mode[rows, cols + 1])
    for _ in range(200):
        if lo.size == 0 or np.all(hi - lo <= edge_rtol * hi):
            break
        mid = 0.5 * (lo + hi)
        mov, mmode = run(p[rows], mid)
        same = mov == lo_ov
        lo = np.where(same, mid, lo)
        hi = np.where(same, hi, mid)
        edge_mode = np.where(mov, mmode, edge_mode)
    edges = [[] for _ in ratios]
    for i, row in enumerate(rows):
        # the edge value is the first overturning amplitude for a rising edge, the last for a falling one
        edges[row].append((hi[i] if not lo_ov[i] else lo[i], not lo_ov[i], int(edge_mode[i])))
    bands, minimum = [], np.full(ratios.size, np.nan)
    for i in range(ratios.size):
        row_bands, start, start_mode = [], None, None
        if ov[i, 0]:
            start, start_mode = grid[0], int(mode[i, 0])
        for value, rising, emode in edges[i]:
            if rising:
                start, start_mode = value, emode
            else:
                row_bands.append(
                    {
                        "lower": float(start),
                        "upper": float(value),
                        "mode": mode_label(start_mode),
                        "open_upper": False,
                    }
                )
                start = None
        if start is not None:
            row_bands.append(
                {
                    "lower": float(start),
                    "upper": float(a_max),
                    "mode": mode_label(start_mode),
                    "open_upper": True,
                }
            )
        bands.append(row_bands)
        if row_bands:
            minimum[i] = row_bands[0]["lower"]
    _label_bands_inside(bands, grid, ov, mode, p, run)
    return Result(
        pulse=pulse_name,
        solver=solver_obj.name,
        theta_c=tc,
        r=r,
        amplitude_unit_g=unit_g,
        uplift_model=model,
        omega_ratio=ratios,
        bands=bands,
        min_amplification=minimum,
        min_amplitude_g=minimum * unit_g,
        a_max=float(a_max),
        n_scan=int(n_scan),
    )


def rotation_spectrum(excitation, theta_c: float, periods_s, r=None, solver="exact", **options) -> Result:
    """theta_max / theta_c of blocks of one slenderness against their period T_p = 2 pi / p (s).

    Parameters
    ----------
    excitation : Pulse or Record
        The fixed excitation (accelerations in g).
    theta_c : float
        The blocks' critical angle (rad): their slenderness.
    periods_s : array
        The blocks' periods T_p = 2 pi / p (s).
    r : float, optional
        Coefficient of restitution (default: Housner's for theta_c).
    solver : str or Solver
        The solver ("exact" by default).
    **options
        The solver's options.

    Returns
    -------
    Result
        ``theta_max_ratio`` per period, with ``overturned`` flagging the blocks that overturn.
    """
    tc, r = _theta_c_and_r(theta_c, r)
    periods = np.atleast_1d(np.asarray(periods_s, dtype=float))
    if periods.size == 0 or not np.all(np.isfinite(periods) & (periods > 0)):
        raise RockassessError("periods_s must be positive numbers (s)")
    p = 2 * math.pi / periods
    res = simulate(Blocks(np.full(p.size, tc), p, np.full(p.size, r)), excitation, solver, **options)
    return Result(
        theta_c=tc,
        r=r,
        period_s=periods,
        p_rad_s=p,
        theta_max_ratio=res.theta_max_ratio,
        overturned=res.overturned,
        mode=res.mode,
        solver=res.solver,
        success=res.success,
    )
