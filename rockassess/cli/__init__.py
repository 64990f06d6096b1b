"""The `rockassess` command line: parses options, calls the library, prints.

Human output (tables, summaries, results) goes to stdout, and with ``--json`` the JSON alone
does; progress, notes, warnings and errors go to stderr. Text from files and users is printed
as text (``report.terminal``). Exit codes: 0 done, 1 a --fail-on condition met, 2 bad input or
usage. One module per command group; ``app`` holds the typer application.
"""

from __future__ import annotations

import contextlib
import errno
import importlib
import os
import sys

import typer

from ..errors import RockassessError
from ..report.terminal import clean
from ..run.interrupts import Terminated, signals_raise
from .app import app, err

#: The command groups, in the order the help lists them: each module registers its commands.
COMMAND_GROUPS = ("blocks", "records", "floors", "models", "evaluate", "fragility", "risk", "admin")
for _group in COMMAND_GROUPS:
    importlib.import_module(f".{_group}", __name__)


def _show_warning(message, category, filename, lineno, file=None, line=None):
    """Warnings (a damaged cache entry, an ignored option) as one line on stderr; what a reader
    leaves out (a vertical component) as a note."""
    from ..errors import Note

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
    if quiet:  # pool workers, which print their own notes, see it too (unset again after)
        os.environ["ROCKASSESS_QUIET"] = "1"
    warnings.showwarning = _show_warning
    try:
        _run(argv, debug)
    finally:
        if quiet:
            os.environ.pop("ROCKASSESS_QUIET", None)


def _run(argv: list[str], debug: bool) -> None:
    """The command, its failures turned into one line and an exit code (see ``main``)."""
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
