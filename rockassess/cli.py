"""The `rockassess` command line: parses options, calls the library, prints.

Human output (tables, summaries, results) goes to stdout, and with ``--json`` the JSON alone
does; progress, notes, warnings and errors go to stderr. Text from files and users is printed
as text (``terminal``). Exit codes: 0 done, 1 a --fail-on condition met, 2 bad input or usage.
"""

from __future__ import annotations

import contextlib
import dataclasses
import errno
import json
import os
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from . import cache as caches
from . import registry
from .assess import gates
from .constants import SCHEMA_VERSION
from .dynamics.simulate import simulate as run_simulation
from .dynamics.spectra import overturning_spectrum
from .errors import RockassessError
from .model.block import Block
from .model.pulses import pulse as make_pulse
from .report import folders, tables
from .report.terminal import SafeConsole, clean
from .run.interrupts import Terminated, signals_raise

app = typer.Typer(add_completion=True, no_args_is_help=True, rich_markup_mode=None,
                  pretty_exceptions_enable=False, pretty_exceptions_show_locals=False,
                  context_settings={"help_option_names": ["-h", "--help"]},
                  help="Overturning assessment of free-standing rigid blocks under near-fault motion. "
                       "Exit codes: 0 done, 1 a --fail-on condition met, 2 bad input or usage, "
                       "3 internal error (traceback in a log file; --debug prints it), 130 interrupted "
                       "(Ctrl-C), 143 terminated (SIGTERM); campaign and fragility then write what they "
                       "finished.")


def _version(value: bool):
    if value:
        from ._version import __version__

        typer.echo(f"rockassess {__version__}")
        raise typer.Exit()


@app.callback()
def _main_options(version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                               help="Print the version and exit."),
                  quiet: bool = typer.Option(False, "--quiet", "-q", help="No tables, progress or "
                                             "messages (errors still print; --json output too); before "
                                             "or after the command."),
                  debug: bool = typer.Option(False, "--debug", help="Print the traceback of an internal "
                                             "error (exit 3) on stderr; before or after the command.")):
    """Overturning assessment of free-standing rigid blocks under near-fault motion."""
    err.quiet = show.quiet = quiet
plugins_app = typer.Typer(add_completion=False, rich_markup_mode=None, invoke_without_command=True,
                          help="List installed plugins (pulses, solvers, surrogates, readers).")
app.add_typer(plugins_app, name="plugins")

#: Human output (tables, summaries, results) goes to stdout, as git, pytest and ruff do; progress,
#: notes, warnings and errors to stderr. Both print text as text (``terminal.SafeConsole``).
show = SafeConsole(width=None if sys.stdout.isatty() else 120)
err = SafeConsole(stderr=True, width=None if sys.stderr.isatty() else 120)


@contextlib.contextmanager
def _errors(junit_in: str | None = None):
    """Library errors become one line on stderr and exit code 2, never a traceback; with
    ``junit_in`` (a report folder) a junit.xml with that one error case is written there, and
    after an internal error too (which then goes on to ``main``: exit 3)."""
    try:
        yield
    except RockassessError as exc:
        print(f"rockassess: error: {clean(exc)}", file=sys.stderr)  # printed even with --quiet
        if junit_in is not None:
            from .report.writers import write_error

            write_error(junit_in, str(exc))
        raise typer.Exit(code=2) from None
    except (typer.Exit, typer.Abort, typer.BadParameter):
        raise
    except Exception as exc:  # a bug or a plugin's crash: no stale report beside a junit error case
        if junit_in is not None:
            from .report.writers import write_error

            write_error(junit_in, f"internal error: {type(exc).__name__}: {exc}")
        raise


@contextlib.contextmanager
def _progress(description: str):
    """A spinner with the elapsed time on stderr while a long step runs (on a terminal, --json
    included; --quiet silences it). Yields a function that updates the description."""
    from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

    from .run.progress import reporting

    with Progress(SpinnerColumn(), TextColumn("{task.description}"), TimeElapsedColumn(), console=err,
                  transient=True, disable=not err.is_terminal) as bar:
        task = bar.add_task(description, total=None)
        now = [description]

        def say(message: str) -> None:
            now[0] = message
            bar.update(task, description=message)

        def blocks(done: int, total: int) -> None:  # a long kernel's blocks done, after the step's words
            bar.update(task, description=f"{now[0]}: {done} of {total} blocks")

        with reporting(blocks):
            yield say


@contextlib.contextmanager
def _write_partial(write):
    """A run stopped by a signal (Ctrl-C, SIGTERM) writes what it finished (the exception's
    ``partial``, marked so) with ``write`` and says so, then stops with 130 or 143."""
    from .run.interrupts import Terminated

    try:
        yield
    except (KeyboardInterrupt, Terminated) as exc:
        part = getattr(exc, "partial", None)
        how = "SIGTERM" if isinstance(exc, Terminated) else "Ctrl-C"
        if part is None:
            print(f"rockassess: stopped by {how} before anything was finished; nothing written",
                  file=sys.stderr)
            raise
        written = write(part)
        done = part["partial"]
        print(f"rockassess: stopped by {how}: {done['finished']} of {done['of']} record(s) finished, "
              f"written (marked partial) to {clean(written[0].parent)}/", file=sys.stderr)
        raise


def _emit_json(payload: dict, versioned: bool = True) -> None:
    """The one JSON printer: strict JSON on stdout; a number that is not finite becomes null,
    with its JSON pointer and the reason under ``non_finite``."""
    from .report.writers import dumps, plain

    nulls: dict = {}
    data = plain({"schema_version": SCHEMA_VERSION, **payload} if versioned else payload, nulls)
    if nulls:
        data["non_finite"] = nulls
    typer.echo(dumps(data, indent=2))


def announce_compiling(*solvers: str) -> None:
    """Say, before the work, that a solver will compile on this first run (else it looks hung),
    and compile it then, with a spinner and the time it took."""
    import time

    from .dynamics.simulate import get_solver, simulate
    from .model.block import Block
    from .model.pulses import pulse

    for name in dict.fromkeys(solvers):
        solver = get_solver(name)
        if not getattr(solver, "compiled", lambda: True)():
            err.print(
                f"compiling the {solver.name} solver (first run only; 10-20 s on 2 cores)...",
                highlight=False,
            )
            t0 = time.perf_counter()
            try:
                with _progress(f"compiling the {solver.name} solver"):
                    simulate(Block(0.5, 2.0), pulse("ricker", 1.0, 1.0), solver)  # a tiny case compiles it
            except Exception:  # noqa: BLE001 - the real work reports what is wrong, in its own words
                continue
            err.print(f"compiled in {time.perf_counter() - t0:.0f} s (kept in numba's cache for later runs)",
                      highlight=False)


def render_table(title: str, columns, rows) -> None:
    """The one table renderer of every command (rich, on the message console)."""
    from rich.table import Table

    table = Table(title=clean(title))
    for col in columns:
        table.add_column(clean(col))
    for row in rows:
        table.add_row(*(clean(cell) for cell in row))
    show.print(table)


def _finite(x):
    """JSON has no NaN: None stands for 'none' (no uplift time, no overturning time)."""
    return None if x is None or not np.isfinite(x) else float(x)


def parse_options(items) -> dict:
    """--solver-option KEY=VALUE pairs: integers stay integers, other numbers are floats."""
    out = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        try:
            if not sep or not key.strip():
                raise ValueError
            out[key.strip()] = int(value) if value.strip().lstrip("+-").isdigit() else float(value)
        except ValueError:
            raise RockassessError(f"--solver-option expects KEY=NUMBER, got {item!r}") from None
    return out


def parse_shape(items: list[str]) -> dict[str, float]:
    """KEY=VALUE pairs of pulse shape parameters."""
    shape = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        try:
            if not sep:
                raise ValueError
            shape[key.strip()] = float(value)
        except ValueError:
            raise RockassessError(f"--shape expects KEY=NUMBER, got {item!r}") from None
    return shape


MAX_VALUES = 100_000  # the most values a range or list option may hold


def parse_range(text: str) -> np.ndarray:
    """'start:stop:step' (stop included) or 'a,b,c' into an array (at most MAX_VALUES values)."""
    try:
        if ":" in text:
            start, stop, step = (float(x) for x in text.split(":"))
            if not (step > 0 and stop >= start and np.isfinite(start) and np.isfinite(stop)):
                raise ValueError
            n = int(np.floor((stop - start) / step + 1e-9)) + 1
            if n > MAX_VALUES:
                raise RockassessError(
                    f"{text!r} gives {n:,} values; at most {MAX_VALUES:,}: use a larger STEP"
                )
            return start + step * np.arange(n)
        if text.count(",") >= MAX_VALUES:
            raise RockassessError(f"a list of more than {MAX_VALUES:,} values; give fewer")
        return np.array([float(x) for x in text.split(",") if x.strip()])
    except ValueError:
        raise RockassessError(
            f"expected START:STOP:STEP (STOP >= START, STEP > 0) or a comma list of numbers, got {text!r}"
        ) from None


def make_block(b, h, alpha_c, p, r, width=None, height=None) -> Block:
    """A block from --b/--h (half, m), --width/--height (full, m) or --alpha-c/--p, never a mix."""
    given = [pair for pair in ((b, h), (width, height), (alpha_c, p)) if any(v is not None for v in pair)]
    if len(given) == 1 and all(v is not None for v in given[0]):
        if b is not None:
            return Block(b=b, h=h, r=r)
        if width is not None:
            return Block(b=width / 2, h=height / 2, r=r)
        return Block.from_alpha_p(alpha_c=alpha_c, p=p, r=r)
    raise RockassessError(
        "give the block either as --b and --h (half-width, half-height in m), "
        "as --width and --height (full, in m) or as --alpha-c and --p (b/h in g, "
        "p in rad/s)"
    )


# Options shared by several commands, declared once (typer's Annotated form; bounds checked by
# the parser, so a bad value is one line and exit 2 before any work).
BHalf = Annotated[float | None, typer.Option("--b", help="Half-width b (m): half the block's width.")]
HHalf = Annotated[float | None, typer.Option("--h", help="Half-height h (m): half the block's height.")]
Width = Annotated[float | None, typer.Option("--width", help="Full width 2b (m), instead of --b.")]
Height = Annotated[float | None, typer.Option("--height", help="Full height 2h (m), instead of --h.")]
AlphaC = Annotated[float | None, typer.Option("--alpha-c", help="alpha_c = b/h = tan(theta_c), in g.")]
PRad = Annotated[float | None, typer.Option("--p", help="Frequency parameter p = sqrt(3g/4R), rad/s.")]
Restitution = Annotated[
    float | None, typer.Option("--r", help="Restitution r in [0, 1] (default: Housner, Eq. 4).")
]
SolverName = Annotated[str, typer.Option("--solver", help="Solver plugin name.")]
SolverOptions = Annotated[
    list[str] | None,
    typer.Option(
        "--solver-option",
        help="A solver setting KEY=VALUE (repeatable), e.g. rtol=1e-12; see the solver's options.",
    ),
]
AsJson = Annotated[bool, typer.Option("--json", help="Machine output alone on stdout.")]
Shape = Annotated[
    list[str] | None, typer.Option("--shape", help="Pulse shape parameter KEY=VALUE (repeatable).")
]
Component = Annotated[
    str | None, typer.Option("--component", help="Only the component ending with this (E, N, 180, ...).")
]
Units = Annotated[str | None, typer.Option("--units", help="Samples already in m/s2, cm/s2, gal or g.")]
Inventory = Annotated[
    str | None, typer.Option("--inventory", help="StationXML with the response (default: sibling .xml).")
]
Sensitivity = Annotated[float | None, typer.Option("--sensitivity", help="Counts per m/s^2 (no StationXML).")]
Dt = Annotated[
    float | None, typer.Option("--dt", help="Sampling interval (s) of a single-column text record.")
]
Vertical = Annotated[bool, typer.Option("--vertical", help="Keep vertical components too.")]
VerticalG = Annotated[
    float | None,
    typer.Option("--vertical", help="A constant vertical ground acceleration (g, upwards positive: "
                 "it adds to gravity), carried in Eq. (2); -1 < value."),
]
AllowPartial = Annotated[
    bool,
    typer.Option(
        "--allow-partial",
        help="Assess a record that lacks samples or "
        "channels its file or metadata promise (the report says what is missing).",
    ),
]
AllowOffset = Annotated[bool, typer.Option(
    "--allow-offset", help="Assess a component whose velocity drifts (a DC offset or trend: the offset rule) "
    "as it is, rather than refuse it; --process demean,baseline corrects it instead.")]
AllowCoarseDt = Annotated[bool, typer.Option(
    "--allow-coarse-dt", help="Assess a record sampled more coarsely than 0.05 s (refused by default).")]
Parquet = Annotated[bool, typer.Option(
    "--parquet", help="Write each CSV table as Parquet too (needs pyarrow).")]
NoCache = Annotated[bool, typer.Option(
    "--no-cache", help="Read and write no cache (fits, tables, maps, spectra, figures).")]
Process = Annotated[
    str | None,
    typer.Option(
        "--process",
        help="Processing steps: demean,detrend,baseline,"
        "bandpass=LO:HI,trim=START:END (Arias fractions). Default: none.",
    ),
]


@dataclass(frozen=True)
class ReadOptions:
    """How the records named on a command line are read and processed (one object for every
    command that reads records)."""

    component: str | None = None
    units: str | None = None
    inventory: str | None = None
    sensitivity: float | None = None
    dt: float | None = None
    vertical: bool = False
    process: str | None = None
    allow_partial: bool = False
    allow_offset: bool = False
    allow_coarse_dt: bool = False

    def read(self, paths, assessing: bool = True) -> list:
        """The records, read (``rockassess.read_record``) and processed as asked; to be assessed
        (``assessing``), they must pass ``records.assessable`` with the user's waivers."""
        from .io.processing import parse_steps, process
        from .io.records import assessable, read_record

        steps = parse_steps(self.process)
        records = read_record(
            list(paths),
            component=self.component,
            units=self.units,
            inventory=self.inventory,
            sensitivity=self.sensitivity,
            dt=self.dt,
            vertical=self.vertical,
            allow_partial=self.allow_partial,
        )
        records = [process(rec, **steps) for rec in records] if steps else records
        if not assessing:
            return records
        return assessable(records, self.allow_offset, self.allow_coarse_dt)

    def read_motions(self, paths) -> list:
        """The records as motions (``rockassess.io.records.group_motions``): per station, the
        horizontals with their azimuths and the vertical."""
        from .io.records import group_motions

        return group_motions(dataclasses.replace(self, vertical=True).read(paths))


def _band_label(band: dict) -> str:
    """'1.1316-10.0000+: no-impact (1 at the lower edge)': the mode that holds inside first."""
    upper = f"{band['upper']:.4f}{'+' if band['open_upper'] else ''}"
    text = f"{band['lower']:.4f}-{upper}: {band['mode_inside']}"
    if band["mode_inside"] != band["mode"]:
        text += f" ({band['mode']} at the lower edge)"
    return text


def check_png(plot: str | None) -> None:
    """--plot writes PNG files only, where it can write; say so before any work is done."""
    check_output(plot, ".png", "--plot writes PNG files")


def check_output(path: str | None, suffix: str, what: str) -> None:
    """An output file named with ``suffix`` where it can be written; said before any work."""
    if path is None:
        return
    if not path.lower().endswith(suffix):
        raise RockassessError(f"{path}: {what}; give a name ending in {suffix}")
    if Path(path).is_dir():
        raise RockassessError(f"{path}: is a folder; give a file name ending in {suffix}")
    folder = Path(path).resolve().parent
    while not folder.exists():  # the first folder that exists must be one we can write in
        folder = folder.parent
    if not folder.is_dir() or not os.access(folder, os.W_OK):
        raise RockassessError(f"{path}: cannot write there ({folder} is not a writable folder)")


@app.command()
def simulate(
    pulse: str = typer.Option(..., "--pulse", help="Pulse plugin name (sine, cosine, ricker, ...)."),
    amplitude: float = typer.Option(..., "--amplitude", help="Pulse amplitude A_PG in g."),
    frequency: float = typer.Option(..., "--frequency", help="Pulse frequency f in Hz."),
    polarity: int = typer.Option(1, "--polarity", help="+1 or -1."),
    t0: float = typer.Option(0.0, "--t0", help="Pulse start time (s)."),
    shape: Shape = None,
    b: BHalf = None,
    h: HHalf = None,
    width: Width = None,
    height: Height = None,
    alpha_c: AlphaC = None,
    p: PRad = None,
    r: Restitution = None,
    solver: SolverName = "exact",
    solver_option: SolverOptions = None,
    vertical: VerticalG = None,
    as_json: AsJson = False,
):
    """Rocking response of one block to one idealised pulse."""
    with _errors():
        block = make_block(b, h, alpha_c, p, r, width, height)
        exc = make_pulse(
            pulse, amplitude=amplitude, frequency=frequency, polarity=polarity, t0=t0, **parse_shape(shape)
        )
        announce_compiling(solver)
        res = run_simulation(block, exc, solver=solver, vertical=vertical, **parse_options(solver_option))
        if not res.success:
            raise RockassessError(f"solver {res.solver!r} failed: {res.message}")
        out = {
            "block": block.as_dict(),
            "excitation": exc.describe(),
            "vertical_g": vertical,
            "solver": res.solver,
            "overturned": res.overturned,
            "mode": res.mode,
            "impacts": res.impacts,
            "theta_max_ratio": res.theta_max_ratio,
            "t_uplift_s": _finite(res.t_uplift),
            "t_overturn_s": _finite(res.t_overturn),
        }
    if as_json:
        _emit_json(out)
        return
    verdict = "OVERTURNS" if res.overturned else "survives"
    with_v = "" if vertical is None else f" with a vertical {vertical:+g} g"
    show.print(
        f"{exc!r}{with_v} on block b={block.b:.4g} m, h={block.h:.4g} m "
        f"(alpha_c={block.alpha_c:.4g} g, p={block.p:.4g} rad/s, r={block.r:.4g}): "
        f"{verdict}; mode {res.mode}, impacts {res.impacts}, "
        f"theta_max/theta_c = {res.theta_max_ratio:.6g}"
    )


@app.command()
def spectrum(
    pulse: str = typer.Option(..., "--pulse", help="Pulse plugin name."),
    omega_ratio: str = typer.Option(
        "0.5:8:0.25", "--omega-ratio", help="w/p values: START:STOP:STEP or a comma list."
    ),
    b: BHalf = None,
    h: HHalf = None,
    width: Width = None,
    height: Height = None,
    alpha_c: AlphaC = None,
    p: PRad = None,
    r: Restitution = None,
    solver: SolverName = "exact",
    solver_option: SolverOptions = None,
    a_max: Annotated[
        float, typer.Option("--a-max", min=1.0001, max=1000.0, help="Highest amplification scanned (1-1000).")
    ] = 10.0,
    n_scan: Annotated[
        int,
        typer.Option(
            "--n-scan", min=3, max=100_000, help="Amplitude scan points before refinement (3-100000)."
        ),
    ] = 400,
    shape: Shape = None,
    vertical: VerticalG = None,
    plot: str | None = typer.Option(None, "--plot", help="Write the spectrum as a PNG."),
    as_json: AsJson = False,
):
    """Overturning-amplification spectrum: every overturning band against w/p (paper Fig. 3, 9)."""
    with _errors():
        block = make_block(b, h, alpha_c, p, r, width, height)
        ratios = parse_range(omega_ratio)
        check_png(plot)
        announce_compiling(solver)
        with _progress(f"overturning spectrum: {ratios.size} w/p x {n_scan} amplitudes, then the band edges"):
            spec = overturning_spectrum(
                pulse,
                block,
                ratios,
                solver=solver,
                a_max=a_max,
                n_scan=n_scan,
                pulse_shape=parse_shape(shape),
                vertical=vertical,
                **parse_options(solver_option),
            )
        if plot is not None:
            from .report.plots import plot_spectrum

            plot_spectrum(
                spec,
                plot,
                title=f"{pulse} pulse, alpha_c={block.alpha_c:.3g}, p={block.p:.3g} rad/s, r={block.r:.3g}",
            )
    rows = [
        {
            "omega_ratio": float(x),
            "frequency_hz": float(x * block.p / (2 * np.pi)),
            "min_amplification": _finite(m),
            "min_amplitude_g": _finite(mg),
            "bands": bands,
        }
        for x, m, mg, bands in zip(
            spec.omega_ratio, spec.min_amplification, spec.min_amplitude_g, spec.bands, strict=True
        )
    ]
    if as_json:
        _emit_json(
            {
                "pulse": pulse,
                "solver": spec.solver,
                "block": block.as_dict(),
                "amplitude_unit_g": spec.amplitude_unit_g,
                "a_max": spec.a_max,
                "vertical_g": vertical,
                "spectrum": rows,
                "plot": plot,
            }
        )
        return
    cells = []
    for row in rows:
        bands = "; ".join(_band_label(bd) for bd in row["bands"]) or f"none up to {a_max:g}"
        mg = row["min_amplitude_g"]
        cells.append(
            (
                f"{row['omega_ratio']:.3g}",
                f"{row['frequency_hz']:.3g}",
                "-" if mg is None else f"{mg:.4f}",
                bands,
            )
        )
    render_table(
        f"Overturning amplification a_p/(g {spec.uplift_model}), {pulse} pulse, solver {spec.solver}"
        + ("" if vertical is None else f", vertical {vertical:+g} g"),
        ("w/p", "f (Hz)", "min a_p (g)", "overturning bands (amplification: mode)"),
        cells,
    )
    if plot:
        show.print(f"plot written to {plot}")


@app.command()
def inspect(
    records: list[str] = typer.Argument(..., help="Record file(s)."),
    component: Component = None,
    units: Units = None,
    inventory: Inventory = None,
    sensitivity: Sensitivity = None,
    dt: Dt = None,
    vertical: Vertical = False,
    process: Process = None,
    allow_partial: AllowPartial = False,
    plot: str | None = typer.Option(
        None, "--plot", help="Write acceleration, velocity and displacement traces, the 5 %-damped "
        "response spectrum and the Fourier amplitude spectrum as a PNG."
    ),
    as_json: AsJson = False,
):
    """Format, components, sampling, peak values, Arias intensity and unit provenance of records;
    with --json also Sa (5 % damped) at the periods of rockassess.io.response.SPECTRUM_PERIODS_S."""
    from .io.processing import intensity_measures
    from .io.response import spectrum_entry

    with _errors():
        check_png(plot)
        recs = ReadOptions(
            component, units, inventory, sensitivity, dt, vertical, process, allow_partial
        ).read(records, assessing=False)  # inspect shows a file as it is
        rows = [{**rec.describe(), **intensity_measures(rec)} for rec in recs]
        if plot is not None:
            from .report.plots import plot_record

            plot_record(recs, plot)
    if as_json:
        for row, rec in zip(rows, recs, strict=True):
            row["response_spectrum"] = spectrum_entry(rec)
        _emit_json({"records": rows, "plot": plot})
        return
    render_table(
        ", ".join(dict.fromkeys(row["source"] for row in rows)),
        (
            "format",
            "component",
            "npts",
            "dt (s)",
            "duration (s)",
            "PGA (g)",
            "PGV (cm/s)",
            "PGD (cm)",
            "Arias (m/s)",
            "D5-95 (s)",
        ),
        [
            (
                row["format"],
                f"{row['station']}.{row['component']}",
                str(row["npts"]),
                f"{row['dt_s']:g}",
                f"{row['duration_s']:.2f}",
                f"{row['pga_g']:.4f}",
                f"{row['pgv_cm_s']:.2f}",
                f"{row['pgd_cm']:.2f}",
                f"{row['arias_m_s']:.3f}",
                f"{row['d5_95_s']:.2f}",
            )
            for row in rows
        ],
    )
    for row in rows:
        show.print(
            f"{row['station']}.{row['component']}: " + "; ".join(row["provenance"]),
            markup=False,
            highlight=False,
        )
    if plot:
        show.print(f"plot written to {plot}")


@app.command()
def fit(
    records: list[str] = typer.Argument(..., help="Record file(s)."),
    pulse: list[str] | None = typer.Option(None, "--pulse", help="Pulse type(s) to fit (default: all)."),
    component: Component = None,
    units: Units = None,
    inventory: Inventory = None,
    sensitivity: Sensitivity = None,
    dt: Dt = None,
    process: Process = None,
    allow_partial: AllowPartial = False,
    allow_offset: AllowOffset = False,
    allow_coarse_dt: AllowCoarseDt = False,
    no_cache: NoCache = False,
    plot: str | None = typer.Option(None, "--plot", help="Overlay record and fitted pulses (PNG)."),
    rocking_grid: Annotated[
        int,
        typer.Option("--rocking-grid", min=0, max=100, help="Cells per axis of the default map (h/b 2-12, "
                     "1/p 0.1-1 s) whose exact verdicts the rocking equivalent matches (0: off)."),
    ] = 30,
    as_json: AsJson = False,
):
    """Fit the idealised pulses to each horizontal component. Listed best first: the rocking-
    equivalent types (verdict agreement within 5 points of the best) first, then by how well the
    acceleration correlates with the record. Then the two named equivalents: kinematic (the
    waveform fit) and rocking (the pulse whose exact map best matches the record's)."""
    from .assess.pipeline import pair_pulse_likeness
    from .equivalent.equivalence import equivalents
    from .equivalent.fitting import fit_pulse, fitted_pulse
    from .io.records import group_motions
    from .report.text import yes_no

    with _errors(), caches.bypass(no_cache):
        check_png(plot)
        recs = ReadOptions(component, units, inventory, sensitivity, dt, False, process, allow_partial,
                           allow_offset, allow_coarse_dt).read(records)
        announce_compiling("exact")
        results = []
        with _progress("fitting") as say:
            for rec in recs:
                say(f"{rec.name}: fitting every pulse type")
                res = fit_pulse(rec, pulse or None)
                say(f"{rec.name}: the kinematic and rocking equivalents")
                res["equivalents"] = equivalents(rec, pulse or None, rocking_grid)
                results.append(res)
            pairs = pair_pulse_likeness(group_motions(recs))  # a station's pair over every orientation
            for rec, res in zip(recs, results, strict=True):
                if rec.name in pairs:
                    res["pulse_likeness"] = {**res.pulse_likeness, "pair": pairs[rec.name]}
        if plot is not None:
            from .report.plots import plot_fit
            from .report.text import labelled_pulses

            plot_fit(recs[0], labelled_pulses(results[0]["equivalents"]), plot, fitted_pulse)
    payload = [{k: v for k, v in res.items() if k != "cached"} for res in results]
    if as_json:
        _emit_json(payload[0] if len(payload) == 1 else {"components": payload})
        return
    for res in results:
        cells = []
        for f in res.fits:
            q = f["quality"]
            rock = q.get("rocking")
            cells.append(
                (
                    f["pulse"],
                    f"{f['amplitude_g']:.3f}",
                    f"{f['frequency_hz']:.3f}",
                    f"{f['t0_s']:.2f}",
                    f"{f['polarity']:+d}",
                    f["method"],
                    f"{q['acc_correlation']:.2f}",
                    f"{q['vel_correlation']:.2f}",
                    "-" if rock is None else f"{100 * rock['verdict_agreement']:.1f} %",
                    yes_no(f.get("rocking_equivalent")),
                )
            )
        render_table(
            f"{res.record} component {res.component}: best {res.best} (rocking-equivalent types first, "
            "then by acceleration correlation)",
            (
                "pulse",
                "A (g)",
                "f (Hz)",
                "t0 (s)",
                "pol",
                "method",
                "acc corr",
                "vel corr",
                "rocking agreement",
                "rocking-equivalent",
            ),
            cells,
        )
        like = res.pulse_likeness
        baker = like.get("baker_2007", {})
        show.print(
            f"pulse-likeness of this component: {like['classification']} "
            f"(Shahi & Baker 2014 score {like['score']:.2f}, Tp {like['tp_s']:.2f} s; Baker 2007 "
            f"{baker.get('classification', '-')}, PI {baker.get('pulse_indicator', float('nan')):.2f}, "
            f"Tp {baker.get('tp_s', float('nan')):.2f} s); {res.trust}"
            + (" [cached]" if res.cached else ""),
            markup=False,
            highlight=False,
        )
        pair = like.get("pair")
        if pair:
            show.print(f"pulse-likeness of the station's pair over every orientation: "
                       f"{pair['classification']}, strongest at azimuth {pair['azimuth_deg']:g} deg, "
                       f"Tp {pair['tp_s']:.2f} s, pulse peak velocity {pair['pulse_pgv_cm_s']:.1f} cm/s",
                       highlight=False)
        eq = res["equivalents"]
        k = eq["kinematic"]
        show.print(f"kinematic equivalent: {k['pulse']} {k['amplitude_g']:.3f} g {k['frequency_hz']:.3f} Hz "
                  "(the waveform fit)", highlight=False)
        rock = eq["rocking"]
        if rock is not None:
            e = rock["errors"]
            show.print(
                f"rocking equivalent: {rock['pulse']} {rock['amplitude_g']:.3f} g "
                f"{rock['frequency_hz']:.3f} Hz, "
                f"equivalence error {e['fraction']:.1%} of the {rock['target']} (missed {e['missed']:.1%}, "
                f"false alarms {e['false_alarm']:.1%})"
                + ("; " + "; ".join(rock["at_bound"]) if rock["at_bound"] else ""),
                highlight=False,
            )
    if plot:
        show.print(f"plot written to {plot}")


@app.command()
def train(
    pulse: list[str] | None = typer.Option(None, "--pulse", help="Pulse type(s) to train rocknet for."),
    samples: Annotated[
        int, typer.Option("--samples", min=100, max=50_000_000, help="Exact-labelled training cases.")
    ] = 80000,
    seed: Annotated[int, typer.Option("--seed", min=0, help="Seed of data, split and initialisation.")] = 0,
    epochs: Annotated[
        int | None, typer.Option("--epochs", min=1, max=100_000, help="Most epochs (early stopping may end "
                                 "sooner); default 300 (rocknet), 25 (--record).")
    ] = None,
    test_size: Annotated[
        int,
        typer.Option("--test-size", min=100, max=50_000_000, help="Fresh uniform test cases for the card."),
    ] = 20000,
    hidden: str = typer.Option("40,40,40", "--hidden", help="Hidden layer widths, comma separated."),
    out: str = typer.Option("models", "--out", help="Folder for rocknet-<pulse>.onnx and its card."),
    record: bool = typer.Option(False, "--record", help="Train the record surrogate recordnet instead: "
                                "synthetic motions of published stochastic models, exact labels."),
    records: Annotated[int, typer.Option("--records", min=10, max=1_000_000,
                                         help="--record: synthetic training records.")] = 3000,
    validate: list[str] | None = typer.Option(None, "--validate", help="--record: recorded motions (never "
                                              "trained on) whose maps the model card measures errors on."),
    as_json: AsJson = False,
):
    """Train rocknet (or, with --record, recordnet) on exact-solver data, export ONNX, write the
    model card (extra 'train')."""
    with _errors():
        try:
            import torch  # noqa: F401
        except ImportError:
            raise RockassessError("training needs torch: pip install 'rockassess[train]'") from None
        if record:
            card = _train_recordnet(records, seed, epochs or 25, validate or [], out)
            if as_json:
                _emit_json({"models": [card]})
            return
        if not pulse:
            raise RockassessError("give --pulse NAME (rocknet) or --record (recordnet)")
        from .training.rocknet import train_rocknet, write_model

        cards = []
        for name in pulse:
            err.print(f"training rocknet for {name}: {samples} cases, seed {seed}")
            try:
                widths = tuple(int(x) for x in hidden.split(","))
            except ValueError:
                raise RockassessError(f"--hidden expects widths like 40,40,40, got {hidden!r}") from None
            result = train_rocknet(
                name,
                n_samples=samples,
                seed=seed,
                max_epochs=epochs or 300,
                hidden=widths,
                n_test=test_size,
                log=lambda m: err.print(m, highlight=False),
            )
            paths = write_model(result, out)
            cards.append(result["card"])
            m = result["card"]["metrics"]
            show.print(
                f"{name}: test accuracy {100 * m['uniform_test_accuracy']:.2f} % "
                f"(near edges {100 * (m['near_edge_accuracy'] or 0):.1f} %); wrote "
                + ", ".join(str(p) for p in paths),
                highlight=False,
            )
    if as_json:
        _emit_json({"models": cards})


def _train_recordnet(n_records: int, seed: int, epochs: int, validate: list[str], out: str) -> dict:
    """``train --record``: reads the validation records, trains (``recordnet.build``), prints."""
    from .training.recordnet import build

    validation_records = ReadOptions().read(validate) if validate else []
    err.print(f"training recordnet: {n_records} synthetic records, seed {seed}, {epochs} epochs")
    command = (f"rockassess train --record --records {n_records} --seed {seed} --epochs {epochs}"
               + "".join(f" --validate {v}" for v in validate))
    card, paths = build(n_records, seed, epochs, validation_records, out, command, log=lambda m: err.print(m))
    m = card["metrics"]
    recorded = m["shared_records_median_cell_error"]
    show.print(f"recordnet: synthetic validation error {m['synthetic_validation_cell_error']:.1%}"
               + (f", recorded motions' median {recorded:.1%}" if recorded is not None else "")
               + "; wrote " + ", ".join(str(p) for p in paths))
    return card


@app.command()
def predict(
    pulse: str = typer.Option(..., "--pulse", help="Pulse type."),
    amplitude: float = typer.Option(..., "--amplitude", help="Pulse amplitude A_PG in g."),
    frequency: float = typer.Option(..., "--frequency", help="Pulse frequency f in Hz."),
    b: BHalf = None,
    h: HHalf = None,
    width: Width = None,
    height: Height = None,
    alpha_c: AlphaC = None,
    p: PRad = None,
    r: Restitution = None,
    surrogate: str = typer.Option("rocknet", "--surrogate", help="Surrogate plugin name."),
    as_json: AsJson = False,
):
    """Surrogate probability that one block overturns under one idealised pulse."""
    from .surrogate.contract import predict as run_predict

    with _errors():
        block = make_block(b, h, alpha_c, p, r, width, height)
        exc = make_pulse(pulse, amplitude=amplitude, frequency=frequency)
        res = run_predict(block, exc, surrogate)
    out = {
        "block": block.as_dict(),
        "excitation": exc.describe(),
        "surrogate": res.surrogate,
        "probability": float(res.probability),
        "overturned": bool(res.overturned),
        "in_domain": bool(res.in_domain),
    }
    if as_json:
        _emit_json(out)
        return
    flag = "" if res.in_domain else " (outside the model's input ranges: not trustworthy)"
    show.print(
        f"{res.surrogate}: P(overturn) = {res.probability:.4f} -> "
        f"{'OVERTURNS' if res.overturned else 'survives'}{flag}",
        highlight=False,
    )


def _figures_epilog() -> str:
    from .report.glossary import SHORT

    return "Figures: " + " | ".join(SHORT[k] for k in ("overturned_fraction", "agreement", "margin", "mode"))


@app.command(epilog=_figures_epilog())
def evaluate(
    records: list[str] | None = typer.Argument(None, help="Record file(s); or those the scene names."),
    scene: str | None = typer.Option(None, "--scene", help="TOML scene: named blocks and outputs."),
    out: str = typer.Option("rockassess-report", "--out", help="Report folder (json, md, junit, png)."),
    fast: bool = typer.Option(False, "--fast", help="The map from the record surrogate (no exact map, no "
                              "fitted pulse, no spectra), its least sure cells settled exactly (--refine), "
                              "with an exact spot check of 100 of its cells."),
    surrogate: str = typer.Option("rocknet", "--surrogate", help="Pulse surrogate plugin name."),
    record_surrogate: str = typer.Option("recordnet", "--record-surrogate",
                                         help="Record surrogate plugin that answers --fast."),
    refine: Annotated[int | None, typer.Option(
        "--refine", min=0, help="--fast: cells settled by exact simulation where the surrogate is least "
        "sure and along its mistakes (default: 1/9 of the map, up to 1/3 while its mistakes run on; 0: the "
        "surrogate alone).")] = None,
    solver: SolverName = "exact",
    solver_option: SolverOptions = None,
    fail_on: str | None = typer.Option(
        None,
        "--fail-on",
        help="Exit 1 when met: overturn (a scene block "
        "overturns), probability>X or map-share>X; ':' may replace '>'.",
    ),
    r: float | None = typer.Option(
        None, "--r", help="One restitution for every block (default: Housner per block)."
    ),
    grid_size: Annotated[
        int, typer.Option("--grid-size", min=2, max=400, help="Map cells per axis (2-400).")
    ] = 60,
    h_over_b: str | None = typer.Option(
        None, "--h-over-b", help="Map slenderness axis: START:STOP:STEP or a list."
    ),
    inv_p: str | None = typer.Option(
        None, "--inv-p", help="Map size axis 1/p (s): START:STOP:STEP or a list."
    ),
    no_plots: bool = typer.Option(False, "--no-plots", help="Write no PNG files."),
    friction: float | None = typer.Option(
        None,
        "--friction",
        help="Friction coefficient mu of the base: "
        "flag the map cells where sliding may govern (scene blocks take "
        "'friction').",
    ),
    orientations: Annotated[
        int,
        typer.Option(
            "--orientations",
            min=0,
            max=36,
            help="Exact maps at N azimuths "
            "over 0-180 deg from a pair of horizontals: the envelope, the "
            "share of angles and the governing one (default 0: off).",
        ),
    ] = 0,
    vertical: bool = typer.Option(
        False,
        "--vertical",
        help="Carry each station's vertical component in the exact map, scene "
        "verdicts and orientation scan (Eq. 2, gravity times 1 + a_v); the map without it is reported too.",
    ),
    component: Component = None,
    units: Units = None,
    inventory: Inventory = None,
    sensitivity: Sensitivity = None,
    dt: Dt = None,
    process: Process = None,
    allow_partial: AllowPartial = False,
    allow_offset: AllowOffset = False,
    allow_coarse_dt: AllowCoarseDt = False,
    no_cache: NoCache = False,
    parquet: Parquet = False,
    as_json: AsJson = False,
):
    """Risk maps, scene verdicts and margins for each horizontal component; reports for people and CI."""
    from .assess import pipeline as assess
    from .assess.scenes import load_scene
    from .dynamics import maps
    from .report import writers as reports

    with _errors(junit_in=out), caches.bypass(no_cache):
        gates.evaluate_condition(fail_on, scene is not None)  # a bad condition fails before any work
        if parquet:
            tables.require_parquet()
        folders.target(out)  # a file or a dangling link there is refused before any work
        scn = load_scene(scene) if scene else None
        paths = list(records or []) or (scn.records if scn else [])
        if not paths:
            raise RockassessError("give a record file (or a scene with records = [...])")
        hb = parse_range(h_over_b) if h_over_b else np.linspace(*maps.DEFAULT_H_OVER_B, grid_size)
        ip = parse_range(inv_p) if inv_p else np.linspace(*maps.DEFAULT_INV_P_S, grid_size)
        hb, ip = maps.grid_axes(hb, ip)  # the grid's bounds are checked before any file is read
        reading = ReadOptions(component, units, inventory, sensitivity, dt, False, process, allow_partial,
                              allow_offset, allow_coarse_dt)
        recs = reading.read_motions(paths)
        announce_compiling(solver, "exact")
        with _progress("evaluating") as say:
            report = assess.evaluate(
                recs,
                scn,
                fast=fast,
                solver=solver,
                surrogate=surrogate,
                record_surrogate=record_surrogate,
                refine_cells=refine,
                r=r,
                h_over_b=hb,
                inv_p_s=ip,
                fail_on=fail_on,
                orientations=orientations,
                friction=friction,
                vertical=vertical,
                solver_options=parse_options(solver_option),
                progress=say,
            )
            say("writing the report")
            written = reports.write(report, out, plots=not no_plots, parquet=parquet)
    data = reports.report_json(report)
    if as_json:
        _emit_json(data, versioned=False)
    else:
        _print_summary(data, written)
    if report.get("fail_on", {}).get("met"):
        raise typer.Exit(code=1)


def _print_summary(data: dict, written) -> None:
    """What matters first: the verdict (the scene blocks that overturn, named with their full
    size, how and margin; the maps' shares; --fail-on), then the table, disagreements, what was
    skipped, definitions."""
    from .report import text as report_text
    from .report.glossary import SHORT

    cells = []
    for c in data["components"]:
        fit = c["fit"]["pulse"] if c["fit"] else None
        m = c["map"] or {}
        blocks = c["blocks"] or []
        cells.append(
            (
                c["name"],
                f"{c['record']['pga_g']:.3f}",
                "-"
                if fit is None
                else f"{fit['pulse']} {fit['amplitude_g']:.3f} g {fit['frequency_hz']:.3f} Hz "
                f"({c['fit']['stands_for_record']})",
                "-"
                if m.get("overturned_fraction") is None
                else f"{100 * m['overturned_fraction']:.1f} % of map",
                "-" if m.get("agreement") is None else f"{100 * m['agreement']:.1f} %",
                "-" if not blocks else f"{sum(bool(b.get('overturned')) for b in blocks)} of {len(blocks)}",
            )
        )
    for line in report_text.verdict_lines(data, plain=True):  # the verdict first
        show.print(f"verdict: {line}", highlight=False)
    render_table(
        f"rockassess: governing component {data['governing']['component']}",
        ("component", "PGA (g)", "equivalent pulse", "exact overturned", "agreement", "blocks overturned"),
        cells,
    )
    for c in data["components"]:
        if c.get("nothing_lifts"):
            show.print(f"{c['name']}: {c['nothing_lifts']}", highlight=False)
        for line in (report_text.pulses_line(c), report_text.errors_line(c), report_text.spot_check_line(c),
                     report_text.vertical_line(c)):
            if line:
                show.print(f"{c['name']}: {line}", highlight=False)
        for b in c["blocks"] or []:
            if b.get("disagrees"):
                show.print(
                    f"{c['name']}: {b['name']}: the surrogate (P = {b['surrogate_probability']:.2f}) "
                    f"and the exact verdict ({'overturns' if b.get('overturned') else 'survives'}) "
                    "disagree",
                    highlight=False,
                )
    sk = data["skipped"]
    scene_only = [o for o in sk["not_computed"] if o in ("blocks", "margin", "surrogate")]
    other = [o for o in sk["not_computed"] if o not in scene_only]
    show.print(
        f"skipped: {sk['no_uplift_blocks']} block(s) below uplift, {sk['cached_fits']} cached fit(s), "
        f"{sk['cached_maps']} cached map(s)"
        + (
            f"; also available with a scene: {', '.join(scene_only)}"
            if scene_only and not data["inputs"]["scene"]
            else ""
        )
        + (f"; not computed: {', '.join(other)}" if other else ""),
        highlight=False,
    )
    shown = ["pga_g", "equivalent_pulse", "overturned_fraction", "agreement", "errors"]
    if any(c["blocks"] for c in data["components"]):
        shown += ["blocks_overturned", "margin", "mode"]
    for key in shown:
        show.print(f"  {SHORT[key]}", style="dim", highlight=False, markup=False)
    show.print(
        f"report written to {written[0].parent}/ ({', '.join(p.name for p in written)})", highlight=False
    )


@plugins_app.callback()
def plugins(ctx: typer.Context, as_json: AsJson = False):
    """List installed plugins, with load errors reported instead of raised."""
    if ctx.invoked_subcommand is not None:
        return
    rows = registry.report()
    if as_json:
        _emit_json({"plugins": rows})
        return
    render_table(
        "rockassess plugins",
        ("kind", "name", "package", "api", "status", "summary"),
        [
            (
                row["kind"],
                row["name"],
                f"{row['package']} {row['version']}",
                str(row["api_version"]),
                row["status"] if row["status"] == "ok" else f"error: {row['error']}",
                row["summary"],
            )
            for row in rows
        ],
    )


@app.command()
def campaign(
    records: list[str] = typer.Argument(..., help="Record files: one task each."),
    scene: str = typer.Option(..., "--scene", help="TOML scene: the blocks every record is assessed for."),
    executor: str = typer.Option("local", "--executor", help="local (process pool) or dask."),
    scheduler: str | None = typer.Option(
        None, "--scheduler", help="Dask scheduler address (default: a LocalCluster)."
    ),
    workers: Annotated[
        int, typer.Option("--workers", min=1, max=256, help="Processes (local) or LocalCluster workers.")
    ] = 2,
    out: str = typer.Option(
        "rockassess-campaign", "--out", help="Folder for campaign.json, .md and junit.xml."
    ),
    surrogate: str = typer.Option("rocknet", "--surrogate", help="Surrogate plugin name."),
    fast: bool = typer.Option(False, "--fast", help="Each record's map from the record surrogate (with its "
                              "spot check), as evaluate --fast; the scene's blocks stay exact."),
    solver: SolverName = "exact",
    fail_on: str | None = typer.Option(
        None, "--fail-on", help="Exit 1 when met: overturn (a scene block overturns under some record)."
    ),
    worker_timeout: Annotated[
        float,
        typer.Option("--worker-timeout", min=1.0, max=86400.0, help="Dask: seconds to wait for a scheduler "
                     "and for each next result before the records without one are reported as failed."),
    ] = 120.0,
    units: Units = None,
    sensitivity: Sensitivity = None,
    allow_partial: AllowPartial = False,
    allow_offset: AllowOffset = False,
    allow_coarse_dt: AllowCoarseDt = False,
    no_cache: NoCache = False,
    parquet: Parquet = False,
    as_json: AsJson = False,
):
    """Assess many records against one scene. A record that cannot be assessed is reported and the
    others go on; the exit code is then 2 (after everything is written), else 1 when --fail-on is
    met, else 0."""
    from .fragility import campaign as camp

    with _errors(), caches.bypass(no_cache):  # the workers read it from the environment
        read = {
            k: v
            for k, v in (
                ("units", units),
                ("sensitivity", sensitivity),
                ("allow_partial", allow_partial or None),
            )
            if v is not None
        }
        folders.target(out)  # a file or a dangling link there is refused before any work
        if parquet:
            tables.require_parquet()
        with _progress(f"campaign: 0 of {len(records)} record(s) done") as say, \
                _write_partial(lambda part: camp.write(part, out)):
            result = camp.run_campaign(
                records,
                scene,
                executor=executor,
                scheduler=scheduler,
                workers=workers,
                options={"read": read, "evaluate": {"solver": solver, "surrogate": surrogate, "fast": fast},
                         "checks": {"allow_offset": allow_offset, "allow_coarse_dt": allow_coarse_dt}},
                fail_on=fail_on,
                worker_timeout_s=worker_timeout,
                progress=lambda done, total: say(f"campaign: {done} of {total} record(s) done"),
            )
        written = camp.write(result, out, parquet=parquet)
    code = 2 if result["failed"] else (1 if result.get("fail_on", {}).get("met") else 0)
    if as_json:
        _emit_json(result, versioned=False)
        if code:
            raise typer.Exit(code=code)
        return
    render_table(
        f"campaign: {len(result['records'])} record(s), {len(result['failed'])} failed",
        ("record", "governing", "overturned blocks", "smallest margin", "error"),
        [
            (
                Path(row["record"]).name,  # the file's name: a long relative path is truncated
                row.get("governing", "-"),
                ", ".join(row.get("overturned", [])) or "-",
                "-" if row.get("min_margin") is None else f"{row['min_margin']:.3g}",
                row["error"] or (f"skipped: {row['skipped']}" if row.get("skipped") else ""),
            )
            for row in result["summary"]
        ],
    )
    show.print(f"written: {', '.join(str(p) for p in written)}", highlight=False)
    if result["skipped"]:
        skipped = ", ".join(Path(p).name for p in result["skipped"])
        err.print(f"rockassess: note: skipped {len(result['skipped'])} file(s) that hold only vertical "
                  f"components (nothing rocks on them): {skipped}", highlight=False)
    if result["failed"]:
        err.print(f"rockassess: {len(result['failed'])} record(s) could not be assessed (exit 2): "
                  + "; ".join(r["error"] for r in result["records"] if r["error"])[:500], highlight=False)
    elif code == 1:
        met_by = ", ".join(result["fail_on"]["tripped_by"])
        show.print(f"--fail-on {fail_on} met by {met_by}", highlight=False)
    if code:
        raise typer.Exit(code=code)


@app.command()
def fragility(
    records: list[str] = typer.Argument(
        ..., help="Record files: the record set (each horizontal component is one record)."
    ),
    scene: str | None = typer.Option(
        None, "--scene", help="TOML scene: the blocks whose fragility is wanted."
    ),
    as_map: bool = typer.Option(False, "--map", help="Every cell of an h/b x 1/p grid instead of a scene."),
    im: str = typer.Option(
        "pga",
        "--im",
        help="Intensity measure: pga (g), pgv (m/s), pgd (m), sa:T (g, 5 % "
        "damped, T in s), pga-star or pgv-star (Dimitrakopoulos & Paraskeva 2015).",
    ),
    levels: str = typer.Option(
        ..., "--levels", help="IM levels START:STOP:STEP or a list (msa), or scale factors (ida)."
    ),
    method: str = typer.Option(
        "msa",
        "--method",
        help="msa (records scaled to each IM level) or ida (records scaled by the levels as factors).",
    ),
    thresholds: str = typer.Option(
        "0.1,0.5,1.0",
        "--thresholds",
        help="Rocking limit states theta_max/theta_c > x, comma list (overturning is always one).",
    ),
    surrogate: str | None = typer.Option(
        None,
        "--surrogate",
        help="Answer from each record's equivalent pulse through this surrogate (exact on a subsample).",
    ),
    grid_size: Annotated[
        int, typer.Option("--grid-size", min=2, max=100, help="Map cells per axis with --map.")
    ] = 20,
    executor: str = typer.Option("local", "--executor", help="serial, local (process pool) or dask."),
    scheduler: str | None = typer.Option(
        None, "--scheduler", help="Dask scheduler address (default: a LocalCluster)."
    ),
    workers: Annotated[int, typer.Option("--workers", min=1, max=256, help="Processes or Dask workers.")] = 2,
    out: str = typer.Option(
        "rockassess-fragility", "--out", help="Folder for fragility.json, .md, junit.xml, plots."
    ),
    fail_on: str | None = typer.Option(
        None,
        "--fail-on",
        help="Exit 1 when met: p(LIMIT)@LEVEL>X, or LIMIT@LEVEL:X without quoting (overturn@0.4:0.1).",
    ),
    no_plots: bool = typer.Option(False, "--no-plots", help="Write no PNG files."),
    solver: SolverName = "exact",
    units: Units = None,
    sensitivity: Sensitivity = None,
    dt: Dt = None,
    allow_partial: AllowPartial = False,
    allow_offset: AllowOffset = False,
    allow_coarse_dt: AllowCoarseDt = False,
    no_cache: NoCache = False,
    parquet: Parquet = False,
    openquake: str | None = typer.Option(
        None, "--openquake", help="Also write the fitted curves as an OpenQuake fragility model (NRML 0.5), "
        "one function per block, its id the block's taxonomy."),
    as_json: AsJson = False,
):
    """Fragility curves over a record set: P(overturn) and P(theta_max/theta_c > x) against an IM."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from .fragility import analysis as frag
    from .fragility import report as fragility_report

    with _errors(), caches.bypass(no_cache):
        condition = gates.fragility_condition(fail_on)
        if parquet:
            tables.require_parquet()
        check_output(openquake, ".xml", "--openquake writes an NRML (XML) file")
        if openquake and scene:  # an export that cannot be made is refused before any work
            from .assess.scenes import load_scene
            from .fragility.analysis import taxonomy_id
            from .fragility.nrml import check_taxonomies

            check_taxonomies([s.taxonomy or taxonomy_id(s.name) for s in load_scene(scene).blocks])
        reading = ReadOptions(units=units, sensitivity=sensitivity, dt=dt, allow_partial=allow_partial,
                              allow_offset=allow_offset, allow_coarse_dt=allow_coarse_dt)
        announce_compiling(solver)
        recs = reading.read(records)
        columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn())
        with Progress(*columns, console=err, transient=True, disable=as_json) as bar, \
                _write_partial(lambda part: fragility_report.write(
                    {**part, "fail_on": gates.fragility_decide(part, condition)}, out, plots=False)):
            task = bar.add_task("fragility tasks", total=None)
            result = frag.run(
                recs,
                scene=scene,
                grid_size=grid_size if as_map else None,
                im=im,
                levels=parse_range(levels),
                method=method,
                thresholds=_numbers(thresholds),
                surrogate=surrogate,
                solver=solver,
                executor=executor,
                workers=workers,
                scheduler=scheduler,
                progress=lambda total=None: bar.update(task, total=total) if total else bar.advance(task),
            )
        result["fail_on"] = gates.fragility_decide(result, condition)
        model = None
        if openquake:  # built first: an analysis that cannot be exported writes nothing
            from .fragility import nrml
            from .report.writers import plain

            model = nrml.fragility_model(plain(result))
        written = fragility_report.write(result, out, plots=not no_plots, parquet=parquet)
        if model is not None:
            caches.write_atomically(openquake, model.encode())
    if as_json:
        _emit_json(result)
    else:
        rows = [
            (
                block["name"],
                s["name"],
                "-" if s["median"] is None else f"{s['median']:.3g}",
                "-" if s["beta"] is None else f"{s['beta']:.2f}",
                "; ".join(s["flags"]) or "-",
            )
            for block in result["blocks"][:40]
            for s in block["limit_states"]
        ]
        render_table(
            f"fragility: {result['im']} ({result['im_unit']}), {len(result['records'])} record(s), "
            f"{method.upper()}",
            ("block", "limit state", "median", "beta", "flags"),
            rows,
        )
        t = result["tasks"]
        show.print(
            f"tasks: {t['computed']} computed, {t['cached']} from the cache; failed records: "
            f"{len(result['failed'])}",
            highlight=False,
        )
        fo = result["fail_on"]
        if fo:
            by = ", ".join(x["block"] for x in fo["tripped_by"])
            show.print(
                f"--fail-on {fo['condition']}: {'MET' if fo['met'] else 'not met'}"
                + (f" by {by}" if by else ""),
                highlight=False,
            )
        show.print(f"written to {written[0].parent}/ ({', '.join(p.name for p in written)})", highlight=False)
        if openquake:
            show.print(f"OpenQuake fragility model written to {openquake}", highlight=False)
    if result["fail_on"] and result["fail_on"]["met"]:
        raise typer.Exit(code=1)


def _numbers(text: str) -> tuple[float, ...]:
    """A comma list of numbers ('0.1,0.5,1.0'); empty for an empty string."""
    try:
        return tuple(float(x) for x in text.split(",") if x.strip())
    except ValueError:
        raise RockassessError(f"expected a comma list of numbers, got {text!r}") from None


@app.command("schema")
def schema_cmd(
    name: str = typer.Argument(None, help="report, campaign, fit, inspect or simulate (default: list them)."),
):
    """Print a shipped JSON Schema (what each command's JSON output follows), or list them."""
    from .report.writers import SCHEMAS, schema

    with _errors():
        if name is None:
            render_table(
                "rockassess JSON schemas (rockassess schema NAME prints one)",
                ("name", "describes"),
                list(SCHEMAS.items()),
            )
            return
        typer.echo(json.dumps(schema(name), indent=1))


cache_app = typer.Typer(
    add_completion=False,
    rich_markup_mode=None,
    no_args_is_help=True,
    help="Show or clear the cache of fits, similarity tables, exact maps, fragility tasks, rocking spectra "
    "and report figures.",
)
app.add_typer(cache_app, name="cache")


@cache_app.command("info")
def cache_info(as_json: AsJson = False):
    """The cache folder and, per kind, its entries and size."""
    data = caches.info()
    if as_json:
        _emit_json(data)
        return
    show.print(f"cache folder: {data['folder']}", markup=False, highlight=False)
    for kind, row in data["kinds"].items():
        show.print(f"  {kind}: {row['entries']} entries, {row['bytes'] / 1e6:.2f} MB", highlight=False)


@cache_app.command("clear")
def cache_clear(
    kind: str | None = typer.Argument(
        None, help="fits, tables, maps, fragility, spectra or figures (default: all)."),
    as_json: AsJson = False,
):
    """Delete cached entries (all, or one kind); they are recomputed when next needed."""
    with _errors():
        count = caches.clear(kind)
    if as_json:
        _emit_json({"deleted": count, "kind": kind})
        return
    show.print(
        f"deleted {count} cache entr{'y' if count == 1 else 'ies'} from {caches.cache_dir()}",
        markup=False,
        highlight=False,
    )


@plugins_app.command("check")
def plugins_check(
    name: str = typer.Argument(..., help="Installed plugin name."),
    kind: str | None = typer.Option(None, "--kind", help="pulse, solver, surrogate or reader."),
    sample: str | None = typer.Option(None, "--sample", help="A record file, for reader checks."),
    as_json: AsJson = False,
):
    """Run the contract test kit (rockassess.testing) on one installed plugin; exit 1 on a failure."""
    from .testing import check_plugin, find_kind

    with _errors():
        kind = kind or find_kind(name)
        checks = check_plugin(kind, name, **({"sample": sample} if sample and kind == "reader" else {}))
    failed = [c for c in checks if not c.passed]
    if as_json:
        _emit_json(
            {
                "kind": kind,
                "name": name,
                "passed": not failed,
                "checks": [{"name": c.name, "passed": c.passed, "message": c.message} for c in checks],
            }
        )
    else:
        for c in checks:
            show.print(
                f"{'PASS' if c.passed else 'FAIL'}  {kind} {name}: {c.name}"
                + (f" ({c.message})" if c.message else ""),
                markup=False,
                highlight=False,
            )
    if failed:
        raise typer.Exit(code=1)


def _show_warning(message, category, filename, lineno, file=None, line=None):
    """Warnings (a damaged cache entry, an ignored option) as one line on stderr; what a reader
    leaves out (a vertical component) as a note."""
    from .errors import Note

    kind = "note" if issubclass(category, Note) else "warning"
    if kind == "note" and err.quiet:  # --quiet: notes go, warnings stay
        return
    print(f"rockassess: {kind}: {clean(message)}", file=sys.stderr)


def main(argv: list[str] | None = None) -> None:
    """Console-script entry. Exit codes: 0 done, 1 a --fail-on condition met, 2 bad input or
    usage (one line), 3 internal error (a bug or a plugin crash: one line, the traceback in a
    log file; on stderr with --debug or ROCKASSESS_DEBUG=1), 130 interrupted."""
    import os
    import warnings

    argv = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in argv or bool(os.environ.get("ROCKASSESS_DEBUG"))
    quiet = any(a in ("--quiet", "-q") for a in argv)
    # --debug and --quiet are accepted before or after the command: both go before it
    argv = [a for a in argv if a not in ("--debug", "--quiet", "-q")]
    argv = (["--quiet"] if quiet else []) + argv if argv else ["--help"]  # bare rockassess: the help
    warnings.showwarning = _show_warning
    try:
        with signals_raise():  # Ctrl-C 130, SIGTERM 143: workers stopped, what is finished written
            rv = app(args=argv, prog_name="rockassess", standalone_mode=False)
    except typer.TyperException as exc:  # usage errors of the parser
        message = exc.format_message() if hasattr(exc, "format_message") else str(exc)
        print(f"rockassess: error: {clean(message)}", file=sys.stderr)
        sys.exit(getattr(exc, "exit_code", 2) or 2)
    except RockassessError as exc:
        print(f"rockassess: error: {clean(exc)}", file=sys.stderr)
        sys.exit(2)
    except KeyboardInterrupt:
        print("rockassess: interrupted", file=sys.stderr)
        sys.exit(130)
    except Terminated:
        print("rockassess: terminated", file=sys.stderr)
        sys.exit(Terminated.exit_code)
    except (BrokenPipeError, UnicodeEncodeError) as exc:  # stdout closed, or it cannot hold the text
        _output_error(exc)
    except OSError as exc:
        if exc.errno not in (errno.ENOSPC, errno.EDQUOT, errno.EFBIG, errno.EIO):
            sys.exit(_internal_error(exc, debug))
        _output_error(exc)
    except Exception as exc:  # noqa: BLE001 - a bug or a plugin's crash: one line, exit 3
        sys.exit(_internal_error(exc, debug))
    if rv == 130:  # typer turns Ctrl-C inside a command into exit code 130 without a word
        print("rockassess: interrupted", file=sys.stderr)
    sys.exit(rv if isinstance(rv, int) else 0)


def console() -> None:
    """The console script: ``main`` with the garbage collector set for a short-lived process.

    Most of the heap is imported modules (numpy, scipy, numba, matplotlib: a quarter of a
    million objects) that live until the exit. With the default thresholds the collector
    traverses them again and again, and Python's teardown does so once more: half a second of
    a 4.5 s cold evaluate. So a collection starts after 50,000 new objects (not 700), and what
    is alive at the end is frozen out of the teardown's collections. ``main`` itself, as the
    tests call it, leaves the collector alone."""
    import gc

    gc.set_threshold(50_000, 20, 100)
    try:
        main()
    finally:
        gc.freeze()


def _output_error(exc: Exception) -> None:
    """The output could not be written (a full disk, a closed pipe, an encoding that cannot hold
    it): bad circumstances, not a bug: one line, exit 2."""
    why = exc.strerror if isinstance(exc, OSError) and exc.strerror else type(exc).__name__
    with contextlib.suppress(OSError):
        print(f"rockassess: error: cannot write the output ({why})", file=sys.stderr)
    with contextlib.suppress(OSError, ValueError):
        sys.stdout = open(os.devnull, "w")  # nothing more to flush at exit  # noqa: SIM115
    sys.exit(2)


def _internal_error(exc: Exception, debug: bool) -> int:
    """One line naming the failure and where its traceback was written (exit code 3)."""
    import tempfile
    import traceback

    text = "".join(traceback.format_exception(exc))
    if debug:
        print(text, file=sys.stderr, end="")
    try:
        fd, log = tempfile.mkstemp(prefix="rockassess-error-", suffix=".log")
        with open(fd, "w") as fh:
            fh.write(text)
        where = f"the traceback is in {log}"
    except OSError:
        where = "run with --debug for the traceback"
    print(
        f"rockassess: internal error: {type(exc).__name__}: {exc} (a bug or a plugin's crash; {where})",
        file=sys.stderr,
    )
    return 3


if __name__ == "__main__":  # pragma: no cover
    console()
