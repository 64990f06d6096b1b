"""The --fail-on gates, parsed and judged in one place.

- evaluate: ``overturn`` (a scene block overturns), ``probability>X``, ``map-share>X`` and
  ``fast-error>X`` (EVALUATE_HELP); campaign takes ``overturn`` with evaluate's meaning, under
  any of its records.
- fragility: ``p(LIMIT)@LEVEL>X``, some block's fitted probability of a limit state at an IM
  level (FRAGILITY_HELP).

Every parser refuses a bad condition in one line, before any work is done; every judge says
what tripped it (the blocks, maps or records), for the reports, junit.xml and the terminal.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ..errors import RockassessError

#: The --fail-on conditions; X may follow '>' or ':' (the latter needs no shell quoting).
EVALUATE_HELP = (
    "overturn (a scene block overturns), probability>X (a scene block's surrogate "
    "probability exceeds X), map-share>X (more than the share X of a map's cells "
    "overturn), fast-error>X (a fast map's spot check estimates more than the share X of "
    "its cells wrong); write > as : to avoid shell quoting (map-share:0.2)"
)


def evaluate_condition(text: str | None, scene=True):
    """Parse --fail-on (see EVALUATE_HELP); returns (label, predicate on the report) or None.

    'overturn' and 'probability>X' judge a scene's blocks, the real objects; on a map alone
    a hypothetical cell always overturns somewhere, so maps take an explicit share.
    """
    if text is None:
        return None
    t = text.strip().replace(" ", "").replace(":", ">")
    name, _, value = t.partition(">")
    if name in ("overturn", "probability") and not scene:
        raise RockassessError(
            f"--fail-on {text!r} judges scene blocks: give --scene FILE, or for a "
            f"map alone use map-share>X (e.g. map-share:0.2)"
        )
    if t == "overturn":
        return ("overturn", lambda rep: bool(rep["summary"]["any_overturned"]))
    if name in ("probability", "map-share", "fast-error") and value:
        try:
            x = float(value)
        except ValueError:
            x = float("nan")
        if not (0 <= x <= 1):
            raise RockassessError(f"--fail-on {name}>X needs X in [0, 1], got {text!r}")
        key = {
            "probability": "max_surrogate_probability",
            "map-share": "max_map_share",
            "fast-error": "max_fast_error",
        }[name]
        return (f"{name}>{value}", lambda rep: rep["summary"][key] is not None and rep["summary"][key] > x)
    raise RockassessError(f"--fail-on must be one of: {EVALUATE_HELP}; got {text!r}")


def check_gate(condition, wanted) -> None:
    """A --fail-on that this run cannot judge is an error, never a gate that cannot trip:
    map-share needs a map, fast-error a fast map (with its spot check)."""
    if condition is None:
        return
    name = condition[0].partition(">")[0]
    if name == "map-share" and not any(o in wanted for o in ("exact-map", "surrogate-map", "record-map")):
        raise RockassessError(
            f"--fail-on {condition[0]} judges a map, and this run computes none (the "
            "scene's outputs ask for no map: add exact-map to them)"
        )
    if name == "probability" and "surrogate" not in wanted:
        raise RockassessError(
            f"--fail-on {condition[0]} judges the scene blocks' surrogate probability, and this run "
            "computes none (add surrogate to the scene's outputs)"
        )
    fast_map = "exact-map" not in wanted and any(o in wanted for o in ("record-map", "surrogate-map"))
    if name == "fast-error" and not fast_map:
        raise RockassessError(
            f"--fail-on {condition[0]} judges a fast map's spot check: add --fast (with "
            "no exact map there is no fast answer to check)"
        )


def case_trips(condition: str, c: dict, b: dict | None = None) -> str | None:
    """Why one case, a scene block ``b`` of component ``c`` or (``b`` None) its map, trips the
    --fail-on ``condition``, in words; None where it does not (junit's failures, tripped_by)."""
    name, _, value = condition.partition(">")
    if b is not None:
        if name == "overturn" and b.get("overturned"):
            margin = "-" if b.get("margin") is None else f"{b['margin']:.3g}"
            return f"overturns (mode {b.get('mode', '-')}, margin {margin})"
        p = b.get("surrogate_probability")
        if name == "probability" and p is not None and p > float(value):
            return f"P = {p:.2f}"
        return None
    m = c.get("map") or {}
    if name == "map-share":
        share = map_share(m) if m else None
        if share is not None and share > float(value):
            return f"{share:.1%} of the map overturns (more than {float(value):.1%})"
    if name == "fast-error":
        e = ((m.get("errors") or {}).get("spot_check") or {}).get("error")
        if e and e["estimate"] > float(value):
            return (
                f"the spot check estimates {e['estimate']:.0%} of the fast map wrong (95 % interval "
                f"{e['low']:.0%}-{e['high']:.0%}; more than {float(value):.0%})"
            )
    return None


def tripped_by(report: dict, condition: str) -> list[str]:
    """What made a --fail-on condition true: the scene blocks (by name) or maps that trip it."""
    out = []
    for c in report["components"]:
        for b in c["blocks"] or []:
            why = case_trips(condition, c, b)
            if why:
                out.append(f"{c['name']}: {b['name']}" + ("" if condition == "overturn" else f" ({why})"))
        why = case_trips(condition, c) if c["map"] else None
        if why:
            out.append(f"{c['name']}: {why}")
    return out


def map_share(m: dict) -> float | None:
    """Overturned share of a map: exact where computed, else the surrogate's (P > 0.5)."""
    if m.get("overturned_fraction") is not None:
        return float(m["overturned_fraction"])
    if m.get("surrogate_probability") is not None:
        return float(np.mean(np.asarray(m["surrogate_probability"]) > 0.5))
    return None


def campaign_condition(text: str | None) -> str | None:
    """campaign --fail-on: 'overturn' (a scene block overturns under some record) or None."""
    if text is None:
        return None
    if text.strip() != "overturn":
        raise RockassessError(
            f"campaign --fail-on takes 'overturn' (a scene block overturns under some record), got {text!r}"
        )
    return "overturn"


def campaign_decide(summary_rows: list[dict], condition: str | None) -> dict | None:
    """The campaign's gate: met, and the record: block pairs that overturned."""
    if condition is None:
        return None
    tripped = [
        f"{Path(row['record']).name}: {name}" for row in summary_rows for name in row.get("overturned", [])
    ]
    return {"condition": condition, "met": bool(tripped), "tripped_by": tripped}


_FAIL_ON = re.compile(
    r"^(?:p\((?P<ls>[^)]+)\)|(?P<ls2>[a-z]+(?:>[0-9.]+)?))@(?P<level>[0-9.eE+-]+)[>:](?P<x>[0-9.eE+-]+)$"
)
FRAGILITY_HELP = (
    "p(LIMIT)@LEVEL>X: some block's fitted probability of LIMIT (overturn, theta>0.5, ...) "
    "at IM = LEVEL exceeds X; LIMIT@LEVEL:X says the same without shell quoting "
    "(overturn@0.4:0.1)"
)


def fragility_condition(text: str | None):
    """Parse --fail-on for fragility: (limit state, level, threshold) or None."""
    if text is None:
        return None
    m = _FAIL_ON.match(text.strip().replace(" ", ""))
    if not m:
        raise RockassessError(f"--fail-on must be {FRAGILITY_HELP}; got {text!r}")
    ls = m.group("ls") or m.group("ls2")
    try:
        level, x = float(m.group("level")), float(m.group("x"))
    except ValueError:
        raise RockassessError(f"--fail-on: LEVEL and X must be numbers, got {text!r}") from None
    if not (level > 0 and 0 <= x <= 1):
        raise RockassessError(f"--fail-on: LEVEL must be positive and X in [0, 1], got {text!r}")
    return ls, level, x


def fragility_decide(result: dict, condition) -> dict | None:
    """The --fail-on verdict: met, and the blocks whose probability exceeds X (named)."""
    if condition is None:
        return None
    from ..model.curves import probability

    ls, level, x = condition
    tripped = []
    for block in result["blocks"]:
        state = next((s for s in block["limit_states"] if s["name"] == ls), None)
        if state is None:
            names = ", ".join(s["name"] for s in block["limit_states"])
            raise RockassessError(f"--fail-on names limit state {ls!r}; this analysis has {names}")
        prob = probability(state, level)
        if prob is not None and prob > x:
            tripped.append({"block": block["name"], "probability": prob})
    return {"condition": f"p({ls})@{level:g}>{x:g}", "met": bool(tripped), "tripped_by": tripped}


__all__ = [
    "EVALUATE_HELP",
    "FRAGILITY_HELP",
    "campaign_condition",
    "campaign_decide",
    "case_trips",
    "check_gate",
    "evaluate_condition",
    "fragility_condition",
    "fragility_decide",
    "map_share",
    "tripped_by",
]
