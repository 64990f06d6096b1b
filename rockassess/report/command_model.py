"""The models of the commands' --json outputs: simulate, spectrum, predict, plugins, train, inspect
and fit (as ``model.report`` is report.json's); their JSON Schemas are generated from them
(``model.codec``)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

from ..model.fields import doc, gloss, non_finite_field, schema_version_field
from ..model.floors import FloorInfo
from ..model.report import FitQuality, PulseFit, PulseLikeness, RecordInfo, RockingFit

# -- simulate --json ---------------------------------------------------------------------------


@dataclass(kw_only=True)
class BlockGeometry:
    """A block, in the paper's notation (half-dimensions) and in full."""

    b_m: float = doc("half-width b (m), the paper's notation", exclusiveMinimum=0)
    h_m: float = doc("half-height h (m), the paper's notation", exclusiveMinimum=0)
    width_m: float = doc("full width 2b (m)")
    height_m: float = doc("full height 2h (m)")
    theta_c_rad: float = doc("critical angle atan(b/h) (rad)")
    alpha_c_g: float = doc("static uplift acceleration b/h (g)")
    R_m: float = doc("half-diagonal (m)")
    p_rad_s: float = doc("frequency parameter sqrt(3 g / 4 R) (rad/s)")
    r: float = doc("restitution (velocity ratio squared)", minimum=0, maximum=1)


@dataclass(kw_only=True)
class PulseDescription:
    """An idealised pulse, as its plugin describes it."""

    pulse: str = doc("the pulse's name (a pulse plugin)")
    amplitude_g: float = doc("amplitude A_PG (g)")
    frequency_hz: float = doc("frequency f (Hz)")
    polarity: Literal[1, -1] = doc("+1 or -1")
    t0_s: float = doc("start time (s)")
    duration_s: float = doc("duration (s)")
    shape: dict[str, float] = doc("the pulse's shape parameters")
    formula: str = doc("its acceleration, as a formula")


@dataclass(kw_only=True)
class HistoryEvent:
    """A moment of a response history."""

    kind: Literal["uplift", "impact", "overturn", "rest"] = doc("what happened")
    t_s: float = doc("when (s from the record's first sample)")


@dataclass(kw_only=True)
class HistoryInfo:
    """A response history: how it was sampled and how it ended."""

    file: str | None = doc("the CSV written (--history), or null")
    samples: int = doc("samples of the history")
    dt_s: float = doc("its sampling step (s): the record's")
    end_s: float = doc("its last sample (s)")
    shaking_ends_s: float = doc("the end of the shaking (s): the history runs on in free rocking")
    ends: Literal["overturned", "rest", "never lifts", "still rocking"] = doc(
        "how it ends: overturned, at rest after the shaking, never lifted, or still rocking 120 s after it"
    )
    peak_theta_ratio: float = doc("its largest |theta|/theta_c (the solver's theta_max_ratio, sampled)")
    events: list[HistoryEvent] = doc("uplift, impacts (zero crossings between samples), overturn, rest")


@dataclass(kw_only=True)
class Simulation:
    """rockassess simulate --json: one block's rocking under one idealised pulse, or under one
    record component (simulate RECORD), with its response history."""

    schema_version: int = schema_version_field()
    block: BlockGeometry = doc("the block")
    excitation: PulseDescription | RecordInfo = doc("the pulse, or the record component as read")
    vertical_g: float | None = doc("a constant vertical ground acceleration (g, upwards positive)")
    solver: str = doc("the solver")
    overturned: bool = gloss("overturned")
    mode: int | str = gloss("mode")
    impacts: int = doc("impacts counted", minimum=0)
    theta_max_ratio: float = gloss("theta_max_ratio", minimum=0)
    t_uplift_s: float | None = doc("first uplift (s); null when the block never lifts")
    t_overturn_s: float | None = doc("overturning time (s); null when it survives")
    history: HistoryInfo = doc("simulate RECORD: the response history", optional=True)
    non_finite: dict[str, str] = non_finite_field()


@dataclass(kw_only=True)
class Simulations:
    """rockassess simulate RECORD --json: the block under each horizontal component of the record."""

    schema_version: int = schema_version_field()
    components: list[Simulation] = doc("one simulation per component")
    non_finite: dict[str, str] = non_finite_field()


# -- inspect --json ----------------------------------------------------------------------------


@dataclass(kw_only=True)
class ResponseSpectrum:
    """5 %-damped pseudo-acceleration response spectrum: Sa (g) at the periods of
    rockassess.io.response.SPECTRUM_PERIODS_S (s); below 6 dt Sa is the PGA."""

    damping: float = doc("damping ratio (0.05)")
    periods_s: list[float] = doc("oscillator periods (s)")
    sa_g: list[float | None] = doc("pseudo-spectral acceleration (2 pi / T)^2 Sd at each period (g)")
    method: str = doc("how it was computed", optional=True)


@dataclass(kw_only=True)
class RecordSummary(RecordInfo):
    """A record component as read, with its intensity measures."""

    pgv_cm_s: float | None = doc("peak ground velocity (cm/s)")
    pgd_cm: float | None = doc("peak ground displacement (cm)")
    pgd_note: str = doc(
        "present where the PGD drifts: raw double integration of an unprocessed record", optional=True
    )
    arias_m_s: float | None = doc("Arias intensity (m/s)")
    d5_95_s: float | None = doc("significant duration D5-95 (s)")
    response_spectrum: ResponseSpectrum = doc("its 5 %-damped response spectrum", optional=True)


@dataclass(kw_only=True)
class Inspection:
    """rockassess inspect --json: each record component as read, with its intensity measures."""

    schema_version: int = schema_version_field()
    records: list[RecordSummary] = doc("each component", minItems=1)
    plot: str | None = doc("the plot written (--plot), or null")
    non_finite: dict[str, str] = non_finite_field()


# -- floor --json -------------------------------------------------------------------------------


@dataclass(kw_only=True)
class FloorComponent:
    """One ground component and its floor's motion."""

    record: RecordInfo = doc("the ground component as read")
    floor: FloorInfo = doc("the floor's motion from it")
    file: str | None = doc("the floor record written (--out), or null")


@dataclass(kw_only=True)
class FloorMotions:
    """rockassess floor --json: a building's floor motion under each horizontal ground component."""

    schema_version: int = schema_version_field()
    components: list[FloorComponent] = doc("one per horizontal component", minItems=1)
    plot: str | None = doc("the plot written (--plot), or null")
    non_finite: dict[str, str] = non_finite_field()


# -- spectrum --json and predict --json -------------------------------------------------------


@dataclass(kw_only=True)
class OverturningBand:
    """One band of amplitude factors over which the block overturns."""

    lower: float = doc("the band's lower edge, a factor on the amplitude unit")
    upper: float = doc("its upper edge (a_max where the band runs on past the scan)")
    mode: int | str = gloss("mode")
    open_upper: bool = doc("whether the band runs on past a_max")
    mode_inside: int | str = doc("the overturning mode inside the band, where it changes", optional=True)
    modes: list[dict[str, float | int | str]] = doc(
        "where the mode changes inside the band: from (factor) and mode", optional=True
    )


@dataclass(kw_only=True)
class SpectrumRow:
    """The overturning-amplification spectrum at one pulse frequency."""

    omega_ratio: float = doc("pulse frequency over the block's p")
    frequency_hz: float = doc("pulse frequency (Hz)")
    min_amplification: float | None = doc("least factor on the amplitude unit that overturns; null: none")
    min_amplitude_g: float | None = doc("least amplitude that overturns (g); null: none up to a_max")
    bands: list[OverturningBand] = doc("every band of factors that overturns")


@dataclass(kw_only=True)
class Spectrum:
    """rockassess spectrum --json: one block's overturning-amplification spectrum under a pulse type."""

    schema_version: int = schema_version_field()
    pulse: str = doc("the pulse's name (a pulse plugin)")
    solver: str = doc("the solver")
    block: BlockGeometry = doc("the block")
    amplitude_unit_g: float = doc("the amplitude unit of the factors: the uplift acceleration (g)")
    a_max: float = doc("the largest factor scanned")
    vertical_g: float | None = doc("a constant vertical ground acceleration (g, upwards positive)")
    spectrum: list[SpectrumRow] = doc("one row per pulse frequency")
    plot: str | None = doc("the figure written, if any")
    non_finite: dict[str, str] = non_finite_field()


@dataclass(kw_only=True)
class Prediction:
    """rockassess predict --json: a surrogate's probability that one block overturns under one pulse."""

    schema_version: int = schema_version_field()
    block: BlockGeometry = doc("the block")
    excitation: PulseDescription = doc("the pulse")
    surrogate: str = doc("the surrogate plugin")
    probability: float = doc("probability of overturning", minimum=0, maximum=1)
    overturned: bool = doc("probability above one half")
    in_domain: bool = doc("whether the inputs lie inside the surrogate's training ranges")
    non_finite: dict[str, str] = non_finite_field()


@dataclass(kw_only=True)
class PluginRow:
    """One installed plugin and its provider."""

    kind: str = doc("pulse, solver, surrogate or reader")
    name: str = doc("its name (package:name picks one of a name two packages claim)")
    package: str = doc("the distribution that registers it")
    version: str = doc("that distribution's version")
    entry_point: str = doc("module:object")
    api_version: int | None = doc("the plugin API version it declares; null where it failed to load")
    status: Literal["ok", "error", "collision"] = doc(
        "whether it loads, and whether its name is claimed twice"
    )
    error: str | None = doc("why it cannot be used, where it cannot")
    summary: str = doc("its docstring's first line")


@dataclass(kw_only=True)
class Plugins:
    """rockassess plugins --json: every installed plugin."""

    schema_version: int = schema_version_field()
    plugins: list[PluginRow] = doc("one row per plugin and provider")
    non_finite: dict[str, str] = non_finite_field()


@dataclass(kw_only=True)
class Models:
    """rockassess train --json: the model cards of the models trained (their keys are the cards')."""

    schema_version: int = schema_version_field()
    models: list[dict[str, Any]] = doc("one model card per model written")
    non_finite: dict[str, str] = non_finite_field()


# -- fit --json --------------------------------------------------------------------------------


@dataclass(kw_only=True)
class RockingQuality:
    """How the pulse's exact verdicts match the record's over the rocking test set."""

    verdict_agreement: float = doc("share of the test set's cases with the same verdict (0-1)")
    cells: int = doc("cases in the test set")
    blocks_overturned_record: int = doc("cases the record overturns")
    blocks_overturned_pulse: int = doc("cases the pulse overturns")
    misfit_log_rms: float | None = doc("RMS log misfit of theta_max/theta_c")
    acceleration_fit_misfit_log_rms: float | None = doc("the same for the acceleration fit")
    best_misfit_log_rms: float | None = doc("the least over the pulse types")


@dataclass(kw_only=True)
class CandidateQuality(FitQuality):
    """How well one pulse type follows the record, in its waveform and its rocking."""

    rocking: RockingQuality = doc("its rocking over the test set", optional=True)


@dataclass(kw_only=True)
class FittedPulse(PulseFit):
    """One pulse type fitted to the record."""

    quality: CandidateQuality = doc("how well it follows the record")
    rocking_equivalent: bool = doc("verdict agreement within tie_tolerance of the best type", optional=True)


@dataclass(kw_only=True)
class RockingTestSet:
    """The blocks and amplitudes the rocking agreement is measured on."""

    theta_c: float = doc("critical angle of the test blocks (rad)")
    periods_s: list[float] = doc("their periods 2 pi / p (s)")
    amplitude_factors: list[float] = doc("factors on the record's amplitude")
    r: float | str = doc("restitution")


@dataclass(kw_only=True)
class Equivalents:
    """The two named equivalents: kinematic (the waveform fit: matched filter, least squares) and
    rocking (the pulse whose exact map best matches the record's exact map over --rocking-grid
    cells per axis of the default map; null with --rocking-grid 0), with its exact equivalence
    error."""

    kinematic: PulseFit = gloss("kinematic_pulse")
    rocking: RockingFit | None = gloss("rocking_pulse")


@dataclass(kw_only=True)
class ComponentFit:
    """One component's fit: every pulse type, best first, and the two named equivalents."""

    record: str = doc("the record file")
    component: str | None = doc("the component")
    fits: list[FittedPulse] = doc(
        "one entry per pulse type, best first: rocking-equivalent types first, then by acceleration "
        "correlation with the record",
        minItems=1,
    )
    best: str = doc("the best pulse type")
    pulse_likeness: PulseLikeness = doc("whether the record is pulse-like")
    trust: str = doc("how far a pulse stands for the record, in words")
    rocking_test_set: RockingTestSet | None = doc("the rocking agreement's test set")
    equivalents: Equivalents = doc("the kinematic and rocking equivalents")


@dataclass(kw_only=True)
class Fit(ComponentFit):
    """rockassess fit --json for one component."""

    schema_version: int = schema_version_field()
    non_finite: dict[str, str] = non_finite_field()


@dataclass(kw_only=True)
class Fits:
    """rockassess fit --json for several components."""

    schema_version: int = schema_version_field()
    components: list[ComponentFit] = doc("each component's fit")
    non_finite: dict[str, str] = non_finite_field()


__all__ = ["Fit", "Fits", "Inspection", "Simulation"]
