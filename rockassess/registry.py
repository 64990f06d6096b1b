"""Plugin discovery through entry points.

Each plugin kind has an entry-point group. Names are listed from a cached scan
of the installed distributions; a plugin's code is imported on first use and
cached. A plugin that fails to load is recorded (name, package, error) and does
not break the others. The core imports no concrete plugin.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from importlib import metadata

from .constants import API_VERSION
from .errors import PluginLoadError, PluginNotFoundError

GROUPS = {
    "pulse": "rockassess.pulses",
    "solver": "rockassess.solvers",
    "surrogate": "rockassess.surrogates",
    "reader": "rockassess.readers",
}


@dataclass(frozen=True)
class PluginInfo:
    """What the entry-point scan knows of one plugin, before importing it."""

    kind: str
    name: str
    value: str
    package: str
    version: str


@functools.cache
def _scan(kind: str) -> dict[str, PluginInfo]:
    group = _group(kind)
    found: dict[str, PluginInfo] = {}
    for ep in metadata.entry_points(group=group):
        dist = getattr(ep, "dist", None)
        package = dist.metadata["Name"] if dist is not None else "?"
        version = dist.version if dist is not None else "?"
        # First registration wins so that a duplicate cannot shadow a built-in silently.
        found.setdefault(ep.name, PluginInfo(kind, ep.name, ep.value, package, version))
    return dict(sorted(found.items()))


def _group(kind: str) -> str:
    try:
        return GROUPS[kind]
    except KeyError:
        raise PluginNotFoundError(
            f"unknown plugin kind {kind!r}; kinds are {', '.join(GROUPS)}"
        ) from None


def names(kind: str) -> list[str]:
    """Names of the installed plugins of one kind, without importing them."""
    return list(_scan(kind))


def info(kind: str, name: str) -> PluginInfo:
    """Entry-point information of one plugin; raises PluginNotFoundError listing the installed ones."""
    plugins = _scan(kind)
    if name not in plugins:
        known = ", ".join(plugins) or "none"
        raise PluginNotFoundError(f"no {kind} plugin named {name!r}; installed: {known}")
    return plugins[name]


@functools.cache
def load(kind: str, name: str):
    """Import and return the plugin object (a class or instance) behind an entry point."""
    pinfo = info(kind, name)
    ep = metadata.EntryPoint(name=pinfo.name, value=pinfo.value, group=_group(kind))
    try:
        obj = ep.load()
    except Exception as exc:  # any import-time failure is the plugin's, reported with its origin
        raise PluginLoadError(
            f"{kind} plugin {name!r} from package {pinfo.package} (entry point "
            f"{pinfo.value!r} in group {_group(kind)}) failed to load: "
            f"{type(exc).__name__}: {exc}"
        ) from exc
    api = getattr(obj, "api_version", None)
    if api != API_VERSION:
        raise PluginLoadError(
            f"{kind} plugin {name!r} from package {pinfo.package} declares api_version "
            f"{api!r}; this rockassess speaks api_version {API_VERSION}"
        )
    return obj


def instance(kind: str, obj):
    """A plugin object from a registered name, a class (instantiated) or an instance."""
    if isinstance(obj, str):
        obj = load(kind, obj)
    return obj() if isinstance(obj, type) else obj


def fingerprint(kind: str, name: str) -> tuple:
    """(package, version, entry point) of a plugin: what cache keys hold, so that upgrading a
    plugin invalidates the results it produced."""
    try:
        pinfo = info(kind, name)
    except PluginNotFoundError:
        return (kind, name, None)
    return (kind, name, pinfo.package, pinfo.version, pinfo.value)


def report(kind: str | None = None) -> list[dict]:
    """One row per installed plugin: kind, name, package, version, api_version, status, error."""
    rows = []
    for k in [kind] if kind else list(GROUPS):
        for pinfo in _scan(k).values():
            row = {"kind": k, "name": pinfo.name, "package": pinfo.package,
                   "version": pinfo.version, "entry_point": pinfo.value}
            try:
                obj = load(k, pinfo.name)
            except PluginLoadError as exc:
                row.update(api_version=None, status="error", error=str(exc), summary="")
            else:
                doc = (obj.__doc__ or "").strip().splitlines()
                row.update(api_version=obj.api_version, status="ok", error=None,
                           summary=doc[0] if doc else "")
            rows.append(row)
    return rows


def refresh() -> None:
    """Forget the cached scan and loaded plugins (after installing a plugin at run time)."""
    _scan.cache_clear()
    load.cache_clear()
