"""plugins, schema and cache."""

from __future__ import annotations

import json

import typer

from .. import cache as caches
from .. import registry
from .app import app, plugins_app, show
from .common import AsJson, emit_json, render_table, user_errors


@plugins_app.callback()
def plugins(ctx: typer.Context, as_json: AsJson = False):
    """List installed plugins, with load errors reported instead of raised."""
    if ctx.invoked_subcommand is not None:
        return
    rows = registry.report()
    if as_json:
        emit_json({"plugins": rows})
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


@app.command("schema")
def schema_cmd(
    name: str = typer.Argument(None, help="report, campaign, fit, inspect or simulate (default: list them)."),
):
    """Print a shipped JSON Schema (what each command's JSON output follows), or list them."""
    from ..report.writers import SCHEMAS, schema

    with user_errors():
        if name is None:
            render_table(
                "rockassess JSON schemas (rockassess schema NAME prints one)",
                ("name", "describes"),
                [(name, entry[3]) for name, entry in SCHEMAS.items()],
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


def _kernels() -> dict:
    """Each installed solver that compiles: whether its kernel is compiled (in numba's cache)
    and about how long compiling it takes."""
    from ..dynamics.simulate import get_solver

    out = {}
    for name in registry.usable("solver"):
        solver = get_solver(name)
        if getattr(solver, "compile_estimate_s", None):
            out[name] = {"compiled": bool(solver.compiled()), "compile_estimate_s": solver.compile_estimate_s}
    return out


@cache_app.command("info")
def cache_info(as_json: AsJson = False):
    """The cache folder and, per kind, its entries and size; the solvers' compiled kernels."""
    data = {**caches.info(), "kernels": _kernels()}
    if as_json:
        emit_json(data)
        return
    show.print(f"cache folder: {data['folder']}", markup=False, highlight=False)
    for kind, row in data["kinds"].items():
        show.print(f"  {kind}: {row['entries']} entries, {row['bytes'] / 1e6:.2f} MB", highlight=False)
    for name, row in data["kernels"].items():
        state = "compiled" if row["compiled"] else f"not compiled (about {row['compile_estimate_s']:.0f} s)"
        show.print(f"  kernel of the {name} solver: {state}", highlight=False)


@app.command("compile")
def compile_kernels(
    solvers: list[str] | None = typer.Argument(None, help="Solvers to compile (default: exact)."),
    every: bool = typer.Option(False, "--all", help="Every installed solver that compiles."),
):
    """Compile the solvers' kernels ahead of time (for CI images and shared installs): the first
    evaluate then starts at once. Each compile is announced with its time."""
    from .common import announce_compiling

    with user_errors():
        names = list(_kernels()) if every else (solvers or ["exact"])
        announce_compiling(*names)
        kernels = _kernels()
    for name in names:
        state = "compiled" if kernels.get(name, {"compiled": True})["compiled"] else "not compiled"
        show.print(f"{name}: {state}", highlight=False)


@cache_app.command("clear")
def cache_clear(
    kind: str | None = typer.Argument(
        None, help="fits, tables, maps, fragility, spectra or figures (default: all)."
    ),
    as_json: AsJson = False,
):
    """Delete cached entries (all, or one kind); they are recomputed when next needed."""
    with user_errors():
        count = caches.clear(kind)
    if as_json:
        emit_json({"deleted": count, "kind": kind})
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
    from ..testing import check_plugin, find_kind

    with user_errors():
        kind = kind or find_kind(name)
        if kind == "solver":  # its verdicts are compared with exact's
            from .common import announce_compiling

            announce_compiling("exact", name)
        checks = check_plugin(kind, name, **({"sample": sample} if sample and kind == "reader" else {}))
    failed = [c for c in checks if not c.passed]
    if as_json:
        emit_json(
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
