"""The report model: what report.json holds, as typed records (dataclasses).

The writers read it (``codec.typed``: from the report's plain data) and report.json's JSON Schema
is generated from it (``rockassess.report.schemas``), so the schema cannot drift from what the
code writes: a key the model lacks fails the schema. A field's description is its glossary
entry (``gloss("key")``) or a line of its own (``doc("...")``); ``optional`` marks a key that is
absent unless what it describes was computed. Grids are lists of rows: rows follow h/b, columns
1/p.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from .fields import doc, gloss, non_finite_field, schema_version_field
from .floors import BuildingInfo, FloorInfo, FloorSpectrum  # a floor's records
from .verdicts import BlockVerdict, ParameterEffect, Sliding, Uncertainty  # a scene block's records

Grid = list[list[float]]
BoolGrid = list[list[bool]]


# -- the fit -----------------------------------------------------------------------------------


@dataclass(kw_only=True)
class Shares:
    """Two verdict sets compared cell by cell: shares (0-1) of the cells."""

    fraction: float = doc("share of cells (0-1) whose verdicts differ: missed + false_alarm")
    missed: float = doc("share of cells where the first says safe and the second overturns (unconservative)")
    false_alarm: float = doc("share of cells where the first says overturns and the second safe")
    weighted: float = doc("missed_weight x missed + false_alarm: what the search minimises", optional=True)


@dataclass(kw_only=True)
class PulseFit:
    """An idealised pulse fitted to the record."""

    pulse: str = doc("the pulse's name (a pulse plugin)")
    amplitude_g: float = doc("peak acceleration of the pulse (g)")
    frequency_hz: float = doc("the pulse's frequency (Hz)")
    t0_s: float | None = doc("arrival time of the pulse in the record (s)")
    polarity: int = doc("+1 or -1: the pulse's sign against the record")
    shape: dict[str, float] = doc("the pulse's shape parameters (those of its plugin)", optional=True)
    method: str = doc("how it was found", optional=True)


@dataclass(kw_only=True)
class Candidate:
    """Another pulse the rocking search weighed, with its errors against the record's verdicts."""

    pulse: str = doc("the pulse's name")
    amplitude_g: float = doc("peak acceleration (g)")
    frequency_hz: float = doc("frequency (Hz)")
    origin: str = doc("where the candidate came from (the kinematic fit, the global search, ...)")
    errors: Shares = doc("its verdicts against the record's exact verdicts")


@dataclass(kw_only=True)
class Search:
    """The rocking search's domain and work."""

    types: list[str] = doc("pulse types searched")
    amplitude_g: list[float] = doc("amplitude range searched (g)")
    amplitude_x_pga: list[float] = doc("the same range as multiples of the record's PGA")
    frequency_hz: list[float] = doc("frequency range searched (Hz)")
    missed_weight: float = doc("weight of a missed overturn against a false alarm")
    surrogate: str | None = doc("the surrogate of the global search")
    global_candidates: int = doc("pulses the surrogate screened")
    exact_maps: int = doc("exact maps computed in the refinement")
    seconds: float = doc("wall time of the search (s)")


@dataclass(kw_only=True)
class RockingFit(PulseFit):
    """The rocking equivalent: the pulse whose exact verdicts best match the record's."""

    errors: Shares = doc("its exact verdicts against the record's")
    cells: int = doc("cells (or scene blocks) of the target")
    target: str = doc("what it was matched to: the map's cells or the scene's blocks", optional=True)
    at_bound: list[str] = doc("the result lies at a bound of the search domain")
    surrogate_in_domain_fraction: float | None = doc(
        "share of the target's cells where the pulse lies inside the surrogate's training ranges",
        optional=True,
    )
    alternatives: list[Candidate] = doc("the other candidates, best first", optional=True)
    search: Search = doc("the search's domain and work", optional=True)


@dataclass(kw_only=True)
class OtherPulse:
    """Another pulse type fitted to the waveform."""

    pulse: str = doc("the pulse's name")
    amplitude_g: float = doc("peak acceleration (g)")
    frequency_hz: float = doc("frequency (Hz)")


@dataclass(kw_only=True)
class Baker2007:
    """Baker (2007)'s pulse indicator, beside the default classification."""

    pulse_indicator: float | None = doc("Baker's PI (0-1; > 0.85 pulse-like)")
    classification: str = doc("pulse-like, ambiguous or non-pulse by Baker (2007)")
    early_arrival: bool = doc("the pulse arrives early in the record")
    pgv_cm_s: float = doc("peak ground velocity (cm/s)")
    pgv_at_least_30_cm_s: bool = doc("PGV of at least 30 cm/s")
    is_pulse: bool = doc("pulse-like by Baker (2007)")
    tp_s: float | None = doc("pulse period (s)")
    source: str = doc("the reference and its rules")


@dataclass(kw_only=True)
class PulseLikeness:
    """Whether the record is pulse-like (Shahi & Baker 2014), with Baker (2007) beside it."""

    is_pulse: bool = doc("pulse-like")
    classification: str = doc("pulse-like, ambiguous or non-pulse")
    score: float | None = doc("Shahi & Baker's score")
    ambiguous: bool = doc("near the classification's threshold")
    tp_s: float | None = doc("pulse period (s)")
    pulse_pgv_cm_s: float | None = doc("peak velocity of the extracted pulse (cm/s)")
    orientation_deg: float | None = doc("azimuth of the strongest pulse (pair only)")
    components: list[str] = doc("the components classified")
    pgv_cm_s: float = doc("peak ground velocity (cm/s)")
    pgv_ratio: float | None = doc("the pulse's PGV over the record's")
    energy_ratio: float | None = doc("the pulse's share of the record's velocity energy")
    late: bool = doc("the pulse arrives late in the record")
    pulse_time_s: float | None = doc("when the pulse peaks (s)")
    method: str = doc("the method and wavelet")
    baker_2007: Baker2007 = doc("Baker (2007)'s verdict", optional=True)
    pair: PulseLikeness = doc("the station's pair of horizontals, over every orientation", optional=True)
    azimuth_deg: float | None = doc("azimuth of this component (deg)", optional=True)
    azimuths_assumed: bool = doc("true when the azimuths were unknown (taken as 0 and 90)", optional=True)


@dataclass(kw_only=True)
class FitQuality:
    """How well the kinematic pulse follows the record's waveform."""

    acc_correlation: float | None = doc("correlation with the low-passed acceleration")
    acc_normalised_error: float | None = doc("normalised error in acceleration")
    acc_correlation_unfiltered: float | None = doc("correlation with the raw acceleration")
    vel_correlation: float | None = doc("correlation with the velocity")
    vel_normalised_error: float | None = doc("normalised error in velocity")
    pgv_ratio: float | None = doc("the pulse's PGV over the record's")


@dataclass(kw_only=True)
class Fit:
    """The equivalent pulses of a component and how far to trust them."""

    best: str = doc("the best-fitting pulse type")
    pulse: PulseFit = gloss("equivalent_pulse")
    kinematic: PulseFit = gloss("kinematic_pulse")
    rocking: RockingFit | None = doc(
        "the pulse whose exact map best matches the record's exact map (map cells, or the scene's "
        "blocks): surrogate global search, exact refinement; null where the record's exact verdicts "
        "were not computed"
    )
    stands_for_record: Literal["rocking", "kinematic"] = doc("which of the two fit.pulse is")
    rocking_note: str | None = doc("why there is no rocking equivalent, where there is none")
    motion_note: str | None = doc(
        "where the rocking equivalent carries a net ground velocity the record does not have: it "
        "stands for the rocking, not for the motion (the kinematic pulse follows the motion)",
        optional=True,
    )
    quality: FitQuality = doc("how well the kinematic pulse follows the waveform")
    pulse_likeness: PulseLikeness = doc("whether the record is pulse-like")
    trust: str = doc("how far the equivalent pulse stands for the record, in words")
    alternatives: list[OtherPulse] = doc("the other pulse types fitted to the waveform")


# -- the map -----------------------------------------------------------------------------------


@dataclass(kw_only=True)
class Estimate:
    """A share estimated from a sample, with its Wilson score interval."""

    estimate: float | None = doc("share of the sampled cells (0-1)")
    low: float = doc("lower end of the 95 % Wilson score interval (0-1)")
    high: float = doc("upper end of the 95 % Wilson score interval (0-1)")
    count: int = doc("sampled cells counted")


@dataclass(kw_only=True)
class SpotCheck:
    """A fast map checked by exact simulation of a random, seeded sample of its cells."""

    cells: int = doc("cells simulated exactly")
    of_cells: int = doc("cells of the map")
    seed: int = doc("seed of the sample")
    solver: str = doc("the exact solver", optional=True)
    confidence: float = doc("confidence of the intervals (0.95)")
    error: Estimate = doc("share of cells the fast map gets wrong: missed + false alarms")
    missed: Estimate = doc("share of cells the fast map calls safe where the record overturns the block")
    false_alarm: Estimate = doc("share of cells the fast map calls overturned where the block survives")
    threshold: float = doc("estimated error share above which the terminal warns")
    exceeds_threshold: bool = doc("the estimate is above the threshold")
    settled_in_sample: int = doc("sampled cells that refinement had already settled exactly", optional=True)
    time_s: float = doc("wall time of the exact simulations (s)", optional=True)
    method: str = doc("how the sample was drawn and judged", optional=True)


@dataclass(kw_only=True)
class MapErrors:
    """The map's honest figures: what each stand-in for the exact answer costs."""

    pulse: str | None = doc("the pulse the pulse surrogate answered (null for a record surrogate)")
    equivalence: Shares | None = gloss("equivalence_error")
    surrogate: Shares | None = doc(
        "surrogate map against the exact map on the same pulse (null for a record surrogate, which "
        "answers the record itself)"
    )
    total: Shares | None = gloss("total_error")
    spot_check: SpotCheck = doc(
        "present on a fast answer (no exact map): exact simulation of a random, seeded sample of the "
        "map's cells against the surrogate's verdicts, with 95 % intervals",
        optional=True,
    )


@dataclass(kw_only=True)
class Refined:
    """The cells of a fast map settled by exact simulation."""

    cells: int = doc("cells settled exactly")
    budget: int = doc("cells the refinement could settle")
    changed: int = doc("settled cells whose verdict changed")
    rounds: int = doc("refinement rounds")
    time_s: float = doc("wall time of the exact simulations (s)")
    method: str = doc("how the cells were chosen", optional=True)


@dataclass(kw_only=True)
class RiskMap:
    """The risk map of a component: exact verdicts and the surrogate's answer over h/b x 1/p."""

    h_over_b: list[float] = gloss("h_over_b")
    inv_p_s: list[float] = gloss("inv_p_s")
    exact_overturned: BoolGrid | None = gloss(
        "overturned", prefix="exact verdict per cell (rows h/b, columns 1/p): "
    )
    surrogate_probability: Grid | None = gloss("surrogate_probability", prefix="per cell: ")
    agreement: float | None = gloss("agreement")
    exact_theta_max_ratio: Grid = gloss(
        "theta_max_ratio", prefix="per cell (rows h/b, columns 1/p), rounded to 4 digits: ", optional=True
    )
    boundary_h_over_b: list[float | None] = gloss("boundary_h_over_b", optional=True)
    safe_islands: int = gloss("safe_islands", optional=True)
    overturned_fraction: float = gloss("overturned_fraction", optional=True)
    surrogate_in_domain: BoolGrid = gloss("in_domain", prefix="per cell: ", optional=True)
    surrogate_in_domain_fraction: float = doc(
        "share of the cells inside the surrogate's ranges", optional=True
    )
    surrogate_boundary_h_over_b: list[float | None] = doc(
        "for each size 1/p, the least slenderness h/b the surrogate overturns (P > 0.5, inside its ranges)",
        optional=True,
    )
    surrogate: str | None = doc("the surrogate plugin that answered the map", optional=True)
    surrogate_record_outside: list[str] = doc(
        "why the record lies outside the record surrogate's training domain (empty: inside)", optional=True
    )
    surrogate_validated_error: float | None = doc(
        "the record surrogate's median share of wrong cells on the records it was validated on (its "
        "model card)",
        optional=True,
    )
    agreement_in_domain: float | None = doc(
        "The agreement over the cells inside the surrogate's input ranges only (agreement counts "
        "every cell).",
        optional=True,
    )
    errors: MapErrors = doc("the map's honest figures: what each stand-in costs", optional=True)
    refined: Refined | None = doc(
        "A fast record-surrogate map: the cells settled by exact simulation where the surrogate was "
        "least sure and along its mistakes (rockassess.refine); null with --refine 0.",
        optional=True,
    )
    refined_cells: BoolGrid = doc(
        "Rows h/b, columns 1/p: true where exact simulation settled the cell (its "
        "surrogate_probability is then the exact 1 or 0).",
        optional=True,
    )
    friction_mu: float = doc("the --friction coefficient", optional=True)
    sliding_may_govern: BoolGrid = doc(
        "with --friction: cells where sliding may govern (rows h/b, columns 1/p)", optional=True
    )
    sliding_fraction: float = doc("share of the cells where sliding may govern", optional=True)
    sliding_note: str = doc("how the sliding cells were found", optional=True)
    fail_on_tripped: str = doc("present where this map trips --fail-on: why, in words", optional=True)


# -- the component -----------------------------------------------------------------------------


@dataclass(kw_only=True)
class RecordInfo:
    """The record component as read (no samples)."""

    source: str = doc("the file read")
    format: str | None = doc("its format (a reader plugin)")
    station: str | None = doc("station code")
    network: str | None = doc("network code")
    channel: str | None = doc("channel code")
    component: str | None = doc("component (E, N, 1, 2, ...)")
    start_time: str | None = doc("start time (ISO 8601)")
    npts: int = doc("samples")
    dt_s: float = doc("time step (s)")
    duration_s: float = doc("duration (s)")
    pga_g: float = gloss("pga_g")
    provenance: list[str] = doc("how the samples became acceleration in g, step by step")
    missing: list[str] = doc(
        "What the file or its metadata promised and the data lack (read with --allow-partial); "
        "empty for a complete record."
    )
    azimuth_deg: float | None = doc("azimuth of the component (deg clockwise from north)")


@dataclass(kw_only=True)
class RockingSpectra:
    """Paper Fig. 6: theta_max/theta_c and the least overturning PGA against T_p, record and pulse."""

    theta_c: float = doc("critical angle of the spectra's blocks (rad)")
    periods_s: list[float] = doc("pulse periods T_p = 2 pi / p (s)")
    record_theta_max_ratio: list[float | None] = doc("theta_max/theta_c under the record")
    record_overturned: list[bool] = doc("overturned under the record", optional=True)
    record_min_overturning_pga_g: list[float | None] = doc(
        "least PGA that overturns, the record scaled up to 4x (g); null: does not overturn", optional=True
    )
    pulse_theta_max_ratio: list[float | None] = doc("theta_max/theta_c under the pulse", optional=True)
    pulse_overturned: list[bool] = doc("overturned under the pulse", optional=True)
    pulse_min_overturning_pga_g: list[float | None] = doc(
        "least PGA that overturns, the pulse scaled up to 4x its amplitude (g); null: does not overturn",
        optional=True,
    )


@dataclass(kw_only=True)
class VerticalCarried:
    """With --vertical: the vertical component carried in the exact answers, and what it changes."""

    component: str | None = doc("the vertical component")
    pga_g: float = doc("peak vertical acceleration (g)")
    carried_in: list[str] = doc("the outputs that carry it")
    not_in: str = doc("the outputs that do not", optional=True)
    sign: str = doc("the sign convention", optional=True)
    overturned_fraction: float = doc("exact map with the vertical", optional=True)
    overturned_fraction_horizontal_only: float = doc("exact map of the horizontal alone", optional=True)
    cells_overturned_only_with_vertical: int = doc("cells that overturn only with it", optional=True)
    cells_overturned_only_without_vertical: int = doc("cells that overturn only without it", optional=True)


@dataclass(kw_only=True)
class Component:
    """One horizontal component of a record, assessed."""

    record: RecordInfo = doc("the record component as read")
    component: str | None = doc("its component code")
    name: str = doc("its name in the report: station.component")
    fit: Fit | None = doc("the equivalent pulses (null when none was fitted)")
    map: RiskMap | None = doc("the risk map (null when none was computed)")
    blocks: list[BlockVerdict] | None = doc("the scene's blocks, one row each")
    spectra: RockingSpectra | None = doc("the rocking spectra (null unless asked)")
    nothing_lifts: str = doc(
        "present when the record's PGA is below every requested block's uplift acceleration: why "
        "fitting, maps and spectra were skipped",
        optional=True,
    )
    vertical: VerticalCarried = doc(
        "with --vertical: the vertical component carried in the exact map, scene verdicts and "
        "orientation scan (Eq. 2 with gravity times 1 + a_v), and what it changes",
        optional=True,
    )
    governing_orientation: bool = doc(
        "this component is the record along the governing azimuth of the orientation scan", optional=True
    )
    floor: FloorInfo = doc(
        "with a building: the floor this component's blocks stand on, its motion from the ground "
        "record (the component's record is the floor's) and how much it amplifies the ground's",
        optional=True,
    )


# -- the report --------------------------------------------------------------------------------


@dataclass(kw_only=True)
class Tool:
    """The tool that wrote the report."""

    name: str = doc("rockassess")
    version: str = doc("its version")


@dataclass(kw_only=True)
class Inputs:
    """What was asked."""

    records: list[str] = doc("the record files")
    scene: str | None = doc("the scene file")
    outputs: list[
        Literal["blocks", "margin", "surrogate", "exact-map", "surrogate-map", "record-map", "spectra"]
    ] = doc("the outputs computed")
    solver: str = doc("the exact solver")
    surrogate: str | None = doc("the pulse surrogate (null when none answered)")
    r: float | str = doc("the coefficient of restitution, or how each block's was taken")
    g_m_s2: float = doc("gravity (m/s2)")
    vertical: bool = doc("--vertical: each station's vertical component carried in the exact answers")
    borderline: float = doc(
        "--borderline: a verdict that flips within this share of the record's amplitude of 1x is "
        "borderline (with the margin output)",
        optional=True,
    )
    margin_scan: Literal["fine", "adaptive"] = doc(
        "--margin-scan: the margin scan's plan (fine: 0.5 % steps from the uplift to the first "
        "overturning factor, about 300 simulations a block; adaptive, for inventories: about 72; "
        "auto takes fine up to 200 distinct blocks), with the margin output",
        optional=True,
    )


@dataclass(kw_only=True)
class Governing:
    """The component that governs the verdict."""

    component: str = doc("the component that governs")
    reason: str = doc("why it governs")


@dataclass(kw_only=True)
class Skipped:
    """Work done and skipped."""

    no_uplift_blocks: int = doc("blocks the record cannot lift (not integrated)")
    integrated_blocks: int = doc("blocks integrated")
    stopped_at_overturn: int = doc("integrations stopped at overturning")
    stopped_at_rest: int = doc("integrations stopped at rest")
    cached_fits: int = doc("fits read from the cache")
    cached_maps: int = doc("exact maps read from the cache")
    not_computed: list[str] = doc("outputs not asked for")


@dataclass(kw_only=True)
class Summary:
    """Headline numbers a CI gate reads."""

    any_overturned: bool | None = doc("some scene block (or, without a scene, some map cell) overturns")
    overturned_blocks: list[str] = doc("scene blocks that overturn, as 'component: block'")
    max_surrogate_probability: float | None = doc("the highest surrogate probability")
    max_map_share: float | None = doc(
        "largest overturned share of a map (exact where computed, else the surrogate's)"
    )
    max_fast_error: float | None = doc(
        "largest share of a fast map's cells its spot check estimates wrong (null without a fast map); "
        "--fail-on fast-error>X reads it"
    )
    disagreements: list[str] = gloss("disagrees", prefix="scene blocks where ")
    components: int = doc("components assessed")
    borderline_blocks: list[str] = doc(
        "scene blocks whose verdict flips within the borderline tolerance of 1x, as 'component: block' "
        "(with the margin output)",
        optional=True,
    )


@dataclass(kw_only=True)
class FailOn:
    """The --fail-on condition and whether it was met."""

    condition: str = doc("the --fail-on condition")
    met: bool = doc("whether it was met (exit code 1)")


@dataclass(kw_only=True)
class FailOnDetail:
    """What tripped --fail-on, and the conditions available."""

    tripped_by: list[str] = doc("the scene blocks or components that tripped it")
    conditions: str = doc("the conditions available")


@dataclass(kw_only=True)
class OrientationBlock:
    """A scene block across the orientation scan."""

    name: str = doc("the scene block")
    azimuths_deg: list[float] = doc("the azimuths it was assessed at (deg)")
    overturned: list[bool] = doc("its verdict at each")
    overturned_at_any: bool = doc("overturned at some azimuth")
    own_azimuth: bool = doc("assessed at its own azimuth_deg only")


@dataclass(kw_only=True)
class OrientationScan:
    """Exact maps at N azimuths over 0-180 degrees from a station's pair of horizontals."""

    station: str | None = doc("the station")
    azimuths_deg: list[float] = doc("degrees clockwise from north")
    h_over_b: list[float] = doc("the scan's slenderness axis (rows of its maps)")
    inv_p_s: list[float] = doc("the scan's size axis 1/p in s (columns of its maps)")
    overturned: list[BoolGrid] = doc("azimuths x h/b x 1/p: exact verdicts")
    envelope_overturned: BoolGrid = doc("h/b x 1/p: overturned at some azimuth")
    overturned_share: Grid = doc("h/b x 1/p: share of the azimuths that overturn the cell")
    share_of_map_by_azimuth: list[float] = doc("overturned share of the map at each azimuth")
    governing_azimuth_deg: float = doc(
        "the azimuth with the largest overturned share of the map; assessed as one more component"
    )
    envelope_fraction: float = doc("share of the cells overturned at some azimuth")
    components_azimuth_deg: list[float] = doc("the azimuths of the recorded pair (deg)")
    azimuths_assumed: bool = doc("true when the horizontals' azimuths were unknown (taken as 0 and 90)")
    note: str = doc("where the azimuths came from")
    blocks: list[OrientationBlock] = doc(
        "scene blocks: verdicts at every azimuth, or at their own azimuth_deg", optional=True
    )


@dataclass(kw_only=True)
class Report:
    """report.json written by `rockassess evaluate`. Maps: rows follow h_over_b, columns inv_p_s
    (1/p in s, p = sqrt(3 g / 4 R))."""

    schema_version: int = schema_version_field()
    tool: Tool = doc("the tool that wrote it")
    created: str | None = doc("when (ISO 8601, UTC)")
    inputs: Inputs = doc("what was asked")
    components: list[Component] = doc("each horizontal component assessed")
    governing: Governing = doc("the component that governs")
    skipped: Skipped = doc("work done and skipped")
    summary: Summary = doc("headline numbers")
    orientation: OrientationScan = doc(
        "with --orientations N: exact maps at N azimuths over 0-180 degrees from the pair of "
        "horizontals (a_N cos + a_E sin)",
        optional=True,
    )
    fail_on: FailOn | None = doc("the --fail-on condition and whether it was met", optional=True)
    fail_on_detail: FailOnDetail = doc(
        "with --fail-on: what tripped it (scene blocks or components, by name) and the conditions available",
        optional=True,
    )
    non_finite: dict[str, str] = non_finite_field()


__all__ = [
    "BlockVerdict",
    "BuildingInfo",
    "FloorInfo",
    "FloorSpectrum",
    "ParameterEffect",
    "Sliding",
    "Uncertainty",
    "Component",
    "Fit",
    "MapErrors",
    "PulseFit",
    "Report",
    "RiskMap",
    "RockingFit",
    "Shares",
    "SpotCheck",
]
