"""The outputs a request can ask of ``evaluate``, defined once: names, what each needs, and
the plan of what to compute."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Output:
    """One output: whether it needs a scene, the fitted pulse, or a surrogate."""

    name: str
    description: str
    needs_scene: bool = False
    needs_fit: bool = False
    needs_surrogate: bool = False
    needs_record_surrogate: bool = False


OUTPUTS = {
    o.name: o
    for o in (
        Output("exact-map", "exact verdicts over the h/b x 1/p grid"),
        Output(
            "surrogate-map",
            "surrogate probabilities over the grid, on the fitted pulse",
            needs_fit=True,
            needs_surrogate=True,
        ),
        Output(
            "record-map",
            "record-surrogate probabilities over the grid, from the record itself (no exact "
            "map, no fitted pulse), with an exact spot check",
            needs_record_surrogate=True,
        ),
        Output("spectra", "record against fitted pulse on the paper's Fig. 6 block set", needs_fit=True),
        Output("blocks", "exact verdict of each scene block", needs_scene=True),
        Output("margin", "smallest factor on the record that overturns each scene block", needs_scene=True),
        Output(
            "surrogate",
            "surrogate probability for each scene block, on the fitted pulse",
            needs_scene=True,
            needs_fit=True,
            needs_surrogate=True,
        ),
    )
}
DEFAULT_OUTPUTS = ("exact-map", "surrogate-map", "spectra")
DEFAULT_SCENE_OUTPUTS = ("blocks", "margin")


def plan(outputs, fast: bool = False) -> tuple[str, ...]:
    """The outputs to compute. --fast answers the map from the record surrogate alone: the exact
    map, the pulse surrogate's map on a fitted pulse and the spectra (exact simulations) give way
    to the record-map, checked exactly on a sample of its cells; a scene's outputs stay."""
    wanted = tuple(outputs)
    if fast:
        slow = ("exact-map", "surrogate-map", "spectra")
        wanted = tuple(o for o in wanted if o not in slow)
        if "record-map" not in wanted and (any(o in outputs for o in slow[:2]) or not wanted):
            wanted += ("record-map",)
    return wanted


def needs(wanted, attribute: str) -> bool:
    """Whether any wanted output has the need ``attribute`` (needs_scene, needs_fit, ...)."""
    return any(getattr(OUTPUTS[o], attribute) for o in wanted)


__all__ = ["DEFAULT_OUTPUTS", "DEFAULT_SCENE_OUTPUTS", "OUTPUTS", "Output", "needs", "plan"]
