"""Lognormal fragility fits (Baker 2015): the maximum-likelihood median and beta from binomial
counts, solved by Fisher scoring, one fit or a whole batch of bootstrap resamples at once; the
90 % bootstrap band over records; and the flags that say where a fit should not be trusted."""

from __future__ import annotations

import math

import numpy as np

from ..model.curves import state_curve

BOOTSTRAP = 200
SEED = 2015
_INV_SQRT_2PI = 1.0 / math.sqrt(2 * math.pi)


def fit_lognormal(levels, n, z) -> tuple[float, float]:
    """Median (IM unit) and beta of Phi(ln(x / median) / beta) by maximum likelihood on z of n
    reaching the limit state at each level (Baker 2015, Eq. 11): a probit regression on ln x,
    solved by Fisher scoring. All-or-nothing data give no fit (NaN, NaN); data that jump from
    none to all between two levels (a step) give the geometric middle of the jump and beta 0."""
    x, n, z = (np.asarray(a, float) for a in (levels, n, z))
    keep = n > 0
    order = np.argsort(x[keep])
    medians, betas = fit_lognormal_batch(x[keep][order], n[keep][order], z[keep][order][None, :])
    return float(medians[0]), float(betas[0])


def fit_lognormal_batch(x: np.ndarray, n: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``fit_lognormal`` of many outcome sets at once (a bootstrap's): ``z`` is (sets x levels)
    on the common increasing levels ``x`` with ``n`` cases each. Returns (medians, betas)."""
    from scipy.special import ndtri

    z = np.asarray(z, float)
    k = z.shape[0]
    medians, betas = np.full(k, math.nan), np.full(k, math.nan)
    frac = z / n
    hit = frac > 0
    total = z.sum(axis=1)
    fits = (total > 0) & (total < n.sum())
    step = (
        fits
        & np.all((frac == 0) | (frac == 1), axis=1)
        & np.all(np.diff(hit.astype(int), axis=1) >= 0, axis=1)
    )
    first = np.argmax(hit, axis=1)
    medians[step] = np.sqrt(x[first[step] - 1] * x[first[step]])  # separated: a step
    betas[step] = 0.0
    rows = np.flatnonzero(fits & ~step)
    if not rows.size:
        return medians, betas
    lx = np.log(x)
    # start: least squares on the probit of the (clipped) shares, weighted by sqrt(n)
    q = ndtri(np.clip((z[rows] + 0.5) / (n + 1.0), 1e-6, 1 - 1e-6))
    design = np.column_stack([np.ones_like(lx), lx]) * np.sqrt(n)[:, None]
    coef = np.linalg.lstsq(design, (q * np.sqrt(n)).T, rcond=None)[0]  # 2 x sets
    spread = max(float(np.std(lx)), 1e-3)
    bad = ~(coef[1] > 0)
    coef[0, bad], coef[1, bad] = -np.mean(lx) / spread, 1.0 / spread
    a_, b_, converged = _scoring(lx, n, frac[rows], coef[0], coef[1])
    ok = converged & np.isfinite(a_) & np.isfinite(b_) & (b_ > 0)  # never the starting guess as a fit
    with np.errstate(divide="ignore", invalid="ignore"):
        log_median = -a_ / b_
    ok &= np.abs(log_median - np.mean(lx)) < 50.0  # e^50 beyond the levels: outcomes no curve fits
    medians[rows[ok]], betas[rows[ok]] = np.exp(log_median[ok]), 1.0 / b_[ok]
    return medians, betas


def _scoring(lx, n, frac, a, b):
    """Fisher scoring of the probit fits (rows of ``frac``) from (a, b), all at once: each step
    solves each fit's 2 x 2 weighted normal equations in closed form. Returns (a, b,
    converged); a fit whose step is not finite or whose slope is not positive (outcomes that
    fall as the IM grows) stops there, unconverged."""
    from scipy.special import ndtr

    a, b = np.array(a, float), np.array(b, float)
    converged, running = np.zeros(a.size, bool), np.ones(a.size, bool)
    lx2 = lx * lx
    for _ in range(100):
        i = np.flatnonzero(running)
        if not i.size:
            break
        eta = a[i, None] + b[i, None] * lx
        mu = np.clip(ndtr(eta), 1e-12, 1 - 1e-12)
        phi = np.maximum(np.exp(-0.5 * eta * eta) * _INV_SQRT_2PI, 1e-300)
        w = n * phi * phi / (mu * (1 - mu))
        wy = w * (eta + (frac[i] - mu) / phi)
        s0, s1, s2 = w.sum(1) + 1e-12, (w * lx).sum(1), (w * lx2).sum(1) + 1e-12
        r0, r1 = wy.sum(1), (wy * lx).sum(1)
        det = s0 * s2 - s1 * s1
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            new_a, new_b = (s2 * r0 - s1 * r1) / det, (s0 * r1 - s1 * r0) / det
        failed = ~(np.isfinite(new_a) & np.isfinite(new_b)) | (new_b <= 0)
        running[i[failed]] = False
        go = ~failed
        j = i[go]
        step = np.maximum(np.abs(new_a[go] - a[j]), np.abs(new_b[go] - b[j]))
        a[j], b[j] = new_a[go], new_b[go]
        done = (step <= 1e-10 * (1 + np.maximum(np.abs(a[j]), np.abs(b[j])))) | (b[j] > 1e6)  # beta < 1e-6
        converged[j[done]], running[j[done]] = True, False
    return a, b, converged


def bootstrap_band(levels, outcomes: np.ndarray, n_boot: int = BOOTSTRAP, seed: int = SEED):
    """90 % bands of median and beta by resampling records (rows of ``outcomes``, records x
    levels, booleans) with replacement; seeded, so deterministic."""
    rng = np.random.default_rng(seed)
    m = outcomes.shape[0]
    z = np.stack([outcomes[rng.integers(0, m, m)].sum(axis=0) for _ in range(n_boot)])
    x = np.asarray(levels, float)
    order = np.argsort(x)
    fitted = fit_lognormal_batch(x[order], np.full(x.size, float(m)), z[:, order])  # all resamples at once
    keep = np.isfinite(fitted[0])
    medians, betas = fitted[0][keep].tolist(), fitted[1][keep].tolist()
    if len(medians) < n_boot // 2:
        return None
    return {
        "median": [float(np.percentile(medians, 5)), float(np.percentile(medians, 95))],
        "beta": [float(np.percentile(betas, 5)), float(np.percentile(betas, 95))],
        "samples": len(medians),
    }


#: Below this many records a fitted beta is rough; below BETA_RESOLVED the levels do not
#: resolve the curve's spread (a step in all but name).
FEW_RECORDS = 10
BETA_RESOLVED = 0.05


def fit_flags(
    levels, fractions, n_records: int, median: float | None = None, beta: float | None = None
) -> list[str]:
    """Where the lognormal fit should not be trusted, in words: few records, no fit, shares that
    fall as the level rises (by any amount: one record in seven is a real fall), a median beyond
    the levels run, a beta under BETA_RESOLVED or from fewer than FEW_RECORDS records."""
    flags = []
    if n_records < 5:
        flags.append(f"only {n_records} record(s): the fit and its band are rough")
    f = np.asarray(fractions)
    if f.max() == 0:
        flags.append("no record reaches the limit state at any level: no fit")
    elif f.min() == 1:
        flags.append("every record reaches the limit state at every level: no fit")
    drops = np.flatnonzero(np.diff(f) < -1e-12)
    if drops.size:
        flags.append(
            "non-monotonic: the share falls from level "
            + ", ".join(f"{levels[i]:g} to {levels[i + 1]:g}" for i in drops)
            + " (overturning is not monotonic in amplitude)"
        )
    lo, hi = float(np.min(levels)), float(np.max(levels))
    if median is not None and math.isfinite(median) and not lo <= median <= hi:
        flags.append(f"median {median:.3g} beyond the levels run ({lo:g}-{hi:g}): extrapolated")
    if beta is not None and math.isfinite(beta):
        if beta < BETA_RESOLVED:
            flags.append(
                f"beta {beta:.3g} under {BETA_RESOLVED:g}: the levels do not resolve the "
                "spread (a step in all but name)"
            )
        if 5 <= n_records < FEW_RECORDS:
            flags.append(f"beta from only {n_records} records (fewer than {FEW_RECORDS}): rough")
    return flags


# -- the work: tasks, run anywhere, cached by content ---------------------------------------


def fit_cases(x_cases: np.ndarray, hits: np.ndarray) -> tuple[float, float]:
    """The MLE on individual (IM, outcome) cases (IDA: every record has its own IMs)."""
    return fit_lognormal(x_cases.ravel(), np.ones(x_cases.size), hits.ravel().astype(float))


# -- limit states that never cross -----------------------------------------------------------


def crossings(levels, states: list[dict]) -> list[tuple[str, str, float]]:
    """Where a deeper limit state is more probable than the shallower one before it, over the
    levels' range (``states`` shallow to deep, each with median, beta and empirical shares):
    (shallower, deeper, the level of the largest excess)."""
    lv = np.asarray(levels, float)
    x = np.unique(np.concatenate([lv, np.geomspace(lv.min(), lv.max(), 256)]))
    curves = [state_curve(s)(x) for s in states]
    out = []
    for k in range(len(states) - 1):
        a, b, excess = states[k], states[k + 1], curves[k + 1] - curves[k]
        if excess.max() > 1e-9:
            out.append((a["name"], b["name"], float(x[int(np.argmax(excess))])))
    return out


def fit_common_beta(cases: list[tuple[np.ndarray, np.ndarray, np.ndarray]]) -> tuple[list[float], float]:
    """The maximum-likelihood medians of several limit states with one common beta (the
    remedy for fragility curves that cross, as in HAZUS's common dispersion): ``cases`` holds
    each state's (IM levels, cases per level, cases reaching it). Returns (medians, beta);
    the medians are made non-decreasing from the shallowest state to the deepest."""
    from scipy.optimize import minimize
    from scipy.special import log_ndtr

    logs = [np.log(np.asarray(x, float)) for x, _, _ in cases]
    start_m = []
    for lx, (_, n, z) in zip(logs, cases, strict=True):
        share = np.asarray(z, float) / np.maximum(np.asarray(n, float), 1)
        start_m.append(float(lx[np.argmin(np.abs(share - 0.5))]))
    spread = max(float(np.std(np.concatenate(logs))), 0.05)

    def nll(params):
        beta = math.exp(params[-1])
        total = 0.0
        for k, (lx, (_, n, z)) in enumerate(zip(logs, cases, strict=True)):
            eta = (lx - params[k]) / beta
            z, n = np.asarray(z, float), np.asarray(n, float)
            total -= float(np.sum(z * log_ndtr(eta) + (n - z) * log_ndtr(-eta)))
        return total

    found = minimize(
        nll,
        np.array([*start_m, math.log(0.5 * spread)]),
        method="Nelder-Mead",
        options={"xatol": 1e-9, "fatol": 1e-10, "maxiter": 20000, "maxfev": 20000},
    )
    log_medians = np.maximum.accumulate(found.x[:-1])
    return [float(np.exp(m)) for m in log_medians], float(math.exp(found.x[-1]))


def ordered_limit_states(states: list[dict], data: list[tuple], n_records: int) -> None:
    """Make a block's limit states (shallow to deep) never cross over the IM range run: where a
    deeper state's curve, fitted alone, is more probable than a shallower one's at some level
    (which gives OpenQuake negative damage-state probabilities), every fitted state is refitted
    with one common beta and non-decreasing medians, its band dropped, and the fit flagged."""
    x_all = np.concatenate([d[0] for d in data])
    found = crossings(x_all, states)
    if not found:
        return
    fitted = [k for k, st in enumerate(states) if st["median"] is not None]
    said = "; ".join(f"{deep} above {shallow} at {at:.3g}" for shallow, deep, at in found)
    if len(fitted) >= 2:
        medians, beta = fit_common_beta([data[k] for k in fitted])
        for k, median in zip(fitted, medians, strict=True):
            st = states[k]
            levels = [e["level"] for e in st["empirical"]]
            fractions = [e["fraction"] for e in st["empirical"]]
            st.update(median=median, beta=beta, band=None)
            st["flags"] = fit_flags(levels, fractions, n_records, median, beta) + [
                f"constrained: fitted alone, the limit states' curves crossed ({said}); every fitted "
                f"limit state of this block is refitted with one common beta ({beta:.3g}) and ordered "
                "medians, so a deeper state is never more probable (no bootstrap band for it)"
            ]
    left = crossings(x_all, states)
    for shallow, deep, at in left:  # an empirical state against a fitted one: said, never hidden
        st = next(s for s in states if s["name"] == deep)
        st["flags"].append(f"still more probable than {shallow} at {at:.3g}: no lognormal fit orders them")
