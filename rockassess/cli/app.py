"""The typer application, its global options, and the two consoles (stdout for results, stderr for
progress, notes and errors)."""

from __future__ import annotations

import os
import sys

import typer

from ..report.terminal import SafeConsole

app = typer.Typer(
    add_completion=True,
    no_args_is_help=True,
    rich_markup_mode=None,
    pretty_exceptions_enable=False,
    pretty_exceptions_show_locals=False,
    context_settings={"help_option_names": ["-h", "--help"]},
    help="Overturning assessment of free-standing rigid blocks under near-fault motion. "
    "Exit codes: 0 done, 1 a --fail-on condition met, 2 bad input or usage, "
    "3 internal error (traceback in a log file; --debug prints it), 130 interrupted "
    "(Ctrl-C), 143 terminated (SIGTERM); campaign and fragility then write what they "
    "finished.",
)


def _version(value: bool):
    if value:
        from .._version import __version__

        typer.echo(f"rockassess {__version__}")
        raise typer.Exit()


@app.callback()
def _main_options(
    version: bool = typer.Option(
        False, "--version", callback=_version, is_eager=True, help="Print the version and exit."
    ),
    quiet: bool = typer.Option(
        False,
        "--quiet",
        "-q",
        help="No tables, progress or "
        "messages (errors still print; --json output too); before "
        "or after the command.",
    ),
    debug: bool = typer.Option(
        False,
        "--debug",
        help="Print the traceback of an internal error (exit 3) on stderr; before or after the command.",
    ),
):
    """Overturning assessment of free-standing rigid blocks under near-fault motion."""
    err.quiet = show.quiet = quiet


plugins_app = typer.Typer(
    add_completion=False,
    rich_markup_mode=None,
    invoke_without_command=True,
    help="List installed plugins (pulses, solvers, surrogates, readers).",
)
app.add_typer(plugins_app, name="plugins")


def _open_or_null(stream, mode: str):
    """A standard stream, or the null device where it was closed (``rockassess ... >&-``): the
    command still runs and writes its files, quietly, never a traceback."""
    return stream if stream is not None else open(os.devnull, mode)  # noqa: SIM115


sys.stdin = _open_or_null(sys.stdin, "r")
sys.stdout = _open_or_null(sys.stdout, "w")
sys.stderr = _open_or_null(sys.stderr, "w")

#: Human output (tables, summaries, results) goes to stdout, as git, pytest and ruff do; progress,
#: notes, warnings and errors to stderr. Both print text as text (``terminal.SafeConsole``).
show = SafeConsole(width=None if sys.stdout.isatty() else 120)
err = SafeConsole(stderr=True, width=None if sys.stderr.isatty() else 120)
