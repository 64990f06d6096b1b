"""The fit command's work: every pulse type fitted to each component, its two named equivalents
(kinematic and rocking), and a station's pair of horizontals classified over every orientation."""

from __future__ import annotations

from ..dynamics.maps import DEFAULT_SIZE
from ..equivalent.equivalence import equivalents
from ..equivalent.fitting import fit_pulse
from ..io.records import group_motions
from ..model.codec import encode
from .stages import pair_pulse_likeness


def fit_components(records, pulses=None, rocking_grid: int = DEFAULT_SIZE, say=None) -> list:
    """One fit per record component (``fit_pulse``: every pulse type, best first), with its
    ``equivalents`` (the rocking one over rocking_grid cells per axis of the default map; 0:
    none; where it exists it is the component's best pulse, as in ``evaluate``) and, where the
    station's pair was given, the pair's pulse-likeness beside its own.
    say: optional callable(message) called before each step."""
    say = say or (lambda _msg: None)
    results = []
    for rec in records:
        say(f"{rec.name}: fitting every pulse type")
        res = fit_pulse(rec, pulses or None)
        say(f"{rec.name}: the kinematic and rocking equivalents")
        both = res["equivalents"] = equivalents(rec, pulses or None, rocking_grid)
        if both["rocking"] is not None:  # one best pulse: the one evaluate uses too
            res["best"] = both["rocking"]["pulse"]
        results.append(res)
    pairs = pair_pulse_likeness(group_motions(records))  # a station's pair over every orientation
    for rec, res in zip(records, results, strict=True):
        if rec.name in pairs:
            res["pulse_likeness"] = {**res.pulse_likeness, "pair": encode(pairs[rec.name])}
    return results


__all__ = ["fit_components"]
