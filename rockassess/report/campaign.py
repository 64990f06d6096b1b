"""A campaign's files: campaign.json, campaign.md, campaign.csv and junit.xml, written from its
typed model (``report.fragility_model.Campaign``) as ``assess.campaign.run_campaign`` returns it."""

from __future__ import annotations

from pathlib import Path

from ..model.fields import given
from .fragility_model import Campaign
from .terminal import md


def junit(campaign: Campaign) -> str:
    """junit.xml of a campaign: a test case per record and scene block (each component); a
    case fails exactly when it trips --fail-on (none fail without it), and a record that could
    not be assessed is an error case (one that holds only vertical components: a skipped one)."""
    from .writers import junit_document, xml_attr

    gate = bool(campaign.fail_on and campaign.fail_on.met)
    cases, failures, errors = [], 0, 0
    for res in campaign.records:
        rec = Path(res.record).name
        if res.skipped:
            cases.append(
                f'  <testcase classname="rockassess.campaign" name={xml_attr(rec)}>'
                f"<skipped message={xml_attr(res.skipped)}/></testcase>"
            )
            continue
        if not res.ok or res.report is None:
            errors += 1
            cases.append(
                f'  <testcase classname="rockassess.campaign" name={xml_attr(rec)}>'
                f"<error message={xml_attr(res.error or 'failed')}/></testcase>"
            )
            continue
        for c in res.report.components:
            for b in c.blocks or []:
                name = xml_attr(f"{rec} {c.name}: {b.name}")
                cls = xml_attr(f"rockassess.campaign.{c.name}")
                if gate and b.overturned:
                    failures += 1
                    cases.append(
                        f"  <testcase classname={cls} name={name}><failure message="
                        f"{xml_attr('overturns (mode ' + str(b.mode) + ')')}/></testcase>"
                    )
                else:
                    cases.append(f"  <testcase classname={cls} name={name}/>")
    return junit_document("rockassess campaign", cases, failures, errors)


#: The columns of the campaign's summary (campaign.md and the terminal).
SUMMARY_COLUMNS = ("record", "governing", "overturned blocks", "smallest margin", "error")


def summary_table(campaign: Campaign) -> list[tuple[str, ...]]:
    """The campaign's summary as text, a row per record (SUMMARY_COLUMNS): its file name (a long
    path would be cut), the governing component, the blocks that overturn, the least margin."""
    return [
        (
            Path(row.record).name,
            row.governing or "-",
            ", ".join(row.overturned) or "-",
            f"{row.min_margin:.3g}" if given(row.min_margin) else "-",
            row.error or (f"skipped: {row.skipped}" if row.skipped else ""),
        )
        for row in campaign.summary
    ]


def typed(campaign: dict) -> Campaign:
    """The typed campaign (``report.fragility_model.Campaign``) of run_campaign's data."""
    from ..jsondata import plain
    from ..model.codec import decode

    return decode(Campaign, plain(campaign))


def markdown(campaign: Campaign) -> str:
    """campaign.md: one row per record."""
    skipped = len(campaign.skipped)
    lines = [
        "# rockassess campaign",
        "",
        f"Scene: {md(campaign.scene)}; executor: {campaign.executor}; "
        f"{len(campaign.records)} record(s), {len(campaign.failed)} failed"
        f"{f', {skipped} skipped (vertical components only)' if skipped else ''}.",
        "",
        "| " + " | ".join(SUMMARY_COLUMNS) + " |",
        "|---|---|---|---|---|",
    ]
    gate = campaign.fail_on
    if gate:
        verdict = "met by " + ", ".join(gate.tripped_by) if gate.met else "not met"
        lines[4:4] = [f"--fail-on {gate.condition}: {verdict}.", ""]
    lines += ["| " + " | ".join(md(cell) for cell in row) + " |" for row in summary_table(campaign)]
    return "\n".join(lines) + "\n"


def write(campaign: dict, out_dir, parquet: bool = False) -> list[Path]:
    """campaign.json, campaign.md, campaign.csv (one row per record, component and scene block;
    also Parquet with ``parquet``) and junit.xml in out_dir, updated in place together
    (``folders.write_folder``: a kill leaves the old set or the new one)."""
    from ..jsondata import dumps, plain
    from ..model.codec import decode, encode
    from . import tables
    from .folders import write_folder

    data = plain(campaign)
    model = decode(Campaign, data)  # the writers below read the typed model (as ``typed``)

    def fill(tmp: Path) -> None:
        (tmp / "campaign.json").write_text(dumps(encode(model), indent=1) + "\n")
        tables.write(tmp, "campaign", tables.campaign_rows(model), tables.CAMPAIGN_COLUMNS, parquet)
        (tmp / "campaign.md").write_text(markdown(model))
        (tmp / "junit.xml").write_text(junit(model))

    return write_folder(out_dir, fill)


__all__ = ["SUMMARY_COLUMNS", "junit", "markdown", "summary_table", "typed", "write"]
