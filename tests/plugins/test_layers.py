"""The core's layers: subpackages by concern, stacked; no module
imports one of a layer above it, and no import circle, counting every import of a module,
those inside its functions too (read from the source, so the test imports nothing)."""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2] / "rockassess"
#: Bottom to top. The top-level modules are the base; the facades (the package's own names,
#: the plugin API and its contract kit) may import any layer and only the CLI (``cli/``) imports them.
LAYERS = (
    "base",
    "run",
    "model",
    "io",
    "building",
    "surrogate",
    "dynamics",
    "equivalent",
    "training",
    "assess",
    "report",
    "fragility",
    "risk",
    "cli",
)
FACADES = {"__init__", "plugin", "testing"}


def _name(path: Path) -> str:
    """'report.html' for rockassess/report/html.py, 'cache' for rockassess/cache.py."""
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" and len(parts) > 1 else parts)


def _layer(module: str) -> str:
    head = module.split(".")[0]
    if head in LAYERS:
        return head
    return "cli" if head == "cli" else "base"


def _imports(path: Path, modules: set[str]) -> set[str]:
    """The rockassess modules a file imports, anywhere in it."""
    package = _name(path).split(".")[:-1] if path.name != "__init__.py" else _name(path).split(".")
    if path.parent == ROOT:
        package = []
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - (node.level - 1)] if node.level > 1 else package
                stem = [*base, *(node.module.split(".") if node.module else [])]
            elif node.module and node.module.split(".")[0] == "rockassess":
                stem = node.module.split(".")[1:]
            else:
                continue
            for alias in node.names:  # 'from .report import html' names a module
                candidate = ".".join([*stem, alias.name])
                found.add(candidate if candidate in modules else ".".join(stem))
        elif isinstance(node, ast.Import):
            found |= {a.name.split(".", 1)[1] for a in node.names if a.name.startswith("rockassess.")}
    return {m for m in found if m in modules}


def _graph() -> dict[str, set[str]]:
    files = {_name(p): p for p in ROOT.rglob("*.py")}
    modules = set(files)
    return {name: _imports(path, modules) - {name} for name, path in files.items()}


def test_every_module_belongs_to_a_layer_and_no_import_runs_up():
    graph = _graph()
    assert len(graph) > 40 and "report.html" in graph and "assess.pipeline" in graph
    upward = []
    for module, imported in graph.items():
        if module in FACADES:
            continue
        for other in imported:
            if other in FACADES:
                if _layer(module) != "cli":
                    upward.append(f"{module} -> {other} (a facade)")
            elif LAYERS.index(_layer(other)) > LAYERS.index(_layer(module)):
                upward.append(f"{module} ({_layer(module)}) -> {other} ({_layer(other)})")
    assert upward == [], upward


def test_there_is_no_import_circle():
    graph = _graph()
    index, low, stack, on_stack, circles = {}, {}, [], set(), []

    def visit(v):  # Tarjan's strongly connected components
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                circles.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    assert circles == [], circles


def test_no_module_is_over_600_lines_outside_the_numba_kernels():
    """The bound: a module a newcomer reads whole; the numba kernels beside their
    plugins (plugins/solvers/_*_kernel.py) are exempt, being one algorithm each."""
    plugins = ROOT.parent / "plugins"
    long = [
        f"{p.relative_to(ROOT.parent)}: {n} lines"
        for p in [*ROOT.rglob("*.py"), *plugins.rglob("*.py")]
        if not p.name.endswith("_kernel.py") and "build" not in p.parts
        for n in [len(p.read_text().splitlines())]
        if n > 600
    ]
    assert long == [], long


def test_the_report_layer_draws_and_writes_and_computes_nothing():
    """report/ is presentation: it imports the base, run and model layers and itself, never a
    computing layer (io, surrogate, dynamics, equivalent, training, assess): what a figure or a
    table shows is computed before it reaches the writers."""
    graph = _graph()
    allowed = {"base", "run", "model", "report"}
    found = sorted(
        f"{module} -> {other}"
        for module, imported in graph.items()
        if _layer(module) == "report"
        for other in imported
        if other not in FACADES and _layer(other) not in allowed
    )
    assert found == [], found
