"""One-line definitions, with units, of every figure rockassess reports: written once, shown in
the terminal, report.md ("How to read this report"), report.html, the JSON schemas and --help."""

from __future__ import annotations

DEFINITIONS = {
    "overturned": "yes when the block overturns under the record (exact simulation of rocking, "
    "paper Eqs. 2-3): |theta| reaches pi/2, or the free rocking after the shaking "
    "carries it over.",
    "mode": "how it overturns: 'no-impact' (in its first excursion) or the number of impacts "
    "before overturning; 'none' when it survives.",
    "theta_max_ratio": "theta_max/theta_c: the largest rotation over the critical angle "
    "theta_c = atan(b/h) (dimensionless); above 1 the block passed its "
    "balance point and came back.",
    "margin": "the smallest factor on the record's amplitude that overturns the block "
    "(dimensionless; 1 = this record). Overturning is not monotonic in amplitude: a "
    "block may survive this record and still overturn at a weaker version of it, so "
    "a survivor can have margin < 1; the factors that overturn it are listed.",
    "overturning_factors": "the factors on the record's amplitude (dimensionless) at which the "
    "margin scan (factors from uplift to 20 x, 1 among them, 0.5 % steps below the first "
    "that overturns and near 1 x, then bisection; inputs.margin_scan names its plan) finds the block "
    "overturning, merged into runs; between scan points it may survive.",
    "surrogate_probability": "the surrogate's probability (0-1) that the block overturns under "
    "the equivalent pulse fitted to the record (> 0.5: overturns).",
    "in_domain": "whether the block and pulse lie inside the surrogate's input ranges; outside "
    "them its answer is not to be trusted.",
    "disagrees": "the surrogate (on the equivalent pulse) and the exact simulation (on the "
    "record) give different verdicts for this block.",
    "agreement": "share of map cells (% here; a fraction 0-1 in report.json) where the surrogate's verdict "
    "on the equivalent pulse "
    "equals the exact verdict on the record: the pulse standing in for the record "
    "and the surrogate standing in for the exact solver, together (1 - total error).",
    "equivalence_error": "share of map cells (% here; a fraction 0-1 in report.json) where the exact verdict "
    "on the rocking pulse "
    "differs from the exact verdict on the record: the error of the pulse "
    "standing in for the record.",
    "surrogate_error": "share of map cells (% here; a fraction 0-1 in report.json) where the surrogate's "
    "verdict on the pulse differs "
    "from the exact verdict on the same pulse: the network's own error.",
    "total_error": "share of map cells (% here; a fraction 0-1 in report.json) where the surrogate's verdict "
    "on the pulse differs "
    "from the exact verdict on the record (equivalence and surrogate together).",
    "missed": "a missed overturn: the stand-in says safe where the record overturns the block "
    "(the unconservative error; the rocking search counts it twice).",
    "false_alarm": "a false alarm: the stand-in says it overturns where the record does not.",
    "rocking_pulse": "the rocking equivalent: the pulse whose exact map best matches the record's "
    "exact map (a missed overturn counted twice); it stands for the record.",
    "kinematic_pulse": "the kinematic equivalent: the pulse fitted to the record's waveform "
    "(matched filter, least squares in acceleration); for reading the record.",
    "overturned_fraction": "share of map cells (% here; a fraction 0-1 in report.json) that overturn under "
    "the record (exact).",
    "safe_islands": "map cells above the overturning boundary that survive (paper Fig. 12): "
    "the non-monotonic regions where a more slender block survives.",
    "boundary_h_over_b": "for each size 1/p, the least slenderness h/b that overturns.",
    "h_over_b": "slenderness h/b (dimensionless; h and b are the half-height and half-width).",
    "inv_p_s": "block size as 1/p (s), p = sqrt(3 g / (4 R)) and R the half-diagonal (m): "
    "larger 1/p is a larger block.",
    "band": "a range of pulse amplitudes (as a_p / (g tan theta_c)) over which the block "
    "overturns; a band carries the mode that holds inside it and the mode at its "
    "lower edge.",
    "pga_g": "peak ground acceleration of the component (g).",
    "equivalent_pulse": "the idealised pulse (type, amplitude in g, frequency in Hz) that stands "
    "for the record so that the surrogate can answer for it: the rocking "
    "equivalent where the record's exact verdicts exist, else the kinematic one.",
    "size_m": "the block's full width x full height (m), i.e. 2b x 2h.",
    "friction_ratio": "the largest ratio of horizontal to normal contact force (dimensionless) the "
    "pivot needs while the block rocks and the ground moves: the friction "
    "coefficient below which it would slide instead.",
}

#: Short forms for the terminal (the report files carry the full ones).
SHORT = {
    "pga_g": "PGA (g): peak ground acceleration of the component",
    "equivalent_pulse": "equivalent pulse: the idealised pulse (g, Hz) fitted to the record, for the "
    "surrogate",
    "overturned_fraction": "exact overturned: share of the map's blocks that overturn under the record (%)",
    "agreement": "agreement: share of map cells where the surrogate on the pulse matches the exact "
    "verdict on the record (%)",
    "errors": "errors (share of map cells): equivalence = pulse vs record (both exact), surrogate = "
    "network vs exact on the pulse, total = network on the pulse vs exact on the record; missed = "
    "says safe where the record overturns",
    "blocks_overturned": "blocks overturned: scene blocks that overturn under the record (exact)",
    "margin": "margin: smallest factor on the record that overturns a block (a survivor may have "
    "margin < 1: overturning is not monotonic in amplitude)",
    "mode": "mode: impacts before overturning ('no-impact': in the first excursion)",
}


def define(*keys: str) -> list[str]:
    """'key: definition' lines for the given keys, in order."""
    return [f"{key}: {DEFINITIONS[key]}" for key in keys]


__all__ = ["DEFINITIONS", "SHORT", "define"]
