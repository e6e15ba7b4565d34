"""quadtune.stats against values worked out by hand."""

from __future__ import annotations

import pytest

from quadtune.stats import (
    a_magnitude,
    compare_samples,
    median_difference_ci,
    min_ranksum_pvalue,
    ranksum_pvalue,
    vargha_delaney_a,
)


def test_smallest_exact_ranksum_pvalue():
    # 2 / C(2n, n): C(6, 3) = 20, C(10, 5) = 252, C(20, 10) = 184756; unequal sizes C(5, 2) = 10
    assert min_ranksum_pvalue(3) == pytest.approx(0.1)
    assert min_ranksum_pvalue(5) == pytest.approx(2 / 252)
    assert min_ranksum_pvalue(10) == pytest.approx(2 / 184756)
    assert min_ranksum_pvalue(2, 3) == pytest.approx(0.2)
    assert min_ranksum_pvalue(1) == 1.0  # 2 / C(2, 1) = 1: one value a side says nothing
    assert min_ranksum_pvalue(3) >= 0.05 > min_ranksum_pvalue(4)  # 2/70 = 0.029: four seeds a side can reach 0.05
    with pytest.raises(ValueError):
        min_ranksum_pvalue(0)

def test_complete_separation_gives_exactly_the_smallest_pvalue():
    """scipy's exact two-sided test on fully separated samples reaches the bound and no further."""
    assert ranksum_pvalue([1.0, 2.0, 3.0], [4.0, 5.0, 6.0]) == pytest.approx(0.1)
    assert ranksum_pvalue([1, 2, 3, 4, 5], [6, 7, 8, 9, 10]) == pytest.approx(2 / 252)

def test_vargha_delaney_a():
    # pairs (a_i, b_j), 9 of them: a > b once (3 > 2), ties twice (2 = 2, 3 = 3) → (1 + ½·2) / 9
    assert vargha_delaney_a([1, 2, 3], [2, 3, 4]) == pytest.approx(2 / 9)
    assert vargha_delaney_a([4, 5], [1, 2]) == 1.0 and vargha_delaney_a([1, 2], [4, 5]) == 0.0
    assert vargha_delaney_a([1, 1], [1, 1]) == 0.5
    assert vargha_delaney_a([1, None, float("nan")], [0]) == 1.0  # only finite values count
    assert vargha_delaney_a([None], [1]) is None
    assert [a_magnitude(v) for v in (0.5, 0.53, 0.6, 0.7, 0.75, 0.25, None)] == [
        "negligible", "negligible", "small", "medium", "large", "large", "—"]

def test_median_difference_with_a_seeded_bootstrap():
    same = median_difference_ci([2, 2, 2], [1, 1, 1])
    assert same == {"diff": 1.0, "low": 1.0, "high": 1.0}  # no spread, no interval
    a, b = [1, 2, 3, 4, 5], [11, 12, 13, 14, 15]
    ci = median_difference_ci(a, b, seed=3)
    assert ci["diff"] == -10.0 and ci["low"] <= -10.0 <= ci["high"] < 0  # resampled medians stay within ±2
    assert ci["low"] >= -14 and ci["high"] <= -6
    assert median_difference_ci(a, b, seed=3) == ci  # same seed, same interval
    assert median_difference_ci([], b) == {"diff": None, "low": None, "high": None}

def test_compare_samples_says_what_the_test_can():
    c = compare_samples([1.0, 2.0, None], [3.0, 4.0, 5.0])
    assert c["n"] == [2, 3] and c["min_p"] == pytest.approx(0.2)
    assert c["p"] == pytest.approx(0.2)  # fully separated: the bound itself
    assert c["a_lower"] == 1.0 and c["magnitude"] == "large"  # every a below every b
    assert c["median_diff"]["diff"] == pytest.approx(1.5 - 4.0)
    assert compare_samples([], [1.0])["min_p"] is None
