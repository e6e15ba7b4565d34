"""Statistics over seeds: summaries, the rank-sum test between two tuners, what that test can
reach with so few seeds, and effect sizes (Vargha–Delaney A, median difference with a bootstrap
interval) to report beside p-values."""

from __future__ import annotations

import math
from collections.abc import Sequence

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


def median_difference_ci(
    a: Sequence[float | None], b: Sequence[float | None], confidence: float = 0.95, n_boot: int = 2000, seed: int = 0,
) -> dict[str, float | None]:
    """median(a) − median(b) with a percentile bootstrap interval: each side resampled with
    replacement on its own, ``n_boot`` times, from a generator seeded by ``seed`` (the same data
    always give the same interval). None entries when a side has no finite value."""
    x, y = np.array(_finite(a)), np.array(_finite(b))
    if len(x) == 0 or len(y) == 0:
        return {"diff": None, "low": None, "high": None}
    rng = np.random.default_rng(seed)
    bx = np.median(x[rng.integers(0, len(x), (n_boot, len(x)))], axis=1)
    by = np.median(y[rng.integers(0, len(y), (n_boot, len(y)))], axis=1)
    tail = (1.0 - confidence) / 2.0
    low, high = np.quantile(bx - by, [tail, 1.0 - tail])
    return {"diff": float(np.median(x) - np.median(y)), "low": float(low), "high": float(high)}


def compare_samples(a: Sequence[float | None], b: Sequence[float | None], seed: int = 0) -> dict:
    """Everything a table cell says about a against b (lower is better): the rank-sum p-value, the
    smallest p these sample sizes allow, A = P(a < b) + ½ P(a = b) (= A₁₂(b, a)) with its magnitude,
    and the median difference a − b with a seeded 95 % bootstrap interval."""
    x, y = _finite(a), _finite(b)
    a_lower = vargha_delaney_a(y, x)
    return {
        "p": ranksum_pvalue(x, y),
        "n": [len(x), len(y)],
        "min_p": min_ranksum_pvalue(len(x), len(y)) if x and y else None,
        "a_lower": a_lower,
        "magnitude": a_magnitude(a_lower),
        "median_diff": median_difference_ci(x, y, seed=seed),
    }
