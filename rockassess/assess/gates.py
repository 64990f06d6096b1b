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

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import RockassessError
from ..model.fields import given
from ..model.report import BlockVerdict, Component, FailOn, FailOnDetail, Report, RiskMap

#: evaluate's --fail-on conditions, each with what trips it: the one table the parser, the help
#: and the reports read. X may follow '>' or ':' (the latter needs no shell quoting).
CONDITIONS = {
    "overturn": "a scene block overturns",
    "borderline": "a scene block's verdict flips within --borderline of 1x",
    "overturn-or-borderline": "a scene block overturns or is borderline",
    "probability>X": "a scene block's surrogate probability exceeds X",
    "map-share>X": "more than the share X of a map's cells overturn",
    "fast-error>X": "a fast map's spot check estimates more than the share X of its cells wrong",
}
EVALUATE_HELP = (
    ", ".join(f"{name} ({what})" for name, what in CONDITIONS.items())
    + "; write > as : to avoid shell quoting (map-share:0.2)"
)


@dataclass(frozen=True)
class Condition:
    """One parsed --fail-on of evaluate: its name (overturn, probability, map-share, fast-error),
    its threshold X where it has one, and its words; it judges a report and says, case by case,
    what trips it (``decide`` records each case's verdict in the report, which junit.xml reads)."""

    name: str
    threshold: float | None = None
    text: str = ""

    def __str__(self) -> str:
        return self.text or self.name

    @property
    def _x(self) -> float:
        """The threshold X (none for overturn, which reads a verdict, not a number)."""
        return math.inf if self.threshold is None else self.threshold

    def judge(self, report: Report) -> bool:
        """Whether the report meets the condition (exit code 1)."""
        s = report.summary
        if self.name == "overturn":
            return bool(s.any_overturned)
        if self.name in ("borderline", "overturn-or-borderline"):
            near = bool(s.borderline_blocks)  # absent (no margins): no block is known borderline
            return near or (self.name == "overturn-or-borderline" and bool(s.any_overturned))
        value = getattr(report.summary, _SUMMARY_KEYS[self.name])
        return value is not None and value > self._x

    def trips(self, c: Component, b: BlockVerdict | None = None) -> str | None:
        """Why one case, a scene block ``b`` of component ``c`` or (``b`` None) its map, trips the
        condition, in words; None where it does not."""
        x = self._x
        if b is not None:
            if self.name in ("borderline", "overturn-or-borderline") and b.borderline:
                return b.borderline_note
            if self.name in ("overturn", "overturn-or-borderline") and b.overturned:
                margin = f"{b.margin:.3g}" if given(b.margin) else "-"
                return f"overturns (mode {b.mode if given(b.mode) else '-'}, margin {margin})"
            p = b.surrogate_probability
            if self.name == "probability" and given(p) and p > x:
                return f"P = {p:.2f}"
            return None
        m = c.map
        if self.name == "map-share" and m is not None:
            share = map_share(m)
            if share is not None and share > x:
                return f"{share:.1%} of the map overturns (more than {x:.1%})"
        if self.name == "fast-error" and m is not None and given(m.errors) and given(m.errors.spot_check):
            e = m.errors.spot_check.error
            if e.estimate is not None and e.estimate > x:
                return (
                    f"the spot check estimates {e.estimate:.0%} of the fast map wrong (95 % interval "
                    f"{e.low:.0%}-{e.high:.0%}; more than {x:.0%})"
                )
        return None

    def decide(self, report: Report) -> None:
        """Judge the report and record the verdict in it, in one pass over its cases: ``fail_on``,
        ``fail_on_detail`` (what tripped it, by name) and, on each scene block or map that trips
        it, ``fail_on_tripped`` in words."""
        met = self.judge(report)
        tripped = []
        for c in report.components if met else []:
            for b in c.blocks or []:
                why = self.trips(c, b)
                if why:
                    b.fail_on_tripped = why
                    tripped.append(f"{c.name}: {b.name}" + ("" if self.name == "overturn" else f" ({why})"))
            why = self.trips(c) if c.map else None
            if why and c.map is not None:
                c.map.fail_on_tripped = why
                tripped.append(f"{c.name}: {why}")
        report.fail_on = FailOn(condition=str(self), met=met)
        report.fail_on_detail = FailOnDetail(tripped_by=tripped, conditions=EVALUATE_HELP)


#: The conditions that judge scene blocks (a map alone has none).
_SCENE_CONDITIONS = ("overturn", "borderline", "overturn-or-borderline", "probability")

#: The summary's headline each thresholded condition reads.
_SUMMARY_KEYS = {
    "probability": "max_surrogate_probability",
    "map-share": "max_map_share",
    "fast-error": "max_fast_error",
}


def evaluate_condition(text: str | None, scene=True) -> Condition | None:
    """Parse --fail-on (see EVALUATE_HELP) into a Condition, or None; a bad one is refused.

    'overturn' and 'probability>X' judge a scene's blocks, the real objects; on a map alone
    a hypothetical cell always overturns somewhere, so maps take an explicit share.
    """
    if text is None:
        return None
    t = text.strip().replace(" ", "").replace(":", ">")
    name, _, value = t.partition(">")
    if name in _SCENE_CONDITIONS and not scene:
        raise RockassessError(
            f"--fail-on {text!r} judges scene blocks: give --scene FILE, or for a "
            f"map alone use map-share>X (e.g. map-share:0.2)"
        )
    if t in ("overturn", "borderline", "overturn-or-borderline"):
        return Condition(t, None, t)
    if name in _SUMMARY_KEYS and value:
        try:
            x = float(value)
        except ValueError:
            x = float("nan")
        if not (0 <= x <= 1):
            raise RockassessError(f"--fail-on {name}>X needs X in [0, 1], got {text!r}")
        return Condition(name, x, f"{name}>{value}")
    raise RockassessError(f"--fail-on must be one of: {EVALUATE_HELP}; got {text!r}")


def check_gate(condition: Condition | None, wanted) -> None:
    """A --fail-on that this run cannot judge is an error, never a gate that cannot trip:
    map-share needs a map, probability the surrogate output, fast-error a fast map (with its
    spot check)."""
    if condition is None:
        return
    name = condition.name
    if name == "map-share" and not any(o in wanted for o in ("exact-map", "surrogate-map", "record-map")):
        raise RockassessError(
            f"--fail-on {condition} judges a map, and this run computes none (the "
            "scene's outputs ask for no map: add exact-map to them)"
        )
    if name in ("borderline", "overturn-or-borderline") and "margin" not in wanted:
        raise RockassessError(
            f"--fail-on {condition} judges the scene blocks' verdict bands, which the margin scan "
            "finds, and this run computes none (add margin to the scene's outputs)"
        )
    if name == "probability" and "surrogate" not in wanted:
        raise RockassessError(
            f"--fail-on {condition} judges the scene blocks' surrogate probability, and this run "
            "computes none (add surrogate to the scene's outputs)"
        )
    fast_map = "exact-map" not in wanted and any(o in wanted for o in ("record-map", "surrogate-map"))
    if name == "fast-error" and not fast_map:
        raise RockassessError(
            f"--fail-on {condition} judges a fast map's spot check: add --fast (with "
            "no exact map there is no fast answer to check)"
        )


def map_share(m: RiskMap) -> float | None:
    """Overturned share of a map: exact where computed, else the surrogate's (P > 0.5)."""
    if given(m.overturned_fraction):
        return float(m.overturned_fraction)
    if m.surrogate_probability is not None:
        return float(np.mean(np.asarray(m.surrogate_probability) > 0.5))
    return None


def campaign_condition(text: str | None) -> Condition | None:
    """campaign --fail-on: 'overturn' (a scene block overturns under some record) or None."""
    if text is None:
        return None
    if text.strip() != "overturn":
        raise RockassessError(
            f"campaign --fail-on takes 'overturn' (a scene block overturns under some record), got {text!r}"
        )
    return Condition("overturn", None, "overturn")


def campaign_decide(summary_rows: list[dict], condition: Condition | None) -> dict | None:
    """The campaign's gate: met, and the record: block pairs that overturned."""
    if condition is None:
        return None
    tripped = [
        f"{Path(row['record']).name}: {name}" for row in summary_rows for name in row.get("overturned", [])
    ]
    return {"condition": str(condition), "met": bool(tripped), "tripped_by": tripped}


_FAIL_ON = re.compile(
    r"^(?:p\((?P<ls>[^)]+)\)|(?P<ls2>[a-z]+(?:>[0-9.]+)?))@(?P<level>[0-9.eE+-]+)[>:](?P<x>[0-9.eE+-]+)$"
)
FRAGILITY_HELP = (
    "p(LIMIT)@LEVEL>X: some block's fitted probability of LIMIT (overturn, theta>0.5, ...) "
    "at IM = LEVEL exceeds X; LIMIT@LEVEL:X says the same without shell quoting "
    "(overturn@0.4:0.1)"
)


@dataclass(frozen=True)
class FragilityCondition:
    """One parsed --fail-on of fragility: P(limit_state | IM = level) > threshold for some block."""

    limit_state: str
    level: float
    threshold: float

    def __str__(self) -> str:
        return f"p({self.limit_state})@{self.level:g}>{self.threshold:g}"

    def decide(self, result: dict) -> dict:
        """The verdict: met, and the blocks whose fitted probability exceeds the threshold (named)."""
        from ..model.curves import state_curve

        tripped = []
        for block in result["blocks"]:
            state = next((s for s in block["limit_states"] if s["name"] == self.limit_state), None)
            if state is None:
                names = ", ".join(s["name"] for s in block["limit_states"])
                raise RockassessError(
                    f"--fail-on names limit state {self.limit_state!r}; this analysis has {names}"
                )
            prob = state_curve(state)(self.level)
            if prob > self.threshold:
                tripped.append({"block": block["name"], "probability": prob})
        return {"condition": str(self), "met": bool(tripped), "tripped_by": tripped}


def fragility_condition(text: str | None) -> FragilityCondition | None:
    """Parse --fail-on for fragility (FRAGILITY_HELP), or None; a bad one is refused."""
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
    return FragilityCondition(ls, level, x)


def fragility_decide(result: dict, condition: FragilityCondition | None) -> dict | None:
    """The --fail-on verdict of a fragility result (``FragilityCondition.decide``), or None."""
    return None if condition is None else condition.decide(result)


__all__ = [
    "CONDITIONS",
    "EVALUATE_HELP",
    "FRAGILITY_HELP",
    "campaign_condition",
    "campaign_decide",
    "Condition",
    "FragilityCondition",
    "check_gate",
    "evaluate_condition",
    "fragility_condition",
    "fragility_decide",
    "map_share",
]
