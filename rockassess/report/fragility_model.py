"""The models of campaign.json and fragility.json (as ``model.report`` is report.json's): typed
records whose JSON Schemas are generated (``model.codec``), and that their writers read."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from ..model.fields import doc, gloss, non_finite_field, schema_version_field
from ..model.floors import BuildingInfo
from ..model.report import Report, Tool
from .risk_model import Risk

# -- campaign.json -----------------------------------------------------------------------------


@dataclass(kw_only=True)
class CampaignRecord:
    """One record of a campaign: its report, or why there is none."""

    record: str = doc("the record file")
    ok: bool = doc("assessed")
    error: str | None = doc("why it could not be assessed")
    skipped: str = doc("why the record was skipped (vertical components only)", optional=True)
    report: Report | None = doc("the record's report (the report schema)")


@dataclass(kw_only=True)
class CampaignRow:
    """A record's line in the campaign's summary."""

    record: str = doc("the record file")
    ok: bool = doc("assessed")
    error: str | None = doc("why it could not be assessed")
    skipped: str = doc("why the record was skipped", optional=True)
    governing: str = doc("the component that governs", optional=True)
    overturned: list[str] = doc("the scene blocks that overturn under some component", optional=True)
    min_margin: float | None = gloss("margin", prefix="the smallest over the blocks: ", optional=True)


@dataclass(kw_only=True)
class Partial:
    """Present only when a signal stopped the run: what was finished is written, the rest listed."""

    stopped_by: Literal["SIGINT", "SIGTERM"] = doc("the signal")
    finished: int = doc("records finished", minimum=0)
    of: int = doc("records asked for", minimum=0)
    not_finished: list[str] = doc("the records not finished", optional=True)


@dataclass(kw_only=True)
class CampaignGate:
    """With --fail-on: the condition, whether it was met, and the 'record: block' pairs that tripped it."""

    condition: Literal["overturn"] = doc("the --fail-on condition")
    met: bool = doc("whether it was met (exit code 1)")
    tripped_by: list[str] = doc("the 'record: block' pairs that tripped it")


@dataclass(kw_only=True)
class Campaign:
    """campaign.json written by `rockassess campaign`: every record's report and a line each."""

    schema_version: int = schema_version_field()
    tool: Tool = doc("the tool that wrote it")
    created: str | None = doc("when (ISO 8601, UTC)")
    scene: str = doc("the scene file")
    executor: str = doc("local or dask")
    records: list[CampaignRecord] = doc("each record, in the order given")
    summary: list[CampaignRow] = doc("a line per record")
    failed: list[str] = doc("the records that could not be assessed")
    skipped: list[str] = doc("the records skipped (vertical components only)")
    partial: Partial = doc(
        "present only when a signal stopped the run: what was finished is written, the rest listed",
        optional=True,
    )
    fail_on: CampaignGate = doc(
        "with --fail-on: the condition, whether it was met, and the 'record: block' pairs that tripped it",
        optional=True,
    )
    non_finite: dict[str, str] = non_finite_field()


# -- fragility.json ----------------------------------------------------------------------------


@dataclass(kw_only=True)
class FragilityInputs:
    """What was asked."""

    records: list[str] = doc("the record files")
    scene: str | None = doc("the scene file (null for a map)")
    solver: str = doc("the exact solver")
    surrogate: str | None = doc("the surrogate that answered (null: exact throughout)")
    building: BuildingInfo = doc("the scene's building: its blocks stood on their floors", optional=True)
    im_on: Literal["ground", "floor"] = doc(
        "with a building: the IM of the ground record (the field's convention) or of each floor's motion",
        optional=True,
    )


@dataclass(kw_only=True)
class Band:
    """90 % bootstrap band over records (seeded)."""

    median: list[float] = doc("of the median (IM unit)", minItems=2, maxItems=2)
    beta: list[float] = doc("of beta", minItems=2, maxItems=2)
    samples: int = doc("bootstrap samples")


@dataclass(kw_only=True)
class Observed:
    """The share of the records that reach the limit state at one level."""

    level: float = doc("the IM level (unit im_unit), or the factor for IDA")
    fraction: float = doc("share of the records (0-1)", minimum=0, maximum=1)
    records: int = doc("records at this level")


@dataclass(kw_only=True)
class LimitState:
    """A block's fitted lognormal fragility for one limit state."""

    name: str = doc("'overturn' or 'theta>x' (theta_max/theta_c above x, or overturned)")
    median: float | None = doc("fitted median of the lognormal fragility, in the IM's unit (null: no fit)")
    beta: float | None = doc("fitted logarithmic standard deviation (0: the data are a step)", minimum=0)
    band: Band | None = doc("90 % bootstrap band over records (seeded)")
    empirical: list[Observed] = doc("the observed shares, level by level")
    flags: list[str] = doc("where the fit should not be trusted, in words")

    def curve(self, x, median: float | None = None):
        """The fitted probability at the IM values x (a step where beta is 0); ``median``:
        another median at the same beta (the band's ends)."""
        from ..model.curves import LognormalCurve

        at = self.median if median is None else median
        if at is None or self.beta is None:
            raise ValueError(f"limit state {self.name!r} has no fitted curve (median or beta is null)")
        return LognormalCurve(at, self.beta)(x)

    def probability(self, level: float) -> float:
        """The fitted P(limit state | IM = level), or the observed share where there is no fit."""
        from ..model.curves import fragility_curve

        levels, shares = [e.level for e in self.empirical], [e.fraction for e in self.empirical]
        return fragility_curve(self.median, self.beta, levels, shares)(float(level))


@dataclass(kw_only=True)
class FragilityBlock:
    """A block and its fragility curves."""

    name: str = doc("the block's name (or its map cell)")
    theta_c_rad: float = doc("critical angle theta_c = atan(b/h) (rad)")
    p_rad_s: float = doc("frequency parameter p (rad/s)")
    r: float = doc("coefficient of restitution")
    limit_states: list[LimitState] = doc("one fit per limit state")
    taxonomy: str = doc(
        "the block's id in an OpenQuake fragility model and exposure (the scene's taxonomy, or the "
        "name with spaces as '_')",
        optional=True,
    )
    floor: int | None = doc("with a building: the floor it stands on (null: a height ratio)", optional=True)
    height_ratio: float = doc("with a building: its height ratio z/H", optional=True)


@dataclass(kw_only=True)
class FailedRecord:
    """A record that could not be analysed."""

    record: str = doc("the record file")
    error: str = doc("why")


@dataclass(kw_only=True)
class Case:
    """One simulated case: a record scaled, a block."""

    record: str = doc("the record file")
    component: str | None = doc("its component")
    block: str = doc("the block")
    level: float = doc("the case's IM (unit im_unit)")
    scale: float = doc("factor on the record's amplitude")
    overturned: bool = gloss("overturned")
    theta_max_ratio: float | None = gloss("theta_max_ratio")


@dataclass(kw_only=True)
class Tasks:
    """Tasks run: computed and read from the cache."""

    tasks: int = doc("tasks in all")
    computed: int = doc("computed")
    cached: int = doc("read from the cache")


@dataclass(kw_only=True)
class Tripped:
    """A block that tripped --fail-on, with its fitted probability."""

    block: str = doc("the block")
    probability: float = doc("the fitted probability at the level (0-1)")


@dataclass(kw_only=True)
class FragilityGate:
    """The --fail-on condition, whether it was met and by which blocks."""

    condition: str = doc("the condition, as p(LIMIT)@LEVEL>X")
    met: bool = doc("whether it was met (exit code 1)")
    tripped_by: list[Tripped] = doc("the blocks that tripped it")


@dataclass(kw_only=True)
class RecordPulse:
    """A record's equivalent pulse, which the pulse surrogate answered."""

    record: str = doc("the record file")
    pulse: str = doc("the pulse's name")
    amplitude_g: float = doc("peak acceleration (g)")
    frequency_hz: float = doc("frequency (Hz)")


@dataclass(kw_only=True)
class SurrogateRefined:
    """The surrogate's least sure cases settled by exact simulation."""

    cases: int = doc("cases settled exactly")
    of: int = doc("cases in all")
    changed: int = doc("verdicts changed")
    rule: str = doc("how they were chosen")


@dataclass(kw_only=True)
class Comparison:
    """A block's fit, exact against the surrogate, on the exact subsample."""

    block: str = doc("the block")
    exact_median: float | None = doc("exact median (IM unit)")
    surrogate_median: float | None = doc("surrogate median (IM unit)")
    exact_beta: float | None = doc("exact beta")
    surrogate_beta: float | None = doc("surrogate beta")
    median_ratio: float | None = doc("surrogate median over exact")


@dataclass(kw_only=True)
class ExactSubsample:
    """The records also run exactly, to check the surrogate."""

    records: list[str] = doc("the records")
    share: float = doc("their share of the record set")
    rule: str = doc("how they were chosen")
    comparison: list[Comparison] = doc("per block, exact against surrogate")


@dataclass(kw_only=True)
class FragilitySurrogate:
    """With --surrogate: what answered and how it was checked."""

    name: str = doc("the surrogate plugin")
    limit_states: list[str] = doc("the limit states it answers")
    exact_subsample: ExactSubsample = doc("its exact check")
    pulses: list[RecordPulse] = doc("each record's equivalent pulse (a pulse surrogate)", optional=True)
    refined: SurrogateRefined = doc(
        "its least sure cases settled exactly (a record surrogate)", optional=True
    )


@dataclass(kw_only=True)
class FragilityGrid:
    """With --map: the grid's axes (its blocks are the cells, row-major)."""

    h_over_b: list[float] = gloss("h_over_b")
    inv_p_s: list[float] = gloss("inv_p_s")


@dataclass(kw_only=True)
class Fragility:
    """fragility.json written by `rockassess fragility`: each block's lognormal fragility curves."""

    schema_version: int = schema_version_field()
    tool: Tool = doc("the tool that wrote it")
    created: str | None = doc("when (ISO 8601, UTC)")
    inputs: FragilityInputs = doc("what was asked")
    im: str = doc("intensity measure: the name of one of rockassess.model.measures.MEASURES (pga, sa:T, ...)")
    im_unit: str = doc("its unit: g, m/s, m or - (dimensionless)")
    method: Literal["msa", "ida"] = doc("msa (records scaled to each level) or ida (scaled by factors)")
    levels: list[float] = doc("the IM levels (msa) or scale factors (ida)")
    records: list[str] = doc("the records analysed, with their components")
    failed: list[FailedRecord] = doc("the records that could not be analysed")
    blocks: list[FragilityBlock] = doc("each block's curves")
    points: list[Case] | None = doc("every simulated case (null for a map)")
    tasks: Tasks = doc("tasks run: computed and read from the cache")
    surrogate: FragilitySurrogate | None = doc(
        "with --surrogate: what answered and how it was checked", optional=True
    )
    map: FragilityGrid | None = doc("with --map: the grid (null for a scene)")
    fail_on: FragilityGate | None = doc("the --fail-on condition and whether it was met (null without it)")
    partial: Partial = doc(
        "present only when a signal stopped the run: what was finished is written, the rest listed",
        optional=True,
    )
    risk: Risk = doc(
        "with --hazard: the curves integrated over the hazard (risk.json's record)", optional=True
    )
    non_finite: dict[str, str] = non_finite_field()


__all__ = ["Campaign", "Fragility"]
