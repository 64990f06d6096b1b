"""The public plugin API (the house issue, item 1): plugins import rockassess.plugin and nothing
else of the core, and every name it promises resolves."""

import ast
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
        found += [n for n in names
                  if (n == "rockassess" or n.startswith("rockassess.")) and n != "rockassess.plugin"]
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
