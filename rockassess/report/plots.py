"""Matplotlib figures through one pipeline: the Agg backend, fixed margins in inches (a
tight bounding box would draw every figure twice: about a third of the plotting time), PNGs
written atomically, so a failure leaves no half-written file, and the report's figures cached
by what they show (a warm evaluate copies them; matplotlib is imported only to draw)."""

from __future__ import annotations

import functools
import hashlib
import json

from .. import cache as caches
from ..errors import RockassessError
from ..files import write_atomically
from ..model.codec import as_model, encode
from ..model.fields import given
from ..model.report import OrientationScan, RiskMap, RockingSpectra

MODE_COLOURS = {"no-impact": "tab:red", 1: "tab:blue", 2: "tab:green"}
#: Verdict colours, from Okabe & Ito's palette for colour-blind readers: blue and orange stay
#: apart under deuteranopia, protanopia and tritanopia, and in grey print (tests/report/test_report_text.py).
SURVIVES, OVERTURNS, OUTSIDE = "#0072B2", "#E69F00", "#BBBBBB"
#: Continuous shares and probabilities: cividis, even in lightness and readable without colour.
CONTINUOUS = "cividis"


def _verdict_map(ax, img, extent):
    """A 0/1 verdict map in the two verdict colours, with a two-entry legend, not a colour bar."""
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    ax.imshow(
        img,
        origin="lower",
        aspect="auto",
        extent=extent,
        interpolation="nearest",
        cmap=ListedColormap([SURVIVES, OVERTURNS]).with_extremes(bad=OUTSIDE),
        vmin=0,
        vmax=1,
    )
    return [Patch(color=SURVIVES, label="survives"), Patch(color=OVERTURNS, label="overturns")]


@functools.cache
def _matplotlib():
    """matplotlib's Figure class and its Agg canvas, imported on first use (about 0.3 s). No
    pyplot: no global registry of figures to close, no backend to select."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    return Figure, FigureCanvasAgg


def _digest(obj) -> str:
    """A stable digest of a figure's inputs: JSON of dicts, lists and numbers, with arrays by
    their bytes and records by their samples."""
    import numpy as np

    def default(o):
        if isinstance(o, np.ndarray):
            digest = hashlib.sha256(np.ascontiguousarray(o).tobytes()).hexdigest()
            return ["ndarray", str(o.dtype), o.shape, digest]
        if isinstance(o, np.generic):
            return o.item()
        if hasattr(o, "acc_g"):  # a Record
            return ["record", o.name, o.dt, default(o.acc_g)]
        return repr(o)

    return hashlib.sha256(json.dumps(obj, sort_keys=True, default=default).encode()).hexdigest()


@functools.cache
def _matplotlib_version() -> str:
    """matplotlib's version, read from its metadata (no import of matplotlib)."""
    from importlib.metadata import version

    return version("matplotlib")


_MISSING: list[list[str]] = []  # while missing_figures() runs: the figures the cache lacks


def missing_figures(write_figures) -> list[str]:
    """The figures ``write_figures()`` would draw because the figure cache lacks them; none is
    drawn (those the cache holds are written from it)."""
    _MISSING.append([])
    try:
        write_figures()
    finally:
        missing = _MISSING.pop()
    return missing


def _cached_png(name: str, inputs, path: str, draw) -> None:
    """Write the figure `name` of `inputs` to path: from the figure cache when it holds it, else
    draw(path) and keep its bytes. The key holds the inputs, this package's and matplotlib's
    versions."""
    key = caches.make_key("figure", name, _matplotlib_version(), _digest(inputs))
    png = caches.load("figures", key, "png", lambda payload: payload)
    if png is not None:
        try:
            write_atomically(path, png)
        except OSError as exc:
            raise RockassessError(f"{path}: cannot write the plot ({exc.strerror or exc})") from None
        return
    if _MISSING:
        _MISSING[-1].append(name)
        return
    draw(path)
    try:
        with open(path, "rb") as fh:
            caches.save("figures", key, "png", fh.read())
    except OSError:
        pass  # caching is an optimisation


def figure(
    nrows: int,
    ncols: int,
    width_in: float,
    height_in: float,
    top_in: float = 0.45,
    right_in: float = 0.2,
    wspace: float = 0.25,
    hspace: float = 0.2,
    **kw,
):
    """A figure and its axes with margins fixed in inches: room for tick labels and axis labels
    left and below, a title (top_in) above, a colour bar's labels (right_in) on the right."""
    figure_class, canvas = _matplotlib()
    fig = figure_class(figsize=(width_in, height_in))
    canvas(fig)
    axes = fig.subplots(nrows, ncols, **kw)
    fig.subplots_adjust(
        left=0.8 / width_in,
        right=1 - right_in / width_in,
        bottom=0.6 / height_in,
        top=1 - top_in / height_in,
        wspace=wspace,
        hspace=hspace,
    )
    return fig, axes


def save_atomically(fig, path: str, dpi: int = 120) -> None:
    """Save a figure as PNG through a temporary file beside path."""
    try:
        write_atomically(path, lambda fh: fig.savefig(fh, format="png", dpi=dpi))
    except OSError as exc:
        raise RockassessError(f"{path}: cannot write the plot ({exc.strerror or exc})") from None


def plot_spectrum(spec, path: str, title: str = "") -> None:
    """Overturning bands against w/p, coloured by the mode that holds inside each (paper Fig. 3 style)."""
    fig, ax = figure(1, 1, 7, 4.5)
    seen = set()
    width = 0.35 * (
        min(abs(b - a) for a, b in zip(spec.omega_ratio[:-1], spec.omega_ratio[1:], strict=True))
        if len(spec.omega_ratio) > 1
        else 0.1
    )
    for x, bands in zip(spec.omega_ratio, spec.bands, strict=True):
        for band in bands:
            mode = band.get("mode_inside", band["mode"])
            colour = MODE_COLOURS.get(mode, "tab:purple")
            label = None
            key = mode if mode in MODE_COLOURS else "more impacts"
            if key not in seen:
                seen.add(key)
                label = (
                    "no impact"
                    if mode == "no-impact"
                    else (f"{mode} impact(s)" if key != "more impacts" else "3+ impacts")
                )
            ax.fill_between(
                [x - width, x + width],
                band["lower"],
                band["upper"],
                color=colour,
                alpha=0.6,
                lw=0,
                label=label,
            )
    ax.plot(spec.omega_ratio, spec.min_amplification, "k.-", lw=1, ms=4, label="minimum")
    ax.set_xlabel("w / p")
    unit = f"g {spec.get('uplift_model', 'tan(theta_c)')}"
    ax.set_ylabel(f"overturning amplitude / ({unit})")
    ax.set_ylim(1.0, spec.a_max)
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=8, loc="upper left")
    ax.grid(alpha=0.3)
    save_atomically(fig, path)


def plot_record(traces, path: str) -> None:
    """Acceleration (g), velocity (cm/s) and displacement (cm) of each component, stacked; beside
    them the 5 %-damped pseudo-acceleration spectrum (g) and the Fourier amplitude spectrum
    (``traces``: ``rockassess.io.traces.record_traces``)."""
    figure_class, canvas = _matplotlib()
    fig = figure_class(figsize=(13, 6.5))
    canvas(fig)
    axes = fig.subplot_mosaic(
        [["acc", "sa"], ["acc", "sa"], ["vel", "sa"], ["vel", "fas"], ["disp", "fas"], ["disp", "fas"]],
        width_ratios=[1.6, 1],
    )
    fig.subplots_adjust(
        left=0.8 / 13, right=1 - 0.2 / 13, bottom=0.6 / 6.5, top=1 - 0.45 / 6.5, wspace=0.22, hspace=0.9
    )
    for tr in traces:
        axes["acc"].plot(tr.t_s, tr.acc_g, lw=0.7, label=tr.name)
        axes["vel"].plot(tr.t_s, tr.vel_cm_s, lw=0.8)
        axes["disp"].plot(tr.t_s, tr.disp_cm, lw=0.8)
        axes["sa"].plot(tr.periods_s, tr.sa_g, lw=1)
        axes["fas"].plot(tr.f_hz, tr.fourier_m_s, lw=0.6)
    for key in ("vel", "disp"):
        axes[key].sharex(axes["acc"])
    for key, label in (
        ("acc", "acceleration (g)"),
        ("vel", "velocity (cm/s)"),
        ("disp", "displacement (cm)"),
    ):
        axes[key].set_ylabel(label)
        axes[key].grid(alpha=0.3)
    axes["disp"].set_xlabel("time (s)")
    axes["sa"].set(
        xscale="log",
        xlabel="oscillator period T (s)",
        ylabel=f"pseudo-acceleration Sa (g), {100 * traces[0].damping:g} % damped",
    )
    axes["fas"].set(
        xscale="log", yscale="log", xlabel="frequency (Hz)", ylabel="Fourier amplitude of acc. (m/s)"
    )
    for key in ("sa", "fas"):
        axes[key].grid(alpha=0.3, which="both")
    axes["acc"].legend(fontsize=8)
    axes["acc"].set_title(traces[0].source, fontsize=9)
    save_atomically(fig, path)


def plot_fit(traces, path: str) -> None:
    """The record and its equivalent pulses, acceleration and velocity (``traces``:
    ``rockassess.equivalent.traces.fit_traces``, the pulse that stands for the record first)."""
    plot_fits([traces], path)


def plot_fits(traces: list, path: str) -> None:
    """``plot_fit`` of several components in one figure, one pair of panels each, so that
    ``rockassess fit A B --plot`` draws every component it fitted, not only the first."""
    key = [[t.name, t.acc_g, [(p.label, p.fit) for p in t.pulses]] for t in traces]
    _cached_png("fit", key, path, lambda p: _draw_fit(traces, p))


def _draw_fit(traces, path: str) -> None:
    import numpy as np

    n = len(traces)
    fig, axes = figure(2 * n, 1, 8, 5.5 * n, top_in=0.2, hspace=0.1 if n == 1 else 0.3, sharex=n == 1)
    axes = list(np.atleast_1d(axes))
    for k, tr in enumerate(traces):
        acc_ax, vel_ax = axes[2 * k], axes[2 * k + 1]
        acc_ax.plot(tr.t_s, tr.acc_g, color="0.6", lw=0.6, label=f"record {tr.name}")
        vel_ax.plot(tr.t_s, tr.vel_cm_s, color="0.6", lw=0.8)
        for p, colour, style in zip(tr.pulses, (SURVIVES, OVERTURNS), ("-", "--"), strict=False):
            fit = p.fit
            label = f"{p.label}: {fit['pulse']} {fit['amplitude_g']:.3g} g, {fit['frequency_hz']:.3g} Hz"
            acc_ax.plot(tr.t_s, p.acc_g, style, color=colour, lw=1.2, label=label)
            vel_ax.plot(tr.t_s, p.vel_cm_s, style, color=colour, lw=1.2)
        acc_ax.set_ylabel("acceleration (g)")
        vel_ax.set_ylabel("velocity (cm/s)")
        vel_ax.set_xlabel("time (s)")
        for ax in (acc_ax, vel_ax):
            ax.grid(alpha=0.3)
        acc_ax.legend(fontsize=7, loc="upper right")
    save_atomically(fig, path)


def plot_histories(histories: list, path: str) -> None:
    """Response histories, one pair of panels per (name, history): theta/theta_c against time
    over the ground acceleration (g), the events marked, the free rocking after the shaking
    shaded (``history``: ``rockassess.dynamics.histories.History``)."""
    import numpy as np

    n = len(histories)
    fig, axes = figure(2 * n, 1, 8, 5.0 * n, top_in=0.3, hspace=0.12 if n == 1 else 0.35, sharex=n == 1)
    axes = list(np.atleast_1d(axes))
    marks = {"uplift": ("^", SURVIVES), "overturn": ("X", OVERTURNS), "rest": ("o", "0.3")}
    for k, (name, h) in enumerate(histories):
        top, bottom = axes[2 * k], axes[2 * k + 1]
        top.plot(h.t_s, h.theta_ratio, color=SURVIVES, lw=0.9)
        for level in (-1.0, 1.0):
            top.axhline(level, color=OVERTURNS, lw=0.7, ls="--")
        for e in h.events:
            if e.kind in marks:
                symbol, colour = marks[e.kind]
                top.plot(
                    [e.t_s], [np.interp(e.t_s, h.t_s, h.theta_ratio)], symbol, color=colour, label=e.kind
                )
        bottom.plot(h.t_s, h.ground_g, color="0.45", lw=0.6)
        for ax in (top, bottom):
            if h.t_s[-1] > h.shaking_ends_s:
                ax.axvspan(h.shaking_ends_s, h.t_s[-1], color="0.93", lw=0)
            ax.grid(alpha=0.3)
        top.set_title(f"{name}: {h.ends} (theta/theta_c; shaded: free rocking after the shaking)", fontsize=9)
        top.set_ylabel("theta / theta_c")
        bottom.set_ylabel("ground acceleration (g)")
        bottom.set_xlabel("time (s)")
        if any(e.kind in marks for e in h.events):
            top.legend(fontsize=7, loc="upper right")
    save_atomically(fig, path)


def plot_floor_motions(motions: list, spectra: list, path: str) -> None:
    """Floor motions against the ground's, one row per component: the absolute accelerations (g)
    against time and their 5 %-damped response spectra (``rockassess.building.FloorMotion``;
    ``spectra``: per motion, the periods (s) and the floor's and the ground's Sa (g))."""
    import numpy as np

    n = len(motions)
    fig, axes = figure(n, 2, 11, 3.6 * n, top_in=0.35, wspace=0.25)
    axes = np.atleast_2d(axes)
    for k, (fm, (periods, floor_sa, ground_sa)) in enumerate(zip(motions, spectra, strict=True)):
        left, right = axes[k]
        where = f"floor {fm.floor}" if fm.floor is not None else f"z/H {fm.height_ratio:g}"
        left.plot(fm.record.time_s, fm.record.acc_g, color=OVERTURNS, lw=0.6, label=where)
        left.plot(fm.ground.time_s, fm.ground.acc_g, color="0.45", lw=0.6, label="ground")
        left.set_xlabel("time (s)")
        left.set_ylabel("absolute acceleration (g)")
        left.set_title(
            f"{fm.ground.name}: PFA {fm.pfa_g:.3f} g = {fm.amplification:.2f} x PGA (ASCE 7-22 Hf "
            f"{fm.hf_asce7:.2f})",
            fontsize=9,
        )
        right.loglog(periods, floor_sa, color=OVERTURNS, label=where)
        right.loglog(periods, ground_sa, color="0.45", label="ground")
        for t in fm.periods_s[:3]:
            right.axvline(t, color=SURVIVES, lw=0.6, ls=":")
        right.set_xlabel("period (s); dotted: the building's first modes")
        right.set_ylabel("Sa, 5 % damped (g)")
        for ax in (left, right):
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7, loc="upper right")
    save_atomically(fig, path)


def plot_orientation(o: OrientationScan | dict, path: str) -> None:
    """The orientation scan: the envelope (overturned at some azimuth) and the share of azimuths
    that overturn each cell, over its own h/b and 1/p grid (a scene alone has no other map)."""
    import numpy as np

    o = as_model(OrientationScan, o)
    hb, ip = np.asarray(o.h_over_b), np.asarray(o.inv_p_s)
    extent = [ip[0], ip[-1], hb[0], hb[-1]]
    fig, axes = figure(1, 2, 10.4, 4.4, top_in=0.7, right_in=0.5, wspace=0.35)
    handles = _verdict_map(axes[0], np.asarray(o.envelope_overturned, float), extent)
    axes[0].legend(handles=handles, fontsize=7, loc="upper right")
    im = axes[1].imshow(
        100 * np.asarray(o.overturned_share, float),
        origin="lower",
        aspect="auto",
        extent=extent,
        cmap=CONTINUOUS,
        vmin=0,
        vmax=100,
    )
    fig.colorbar(im, ax=axes[1], fraction=0.046, label="azimuths that overturn (%)")
    for ax, label in (
        (axes[0], "envelope: overturned at some azimuth"),
        (axes[1], "share of azimuths that overturn"),
    ):
        ax.set(xlabel="1/p (s)", ylabel="h/b (slenderness, -)", title=label)
    fig.suptitle(
        f"{o.station}: {len(o.azimuths_deg)} azimuths, governing {o.governing_azimuth_deg:g} deg",
        fontsize=10,
    )
    save_atomically(fig, path)


def plot_maps(m: RiskMap | dict, path: str, title: str = "", blocks=()) -> None:
    """Exact map beside surrogate map (h/b against 1/p), with the exact boundary curve on both, a
    top axis of size in metres, and each of ``blocks`` ((name, h/b, 1/p in s, overturned or
    None) per scene block) marked where it lies, labelled."""
    m = as_model(RiskMap, m)
    marks = [[str(n), float(x), float(y), o] for n, x, y, o in blocks]
    _cached_png("maps", [encode(m), title, marks], path, lambda p: _draw_maps(m, p, title, marks))


def _size_axis(ax) -> None:
    """A top axis of the half-diagonal R (m) for the map's 1/p (s): p = sqrt(3 g / 4 R)."""
    import numpy as np

    from ..model.block import p_rad_s, radius_m

    ax.secondary_xaxis(
        "top",
        functions=(
            lambda inv_p: radius_m(1.0 / np.maximum(inv_p, 1e-12)),
            lambda radius: 1.0 / p_rad_s(np.maximum(radius, 1e-12)),
        ),
    ).set_xlabel("R (m): half-diagonal of the block", fontsize=8)


def _mark_blocks(ax, marks) -> None:
    """The scene's blocks on a map: a labelled symbol at each one's h/b and 1/p."""
    for name, hb, ip, over in marks:
        symbol = "X" if over else "o" if over is not None else "s"
        ax.plot([ip], [hb], symbol, ms=7, mfc="white", mec="black", mew=1.3, clip_on=False)
        ax.annotate(name, (ip, hb), xytext=(5, 4), textcoords="offset points", fontsize=7)


def _draw_maps(m: RiskMap, path: str, title: str, marks=()) -> None:
    import numpy as np
    from matplotlib import colormaps

    hb, ip = np.asarray(m.h_over_b), np.asarray(m.inv_p_s)
    panels = [
        (grid, label, exact)
        for grid, label, exact in (
            (m.exact_overturned, "exact: overturned", True),
            (m.surrogate_probability, "surrogate: P(overturn)", False),
        )
        if grid is not None
    ]
    fig, axes = figure(
        1, len(panels), 5.2 * len(panels), 4.8, top_in=1.1, right_in=0.5, wspace=0.35, squeeze=False
    )
    extent = [ip[0], ip[-1], hb[0], hb[-1]]
    for ax, (grid, label, exact) in zip(axes[0], panels, strict=True):
        img = np.asarray(grid, dtype=float)
        handles = []
        if exact:  # a verdict: two colours and a legend
            handles = _verdict_map(ax, img, extent)
        else:
            if given(m.surrogate_in_domain):
                img = np.where(np.asarray(m.surrogate_in_domain), img, np.nan)  # grey: outside its ranges
            cmap = colormaps[CONTINUOUS].with_extremes(bad=OUTSIDE)
            im = ax.imshow(
                img,
                origin="lower",
                aspect="auto",
                extent=extent,
                cmap=cmap,
                vmin=0,
                vmax=1,
                interpolation="nearest",
            )
            fig.colorbar(im, ax=ax, fraction=0.046, label="P(overturn)")
        curves = (
            (m.boundary_h_over_b, "k-", "exact boundary"),
            (m.surrogate_boundary_h_over_b, "w--", "surrogate boundary (P = 0.5)"),
        )
        for curve, style, name in curves:
            if curve:
                y = np.array([np.nan if v is None else v for v in curve])
                ax.plot(ip, y, style, lw=1.4, label=name)
        ax.set_xlabel("1/p (s): block size")
        ax.set_ylabel("h/b (slenderness, -)")
        _size_axis(ax)
        _mark_blocks(ax, marks)
        ax.set_title(label + ("" if exact else " (grey: outside the model's ranges)"), fontsize=9, pad=34)
        ax.legend(handles=[*handles, *ax.get_legend_handles_labels()[0]], fontsize=7, loc="upper right")
    agreement = f"  (agreement {m.agreement:.1%})" if given(m.agreement) else ""
    fig.suptitle(title + agreement, fontsize=10)
    save_atomically(fig, path)


def plot_rocking_spectra(spec: RockingSpectra | dict, path: str, title: str = "") -> None:
    """Paper Fig. 6: theta_max/theta_c and minimum overturning PGA against T_p, record vs pulse."""
    spec = as_model(RockingSpectra, spec)
    _cached_png(
        "rocking-spectra", [encode(spec), title], path, lambda p: _draw_rocking_spectra(spec, p, title)
    )


def _draw_rocking_spectra(spec: RockingSpectra, path: str, title: str) -> None:
    import numpy as np

    t = np.asarray(spec.periods_s)
    fig, axes = figure(1, 2, 9.5, 3.8, top_in=0.5, wspace=0.3)
    for values, style, label in (
        (spec.record_theta_max_ratio, "k-", "record"),
        (spec.pulse_theta_max_ratio, "ro--", "pulse"),
    ):
        if given(values):
            y = np.array([np.nan if v is None else v for v in values], float)
            axes[0].plot(t, np.minimum(y, 1.2), style, lw=1, ms=3, label=label)
    for values, style, label in (
        (spec.record_min_overturning_pga_g, "k-", "record"),
        (spec.pulse_min_overturning_pga_g, "ro--", "pulse"),
    ):
        if given(values):
            axes[1].plot(t, [np.nan if v is None else v for v in values], style, lw=1, ms=3, label=label)
    axes[0].set_ylabel("theta_max / theta_c (capped at 1.2)")
    axes[1].set_ylabel("minimum overturning PGA (g)\n(gaps: does not overturn up to 4x)")
    for ax in axes:
        ax.set_xlabel("T_p = 2 pi / p (s)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"{title}: theta_c = {spec.theta_c} rad", fontsize=10)
    save_atomically(fig, path)
