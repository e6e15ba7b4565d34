"""Statistics over seeds: summaries and the rank-sum test between two tuners."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy import stats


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
    return float(stats.mannwhitneyu(x, y, alternative="two-sided").pvalue)
