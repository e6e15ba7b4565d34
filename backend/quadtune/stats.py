"""Statistics over seeds, as optimizer benchmarking reports them (docs/api.md "Comparison"):
summaries, the rank-sum test between two tuners, what that test can reach with so few seeds, effect
sizes (Vargha–Delaney A, the median difference with a Hodges–Lehmann interval); for three or more
tuners on one problem Kruskal–Wallis with Dunn's pairwise tests, Holm-corrected; across problems the
Friedman test with mean ranks and the Nemenyi critical difference of a CD diagram (Demšar 2006).

scipy gives the tests' distributions; the post-hoc procedures are the short formulas below rather
than scikit-posthocs, which would bring pandas, statsmodels, seaborn and matplotlib into the service
for some thirty lines, and answers in DataFrames (docs/api.md says why, with the sources).
scipy.stats is imported on first use: it is a third of the service's import time."""

from __future__ import annotations

import math
from collections.abc import Sequence
from itertools import combinations
from typing import Any

import numpy as np


def summarize(values: Sequence[float | None]) -> dict[str, float | int | None]:
    """n, mean, sample standard deviation, best (minimum: every metric here is lower-is-better),
    median and worst over the finite values."""
    v = np.array([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    if len(v) == 0:
        return {"n": 0, "mean": None, "std": None, "best": None, "median": None, "worst": None}
    return {
        "n": int(len(v)),
        "mean": float(v.mean()),
        "std": float(v.std(ddof=1)) if len(v) > 1 else 0.0,
        "best": float(v.min()),
        "median": float(np.median(v)),
        "worst": float(v.max()),
    }


def ranksum_pvalue(a: Sequence[float | None], b: Sequence[float | None]) -> float | None:
    """Two-sided Wilcoxon rank-sum (Mann–Whitney U) p-value; None with fewer than two per side or
    when every value is equal (the test is undefined)."""
    x = [v for v in a if v is not None and math.isfinite(v)]
    y = [v for v in b if v is not None and math.isfinite(v)]
    if len(x) < 2 or len(y) < 2 or len(set(x) | set(y)) < 2:
        return None
    # scipy.stats costs ~1 s to import (a third of `quadtune serve`'s start-up): loaded on first use
    from scipy import stats

    return float(stats.mannwhitneyu(x, y, alternative="two-sided").pvalue)


def _finite(values: Sequence[float | None]) -> list[float]:
    return [float(v) for v in values if v is not None and math.isfinite(v)]


def min_ranksum_pvalue(n: int, m: int | None = None) -> float:
    """The smallest two-sided p-value the exact rank-sum test can give with n and m values:
    2 / C(n + m, n) — complete separation, the most extreme of the C(n + m, n) equally likely
    rankings under H0, counted at both tails. n = m = 3 gives 0.1: with three seeds a side no
    difference can be significant at 0.05, however large."""
    m = n if m is None else m
    if n < 1 or m < 1:
        raise ValueError("both samples need at least one value")
    return min(1.0, 2.0 / math.comb(n + m, n))


def vargha_delaney_a(a: Sequence[float | None], b: Sequence[float | None]) -> float | None:
    """Vargha–Delaney A₁₂ = P(X > Y) + ½ P(X = Y) for X from ``a`` and Y from ``b``, over all pairs
    of finite values (Vargha & Delaney 2000). 0.5: no effect; 1 or 0: every a above (below) every b.
    Every metric here is lower-is-better, so ``vargha_delaney_a(b, a)`` is "the chance that a beats b".
    None when a side has no finite value."""
    x, y = np.array(_finite(a)), np.array(_finite(b))
    if len(x) == 0 or len(y) == 0:
        return None
    greater = (x[:, None] > y[None, :]).sum()
    ties = (x[:, None] == y[None, :]).sum()
    return float((greater + 0.5 * ties) / (len(x) * len(y)))


def a_magnitude(a12: float | None) -> str:
    """Vargha & Delaney's labels for |A − ½|: negligible (< 0.06), small (< 0.14), medium (< 0.21), large."""
    if a12 is None:
        return "—"
    d = abs(a12 - 0.5)
    return "negligible" if d < 0.06 else "small" if d < 0.14 else "medium" if d < 0.21 else "large"


def _u_counts(n: int, m: int) -> np.ndarray:
    """How many of the C(n + m, n) equally likely rankings give each Mann–Whitney U = 0 … n·m (the
    coefficients of the Gaussian binomial [n + m choose n]_q): c(i, j)[u] = c(i − 1, j)[u − j] +
    c(i, j − 1)[u]."""
    row = [np.ones(1) for _ in range(m + 1)]  # i = 0: U = 0 whatever j
    for i in range(1, n + 1):
        new = [np.ones(1)]  # j = 0: U = 0
        for j in range(1, m + 1):
            c = np.zeros(i * j + 1)
            c[j:j + len(row[j])] += row[j]  # the largest value is a's: it beats all j of b
            c[:len(new[j - 1])] += new[j - 1]  # the largest value is b's
            new.append(c)
        row = new
    return row[m]


EXACT_MAX = 2500  # n·m up to which the interval's rank uses the exact U distribution (else normal)


def hodges_lehmann(a: Sequence[float | None], b: Sequence[float | None], confidence: float = 0.95) -> dict:
    """The Hodges–Lehmann shift of a against b — the median of the n·m differences aᵢ − bⱼ — with
    the distribution-free interval that inverts the rank-sum test (Lehmann 1975, ch. 2; Hollander &
    Wolfe, "Nonparametric statistical methods", §4.3): [d₍ₖ₎, d₍ₙₘ₊₁₋ₖ₎] of the sorted differences,
    k the largest rank with P(U ≤ k − 1) ≤ (1 − confidence)/2 under H0. With few seeds no k reaches
    the asked confidence: then k = 1 (the whole range) and ``confidence`` says the level it has
    (1 − 2/C(n + m, n); 0.9 at three a side). Exact U distribution up to n·m = ``EXACT_MAX``, normal
    beyond. None entries when a side has no finite value."""
    x, y = np.array(_finite(a)), np.array(_finite(b))
    if len(x) == 0 or len(y) == 0:
        return {"estimate": None, "low": None, "high": None, "confidence": None}
    d = np.sort((x[:, None] - y[None, :]).ravel())
    nm = len(d)
    tail = (1.0 - confidence) / 2.0
    if nm <= EXACT_MAX:
        cdf = np.cumsum(_u_counts(len(x), len(y))) / math.comb(len(x) + len(y), len(x))
        k = int(np.searchsorted(cdf, tail, side="right"))  # the number of u with P(U ≤ u) ≤ tail
        k = max(k, 1)
        level = 1.0 - 2.0 * float(cdf[k - 1])
    else:
        from scipy import stats

        mean, sd = nm / 2.0, math.sqrt(len(x) * len(y) * (len(x) + len(y) + 1) / 12.0)
        k = max(1, int(math.floor(mean - stats.norm.ppf(1.0 - tail) * sd)))
        level = 1.0 - 2.0 * float(stats.norm.cdf((k - 1 + 0.5 - mean) / sd))
    return {"estimate": float(np.median(d)), "low": float(d[k - 1]), "high": float(d[nm - k]),
            "confidence": min(level, 1.0)}


def few_seeds_warning(n: int, m: int, alpha: float = 0.05) -> str | None:
    """A warning where n and m values are too few for the rank-sum test to show anything at
    ``alpha``: the smallest p they allow is above it."""
    if n < 1 or m < 1:
        return "no values on one side"
    floor = min_ranksum_pvalue(n, m)
    if floor > alpha:
        return (f"n = {n} and {m}: the smallest possible p is {floor:.3g} > {alpha:g}, so no difference can be "
                f"significant; read A and the interval")
    return None


def compare_samples(a: Sequence[float | None], b: Sequence[float | None]) -> dict:
    """Everything a table cell says about a against b (lower is better): the rank-sum p-value, the
    smallest p these sample sizes allow and a warning when that is above 0.05, A = P(a < b) + ½ P(a =
    b) (= A₁₂(b, a)) with its magnitude, and the median difference a − b with the Hodges–Lehmann
    shift and its 95 % interval (``hodges_lehmann``; ``confidence`` is the level it reaches)."""
    x, y = _finite(a), _finite(b)
    a_lower = vargha_delaney_a(y, x)
    hl = hodges_lehmann(x, y)
    diff = float(np.median(x) - np.median(y)) if x and y else None
    return {
        "p": ranksum_pvalue(x, y),
        "n": [len(x), len(y)],
        "min_p": min_ranksum_pvalue(len(x), len(y)) if x and y else None,
        "warning": few_seeds_warning(len(x), len(y)),
        "a_lower": a_lower,
        "magnitude": a_magnitude(a_lower),
        "median_diff": {"diff": diff, "hl": hl["estimate"], "low": hl["low"], "high": hl["high"],
                        "confidence": hl["confidence"]},
    }


# -- three or more tuners: Kruskal–Wallis, Dunn, Holm; across problems: Friedman, Nemenyi's CD ---


def holm(pvalues: Sequence[float]) -> list[float]:
    """Holm's step-down adjustment (Holm 1979): the i-th smallest of m p-values becomes
    max over j ≤ i of min(1, (m − j + 1)·p₍ⱼ₎); returned in the given order."""
    m = len(pvalues)
    order = sorted(range(m), key=lambda i: pvalues[i])
    out = [0.0] * m
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * float(pvalues[i])))
        out[i] = running
    return out


def kruskal_dunn(samples: dict[str, Sequence[float | None]]) -> dict | None:
    """Kruskal–Wallis H over three or more samples (scipy, tie-corrected) and Dunn's (1964) pairwise
    z on the pooled mid-ranks, z = (R̄ᵢ − R̄ⱼ) / √((N(N + 1)/12 − Σ(t³ − t)/(12(N − 1)))(1/nᵢ + 1/nⱼ)),
    two-sided normal p, Holm-adjusted over all pairs (``p_holm``). None with fewer than three
    samples of at least one value, or when every value is equal."""
    from scipy import stats

    data = {k: _finite(v) for k, v in samples.items()}
    data = {k: v for k, v in data.items() if v}
    pooled = [x for v in data.values() for x in v]
    if len(data) < 3 or len(set(pooled)) < 2:
        return None
    h, p = stats.kruskal(*data.values())
    ranks = stats.rankdata(pooled)
    n_total = len(pooled)
    _, ties = np.unique(pooled, return_counts=True)
    spread = n_total * (n_total + 1) / 12.0 - float((ties ** 3 - ties).sum()) / (12.0 * (n_total - 1))
    mean_rank, start = {}, 0
    for k, v in data.items():
        mean_rank[k] = float(ranks[start:start + len(v)].mean())
        start += len(v)
    pairs: list[dict[str, Any]] = []
    for a, b in combinations(sorted(data), 2):
        z = (mean_rank[a] - mean_rank[b]) / math.sqrt(spread * (1 / len(data[a]) + 1 / len(data[b])))
        pairs.append({"a": a, "b": b, "z": float(z), "p": float(2 * stats.norm.sf(abs(z)))})
    for pair, adj in zip(pairs, holm([q["p"] for q in pairs]), strict=True):
        pair["p_holm"] = adj
    return {"h": float(h), "p": float(p), "df": len(data) - 1, "n": {k: len(v) for k, v in data.items()},
            "mean_ranks": mean_rank, "dunn": pairs}


def nemenyi_cd(k: int, n_blocks: int, alpha: float = 0.05) -> float:
    """The critical difference of mean ranks of k treatments over N blocks (Nemenyi; Demšar 2006,
    §3.2.2): q_α √(k(k + 1)/(6N)), q_α the studentized range quantile over √2 (Demšar's table:
    1.960, 2.343, 2.569, 2.728 for k = 2 … 5 at α = 0.05)."""
    from scipy import stats

    q = float(stats.studentized_range.ppf(1.0 - alpha, k, np.inf)) / math.sqrt(2.0)
    return q * math.sqrt(k * (k + 1) / (6.0 * n_blocks))


def friedman(table: Sequence[Sequence[float]], names: Sequence[str], alpha: float = 0.05) -> dict | None:
    """The Friedman test of k treatments (``names``, the columns) over N blocks (the rows; problems
    here), lower values ranked first: mid-ranks within each block, χ²_F = 12/(N k (k + 1)) Σ R_j² −
    3 N (k + 1) divided by the tie correction 1 − Σ(t³ − t)/(N(k³ − k)) (as scipy's
    friedmanchisquare, which needs k ≥ 3; here k ≥ 2), df = k − 1; the mean ranks, Nemenyi's critical
    difference and the cliques of a CD diagram: maximal runs of treatments, in rank order, whose mean
    ranks differ by less than the CD (Demšar 2006). None with fewer than two blocks or treatments."""
    from scipy import stats

    v = np.asarray(table, dtype=float)
    if v.ndim != 2 or v.shape[0] < 2 or v.shape[1] < 2:
        return None
    n, k = v.shape
    ranks = np.vstack([stats.rankdata(row) for row in v])
    r = ranks.sum(axis=0)
    chi2 = 12.0 / (n * k * (k + 1)) * float((r ** 2).sum()) - 3.0 * n * (k + 1)
    ties = sum(float((c ** 3 - c).sum()) for c in (np.unique(row, return_counts=True)[1] for row in v))
    correction = 1.0 - ties / (n * (k ** 3 - k))
    chi2 = chi2 / correction if correction > 0 else 0.0
    mean_ranks = {name: float(x) for name, x in zip(names, ranks.mean(axis=0), strict=True)}
    cd = nemenyi_cd(k, n, alpha)
    order = sorted(mean_ranks, key=lambda t: mean_ranks[t])
    cliques: list[list[str]] = []
    for i, first in enumerate(order):
        run = [t for t in order[i:] if mean_ranks[t] - mean_ranks[first] < cd]
        if len(run) > 1 and not any(set(run) <= set(c) for c in cliques):
            cliques.append(run)
    return {"chi2": float(chi2), "df": k - 1, "p": float(stats.chi2.sf(chi2, k - 1)) if correction > 0 else 1.0,
            "n_blocks": n, "k": k, "mean_ranks": mean_ranks, "cd": cd, "alpha": alpha, "cliques": cliques}


# -- anytime performance (COCO, IOHprofiler): fixed-target hits, ECDF, expected running time -----


def relative_targets(j_best: float, exponents: Sequence[int] = (1, 2, 3, 4)) -> list[float]:
    """Targets J_best·(1 + 10⁻ᵏ) relative to the best J any compared run found (k = 1 … 4: within
    10 %, 1 %, 0.1 %, 0.01 % of it); for a J_best ≤ 0, J_best + 10⁻ᵏ·|J_best| (or 10⁻ᵏ at 0)."""
    scale = abs(j_best) if j_best != 0 else 1.0
    return [float(j_best + scale * 10.0 ** -k) for k in exponents]


def first_hit(evaluations: Sequence[float], best: Sequence[float | None], target: float) -> float | None:
    """The evaluations a run had spent when its best J so far first reached ``target`` (J ≤ target),
    read at the end of each iteration; None when it never did."""
    for e, b in zip(evaluations, best, strict=False):
        if b is not None and math.isfinite(b) and b <= target:
            return float(e)
    return None


def expected_running_time(hits: Sequence[float | None], spent: Sequence[float]) -> float | None:
    """ERT to a target (Hansen et al., COCO; Auger & Hansen 2005): the evaluations all runs spent —
    a successful run until its hit, an unsuccessful one its whole budget — over the number of
    successful runs. None when no run reached the target."""
    successes = sum(h is not None for h in hits)
    if successes == 0:
        return None
    used = sum(h if h is not None else s for h, s in zip(hits, spent, strict=True))
    return float(used) / successes


def fixed_target_ecdf(hits: Sequence[Sequence[float | None]], grid: Sequence[float]) -> list[float]:
    """The fixed-target ECDF: at each evaluation count of ``grid``, the fraction of (run, target)
    pairs whose target the run had reached (``hits[run][target]`` its ``first_hit``)."""
    pairs = [h for run in hits for h in run]
    if not pairs:
        return [0.0 for _ in grid]
    return [sum(h is not None and h <= x for h in pairs) / len(pairs) for x in grid]
