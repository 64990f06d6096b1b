"""What the commands share: error and progress handling, option types, parsing, ReadOptions, the
one table renderer and JSON emitter, output-file checks."""

from __future__ import annotations

import contextlib
import dataclasses
import os
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from ..constants import SCHEMA_VERSION
from ..errors import RockassessError
from ..model.block import Block
from ..report.terminal import clean
from ..run.interrupts import Terminated
from .app import err, show


@contextlib.contextmanager
def user_errors(junit_in: str | None = None):
    """Library errors become one line on stderr and exit code 2, never a traceback; with
    ``junit_in`` (a report folder) a junit.xml with that one error case is written there, and
    after an internal error too (which then goes on to ``main``: exit 3)."""
    try:
        yield
    except RockassessError as exc:
        print(f"rockassess: error: {clean(exc)}", file=sys.stderr)  # printed even with --quiet
        from ..report.folders import FolderNotWritten

        if junit_in is not None and not isinstance(exc, FolderNotWritten):  # a full disk keeps the old one
            from ..report.writers import write_error

            write_error(junit_in, str(exc))
        raise typer.Exit(code=2) from None
    except (typer.Exit, typer.Abort, typer.BadParameter):
        raise
    except Exception as exc:  # a bug or a plugin's crash: no stale report beside a junit error case
        if junit_in is not None:
            from ..report.writers import write_error

            write_error(junit_in, f"internal error: {type(exc).__name__}: {exc}")
        raise


@contextlib.contextmanager
def progress_line(description: str):
    """A spinner with the elapsed time on stderr while a long step runs (on a terminal, --json
    included; --quiet silences it). Yields a function that updates the description."""
    from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

    from ..run.progress import reporting

    with Progress(
        SpinnerColumn(),
        TextColumn("{task.description}"),
        TimeElapsedColumn(),
        console=err,
        transient=True,
        disable=not err.is_terminal,
    ) as bar:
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
def write_partial(write):
    """A run stopped by a signal (Ctrl-C, SIGTERM) writes what it finished (the exception's
    ``partial``, marked so) with ``write`` and says so, then stops with 130 or 143."""

    try:
        yield
    except (KeyboardInterrupt, Terminated) as exc:
        part = getattr(exc, "partial", None)
        how = "SIGTERM" if isinstance(exc, Terminated) else "Ctrl-C"
        if part is None:
            print(
                f"rockassess: stopped by {how} before anything was finished; nothing written", file=sys.stderr
            )
            raise
        written = write(part)
        done = part["partial"]
        print(
            f"rockassess: stopped by {how}: {done['finished']} of {done['of']} record(s) finished, "
            f"written (marked partial) to {clean(written[0].parent)}/",
            file=sys.stderr,
        )
        raise


def emit_json(payload: dict, versioned: bool = True) -> None:
    """The one JSON printer: strict JSON on stdout; a number that is not finite becomes null,
    with its JSON pointer and the reason under ``non_finite``."""
    from ..report.writers import dumps, plain

    nulls: dict = {}
    data = plain({"schema_version": SCHEMA_VERSION, **payload} if versioned else payload, nulls)
    if nulls:
        data["non_finite"] = nulls
    typer.echo(dumps(data, indent=2))


def announce_compiling(*solvers: str) -> None:
    """Say, before the work, that a solver will compile on this first run (else it looks hung),
    with the time it took on this kind of machine, and compile it then, on every core the solver
    can use (``Solver.compile``), with a spinner and the time it took. One compiled kernel
    serves every option (a vertical, friction, orientations)."""
    import time

    from ..dynamics.simulate import get_solver, simulate
    from ..model.block import Block
    from ..model.pulses import pulse

    for name in dict.fromkeys(solvers):
        solver = get_solver(name)
        if not getattr(solver, "compiled", lambda: True)():
            estimate = getattr(solver, "compile_estimate_s", None)
            about = f"about {estimate:.0f} s on 2 cores" if estimate else "it may take a while"
            err.print(
                f"compiling the {solver.name} solver (first run only; {about})...",
                highlight=False,
            )
            t0 = time.perf_counter()
            try:
                with progress_line(f"compiling the {solver.name} solver"):
                    getattr(solver, "compile", lambda: None)()
                    simulate(
                        Block(0.5, 2.0), pulse("ricker", 1.0, 1.0), solver
                    )  # loads it (compiles what is left)
            except Exception:  # noqa: BLE001 - the real work reports what is wrong, in its own words
                continue
            err.print(
                f"compiled in {time.perf_counter() - t0:.0f} s (kept in numba's cache for later runs)",
                highlight=False,
            )


def render_table(title: str, columns, rows) -> None:
    """The one table renderer of every command (rich, on the message console)."""
    from rich.table import Table

    table = Table(title=clean(title))
    for col in columns:
        table.add_column(clean(col))
    for row in rows:
        table.add_row(*(clean(cell) for cell in row))
    show.print(table)


def finite_or_none(x):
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


def parse_building(spec: str | None):
    """--building: the model first, then key=value pairs ('shear,storeys=5,period_s=0.6,damping=0.05';
    'period' for period_s), or a TOML file whose [building] table says them; None: none."""
    if spec is None:
        return None
    from ..building import Building

    path = Path(spec)
    if spec.endswith(".toml"):
        import tomllib

        from ..files import read_text

        try:
            table = tomllib.loads(read_text(path, "building")).get("building")
        except tomllib.TOMLDecodeError as exc:
            raise RockassessError(f"{spec}: not valid TOML ({exc})") from None
        if not isinstance(table, dict):
            raise RockassessError(f"{spec}: no [building] table")
        return Building.of(table, where=f"{spec}: [building]")
    table: dict = {}
    for i, item in enumerate(x.strip() for x in spec.split(",")):
        key, sep, value = item.partition("=")
        if not sep and i == 0:
            key, value = "model", key
        elif not sep:
            raise RockassessError(
                f"--building: {item!r} is not key=value (e.g. shear,storeys=5,period_s=0.6)"
            )
        table["period_s" if key.strip() == "period" else key.strip()] = value.strip()
    return Building.of(table, where="--building")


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
    typer.Option(
        "--vertical",
        help="A constant vertical ground acceleration (g, upwards positive: "
        "it adds to gravity), carried in Eq. (2); -1 < value.",
    ),
]
AllowPartial = Annotated[
    bool,
    typer.Option(
        "--allow-partial",
        help="Assess a record that lacks samples or "
        "channels its file or metadata promise (the report says what is missing).",
    ),
]
AllowOffset = Annotated[
    bool,
    typer.Option(
        "--allow-offset",
        help="Assess a component whose velocity drifts (a DC offset or trend: the offset rule) "
        "as it is, rather than refuse it; --process demean,baseline corrects it instead.",
    ),
]
#: --allow-offset of the commands that take no --process (campaign, fragility): its help names none.
AllowOffsetUnprocessed = Annotated[
    bool,
    typer.Option(
        "--allow-offset",
        help="Assess a component whose velocity drifts (a DC offset or trend: the offset rule) "
        "as it is, rather than refuse it; correct the records first to assess them corrected.",
    ),
]
AllowCoarseDt = Annotated[
    bool,
    typer.Option(
        "--allow-coarse-dt", help="Assess a record sampled more coarsely than 0.05 s (refused by default)."
    ),
]
Parquet = Annotated[
    bool, typer.Option("--parquet", help="Write each CSV table as Parquet too (needs pyarrow).")
]
NoCache = Annotated[
    bool, typer.Option("--no-cache", help="Read and write no cache (fits, tables, maps, spectra, figures).")
]
BuildingSpec = Annotated[
    str | None,
    typer.Option(
        "--building",
        help="Stand the blocks in a building: 'shear,storeys=5,period_s=0.6,damping=0.05' or "
        "'flexural-shear,storeys=20,period_s=2,alpha0=5' (or a TOML file's [building]); it replaces "
        "a scene's [building].",
    ),
]
FloorNumber = Annotated[
    int | None, typer.Option("--floor", min=0, help="The building's floor (0 = ground .. storeys = roof).")
]
HeightRatio = Annotated[
    float | None, typer.Option("--height-ratio", help="Or the height ratio z/H in the building (0-1).")
]
Process = Annotated[
    str | None,
    typer.Option(
        "--process",
        help="Processing steps: demean,detrend,baseline,"
        "bandpass=LO:HI,trim=START:END (Arias fractions). Default: none.",
    ),
]


@dataclass(frozen=True, kw_only=True)
class ReadOptions:
    """How the records named on a command line are read and processed (one object for every
    command that reads records), built by keyword from the options declared once above
    (``Component``, ``Units``, ``Inventory``, ...), as pip's cmdoptions are."""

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
        from ..io.checks import assessable
        from ..io.processing import parse_steps, process
        from ..io.reading import read_record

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
        from ..io.records import group_motions

        return group_motions(dataclasses.replace(self, vertical=True).read(paths))


def band_label(band: dict) -> str:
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
