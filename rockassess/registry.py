"""Plugin discovery through entry points.

Each plugin kind has an entry-point group. Names are listed from a cached scan
of the installed distributions; a plugin's code is imported on first use and
cached. A plugin that fails to load is recorded (name, package, error) and does
not break the others: commands that enumerate plugins (``usable``) skip it with
one warning. A name registered by two distributions is never given to either
silently: the plain name is an error naming both, and ``package:name`` picks one.
The core imports no concrete plugin.
"""

from __future__ import annotations

import functools
import sys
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


class PluginWarning(UserWarning):
    """A plugin that cannot be used (broken, or its name claimed twice) was skipped."""


@functools.cache
def _providers(kind: str) -> dict[str, list[PluginInfo]]:
    """Every provider of every name, in the order the distributions list them."""
    group = _group(kind)
    found: dict[str, list[PluginInfo]] = {}
    for ep in metadata.entry_points(group=group):
        dist = getattr(ep, "dist", None)
        package = dist.metadata["Name"] if dist is not None else "?"
        version = dist.version if dist is not None else "?"
        pinfo = PluginInfo(kind, ep.name, ep.value, package, version)
        if pinfo not in found.setdefault(ep.name, []):
            found[ep.name].append(pinfo)
    return dict(sorted(found.items()))


@functools.cache
def _scan(kind: str) -> dict[str, PluginInfo]:
    """Name -> its (first) provider; ``_providers`` has every one."""
    return {name: providers[0] for name, providers in _providers(kind).items()}


def _group(kind: str) -> str:
    try:
        return GROUPS[kind]
    except KeyError:
        raise PluginNotFoundError(f"unknown plugin kind {kind!r}; kinds are {', '.join(GROUPS)}") from None


def names(kind: str) -> list[str]:
    """Names of the installed plugins of one kind, without importing them."""
    return list(_scan(kind))


def info(kind: str, name: str) -> PluginInfo:
    """Entry-point information of one plugin, by name or as ``package:name``; raises
    PluginNotFoundError listing the installed ones, and PluginLoadError for a name that two
    distributions claim (naming both: pick one as package:name)."""
    plugins = _scan(kind)
    package, sep, plain = name.rpartition(":")
    key = plain if sep else name
    if key not in plugins:
        known = ", ".join(plugins) or "none"
        raise PluginNotFoundError(f"no {kind} plugin named {key!r}; installed: {known}")
    providers = _providers(kind).get(key, [plugins[key]])
    if sep:
        chosen = [p for p in providers if p.package.lower() == package.lower()]
        if not chosen:
            have = ", ".join(f"{p.package}:{key}" for p in providers)
            raise PluginNotFoundError(f"no {kind} plugin {key!r} from package {package!r}; installed: {have}")
        return chosen[0]
    if len({p.package for p in providers}) > 1:  # never a silent winner
        both = " and ".join(f"{p.package} {p.version} ({p.value})" for p in providers)
        picks = " or ".join(f"{p.package}:{key}" for p in providers)
        raise PluginLoadError(
            f"{kind} plugin name {key!r} is registered by {both}; no silent winner: name one as {picks}"
        )
    return plugins[key]


def usable(kind: str) -> list[str]:
    """The names of one kind that load, for commands that enumerate plugins (fit over every
    pulse, reading by content); each skipped plugin is named once in a PluginWarning. A name
    that two packages claim is listed once per package, as ``package:name``."""
    import warnings

    out = []
    for plain in names(kind):
        providers = _providers(kind)[plain]
        claimed = len({p.package for p in providers}) > 1  # each provider by its package:name
        for name in [f"{p.package}:{plain}" for p in providers] if claimed else [plain]:
            try:
                load(kind, name)
            except PluginLoadError as exc:
                if (kind, name) not in _warned:
                    _warned.add((kind, name))
                    warnings.warn(f"skipped: {exc}", PluginWarning, stacklevel=2)
                continue
            out.append(name)
    return out


_warned: set = set()


@functools.cache
def load(kind: str, name: str):
    """Import and return the plugin object (a class or instance) behind an entry point."""
    pinfo = info(kind, name)
    name = pinfo.name
    ep = metadata.EntryPoint(name=pinfo.name, value=pinfo.value, group=_group(kind))
    try:
        obj = _load_bounded(ep, f"{kind} plugin {name!r} from package {pinfo.package}")
    except PluginLoadError:
        raise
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


#: How long a plugin's import may take (s) before it is given up as hung; the environment
#: variable ROCKASSESS_PLUGIN_TIMEOUT_S sets another.
IMPORT_TIMEOUT_S = 60.0
_hung: dict[str, str] = {}


def _load_bounded(ep, who: str):
    """``ep.load()`` in a helper thread, waited for at most IMPORT_TIMEOUT_S: a plugin whose import
    hangs is named in a PluginLoadError instead of hanging every command that enumerates plugins.
    The hung import is left behind (a daemon thread) and never waited for again."""
    import os
    import threading

    if ep.value in _hung:
        raise PluginLoadError(_hung[ep.value])
    if ep.module in sys.modules:  # imported already: nothing can hang
        return ep.load()
    timeout_s = float(os.environ.get("ROCKASSESS_PLUGIN_TIMEOUT_S", IMPORT_TIMEOUT_S))
    done: dict = {}

    def run():
        try:
            done["obj"] = ep.load()
        except BaseException as exc:  # noqa: BLE001 - handed to the caller's thread
            done["exc"] = exc

    worker = threading.Thread(target=run, name=f"rockassess-import-{ep.name}", daemon=True)
    worker.start()
    worker.join(timeout_s)
    if worker.is_alive():
        _hung[ep.value] = (
            f"{who} (entry point {ep.value!r}) did not finish importing in {timeout_s:g} s: "
            "it hangs; skipped (ROCKASSESS_PLUGIN_TIMEOUT_S sets the limit)"
        )
        raise PluginLoadError(_hung[ep.value])
    if "exc" in done:
        raise done["exc"]
    return done["obj"]


def instance(kind: str, obj):
    """A plugin object from a registered name, a class (instantiated) or an instance."""
    if isinstance(obj, str):
        obj = load(kind, obj)
    return obj() if isinstance(obj, type) else obj


def fingerprint(kind: str, name: str) -> tuple:
    """(package, version, entry point) of a plugin: what cache keys hold, so that upgrading a
    plugin invalidates the results it produced (every provider of a name claimed twice)."""
    try:
        pinfo = info(kind, name)
    except PluginNotFoundError:
        return (kind, name, None)
    except PluginLoadError:
        providers = _providers(kind)[name.rpartition(":")[2]]
        return (kind, name, *[(p.package, p.version, p.value) for p in providers])
    return (kind, name, pinfo.package, pinfo.version, pinfo.value)


def report(kind: str | None = None) -> list[dict]:
    """One row per installed plugin and provider: kind, name, package, version, api_version,
    status ('ok', 'error', or 'collision' where two packages claim the name), error."""
    rows = []
    for k in [kind] if kind else list(GROUPS):
        for name, first in _scan(k).items():
            providers = _providers(k).get(name, [first])
            collision = len({p.package for p in providers}) > 1
            for pinfo in providers:
                row = {
                    "kind": k,
                    "name": name,
                    "package": pinfo.package,
                    "version": pinfo.version,
                    "entry_point": pinfo.value,
                }
                try:
                    obj = load(k, f"{pinfo.package}:{name}" if collision else name)
                except PluginLoadError as exc:
                    row.update(api_version=None, status="error", error=str(exc), summary="")
                else:
                    doc = (obj.__doc__ or "").strip().splitlines()
                    row.update(
                        api_version=obj.api_version, status="ok", error=None, summary=doc[0] if doc else ""
                    )
                if collision:
                    others = ", ".join(p.package for p in providers if p is not pinfo)
                    row.update(
                        status="collision",
                        error=f"the name is also registered by {others}; use {pinfo.package}:{name}",
                    )
                rows.append(row)
    return rows


def refresh() -> None:
    """Forget the cached scan and loaded plugins (after installing a plugin at run time)."""
    _providers.cache_clear()
    _scan.cache_clear()
    load.cache_clear()
    _warned.clear()
