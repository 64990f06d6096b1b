"""The public plugin API: plugins import rockassess.plugin and nothing
else of the core, and every name it promises resolves."""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

import rockassess as ra
from rockassess import plugin

REPO = Path(ra.__file__).resolve().parents[1]
PLUGIN_FILES = sorted((REPO / "plugins").rglob("*.py"))


def _core_imports(path: Path) -> list[str]:
    """The rockassess modules a file imports, other than rockassess.plugin."""
    found = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module]
        elif isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        else:
            continue
        found += [
            n
            for n in names
            if (n == "rockassess" or n.startswith("rockassess.")) and n != "rockassess.plugin"
        ]
    return found


@pytest.mark.parametrize("path", PLUGIN_FILES, ids=[str(p.relative_to(REPO)) for p in PLUGIN_FILES])
def test_plugins_import_only_the_plugin_api(path):
    assert _core_imports(path) == [], f"{path.relative_to(REPO)} imports the core beyond rockassess.plugin"


def test_every_promised_name_resolves():
    for name in plugin.__all__:
        assert getattr(plugin, name) is not None, name
    assert plugin.API_VERSION == ra.API_VERSION and plugin.Pulse is ra.Pulse
    with pytest.raises(AttributeError):
        plugin.simulate_internals  # noqa: B018 - not promised


def test_the_public_api_type_checks(tmp_path):
    """A type checker on the public API in CI. mypy checks the plugin
    API's modules (pyproject's [tool.mypy] files, which must name every module a name of
    ``rockassess.plugin`` comes from) and the typed path from stage to file (assess/, model/,
    report/, fragility/), and finds no error."""
    import tomllib

    files = set(tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["mypy"]["files"])
    needed = {f"rockassess/{module.replace('.', '/')}.py" for module, _ in plugin._NAMES.values()}
    missing = [f for f in needed if f not in files and not any(f.startswith(d + "/") for d in files)]
    assert not missing, sorted(missing)  # each named, or inside a folder that is named
    assert {"rockassess/assess", "rockassess/report", "rockassess/fragility"} <= files  # the typed path
    done = subprocess.run(
        [sys.executable, "-m", "mypy", "--cache-dir", str(tmp_path / "mypy")],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-2000:]
    assert "Success: no issues found" in done.stdout
