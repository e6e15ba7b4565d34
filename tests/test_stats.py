"""quadtune.stats against values worked out by hand and against scipy."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats as sps

from quadtune.stats import (
    _u_counts,
    a_magnitude,
    compare_samples,
    few_seeds_warning,
    friedman,
    hodges_lehmann,
    holm,
    kruskal_dunn,
    min_ranksum_pvalue,
    nemenyi_cd,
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

def test_exact_u_distribution():
    # n = m = 2: the C(4, 2) = 6 rankings give U = 0, 1, 2, 2, 3, 4
    assert list(_u_counts(2, 2)) == [1, 1, 2, 1, 1]
    # n = m = 5: cumulative counts 1, 2, 4, 7, 12 (the two-sided 5 % critical U is 2), 252 in all
    c = _u_counts(5, 5)
    assert list(np.cumsum(c)[:5]) == [1, 2, 4, 7, 12] and c.sum() == math.comb(10, 5)
    assert _u_counts(3, 4).sum() == math.comb(7, 3) and list(_u_counts(3, 4)) == list(_u_counts(4, 3))


def test_hodges_lehmann_interval_by_hand():
    # n = m = 5: P(U <= 2) = 4/252 <= 0.025 < P(U <= 3) = 7/252, so k = 3: [d(3), d(23)] of the 25
    # differences, at 1 - 8/252 = 96.8 %
    a, b = [1.0, 2.0, 3.0, 4.0, 5.0], [11.0, 12.0, 13.0, 14.5, 15.0]
    d = sorted(x - y for x in a for y in b)
    hl = hodges_lehmann(a, b)
    assert hl["estimate"] == pytest.approx(float(np.median(d)))
    assert (hl["low"], hl["high"]) == (d[2], d[22]) and hl["confidence"] == pytest.approx(1 - 8 / 252)
    # n = m = 4: even P(U = 0) = 1/70 leaves P(U <= 1) = 2/70 > 0.025: the whole range at 1 - 2/70
    hl4 = hodges_lehmann([1, 2, 3, 4], [5, 6, 7, 8])
    assert (hl4["low"], hl4["high"], hl4["estimate"]) == (-7.0, -1.0, -4.0)
    assert hl4["confidence"] == pytest.approx(1 - 2 / 70)
    # three a side cannot reach 95 %: the range, at 1 - 2/20 = 90 %
    assert hodges_lehmann([1, 2, 3], [2, 3, 4])["confidence"] == pytest.approx(0.9)
    assert hodges_lehmann([], [1.0])["estimate"] is None
    # large samples: the normal approximation covers the true shift of 2
    rng = np.random.default_rng(1)
    x, y = rng.normal(2.0, 1.0, 60), rng.normal(0.0, 1.0, 60)
    big = hodges_lehmann(x, y)
    assert big["low"] < 2.0 < big["high"] and big["confidence"] == pytest.approx(0.95, abs=0.01)


def test_few_seeds_warning():
    assert "smallest possible p is 0.1" in few_seeds_warning(3, 3)
    assert few_seeds_warning(4, 4) is None  # 2/70 = 0.029 can reach 0.05


def test_holm_by_hand():
    # sorted 0.01, 0.03, 0.04 -> 3·0.01, max(0.03, 2·0.03), max(0.06, 1·0.04), back in the given order
    assert holm([0.01, 0.04, 0.03]) == pytest.approx([0.03, 0.06, 0.06])
    assert holm([0.5, 0.6]) == pytest.approx([1.0, 1.0]) and holm([]) == []


def test_kruskal_wallis_and_dunn():
    groups = {"a": [1.0, 2.0, 3.0], "b": [4.0, 5.0, 6.0], "c": [7.0, 8.0, 9.0]}
    kd = kruskal_dunn(groups)
    assert kd["h"] == pytest.approx(sps.kruskal(*groups.values()).statistic)
    assert kd["p"] == pytest.approx(sps.kruskal(*groups.values()).pvalue)
    # by hand: mean ranks 2, 5, 8; σ² = N(N + 1)/12 · (1/3 + 1/3) = 7.5 · 2/3 = 5
    ab = next(q for q in kd["dunn"] if (q["a"], q["b"]) == ("a", "b"))
    assert ab["z"] == pytest.approx(-3 / math.sqrt(5))
    assert ab["p"] == pytest.approx(2 * sps.norm.sf(3 / math.sqrt(5)))
    assert [q["p_holm"] for q in kd["dunn"]] == pytest.approx(holm([q["p"] for q in kd["dunn"]]))
    assert kruskal_dunn({"a": [1.0], "b": [2.0]}) is None  # two samples: the rank-sum test's job
    tied = kruskal_dunn({"a": [1.0, 1.0, 2.0], "b": [2.0, 3.0, 3.0], "c": [1.0, 3.0, 4.0]})
    assert tied["h"] == pytest.approx(sps.kruskal([1, 1, 2], [2, 3, 3], [1, 3, 4]).statistic)


def test_friedman_against_scipy_and_demsar():
    table = [[1.0, 2.0, 3.0, 4.0], [2.0, 1.0, 4.0, 3.0], [1.0, 3.0, 2.0, 4.0], [1.0, 2.0, 2.0, 3.0],
             [0.5, 0.7, 0.9, 0.6]]
    f = friedman(table, ["w", "x", "y", "z"])
    ref = sps.friedmanchisquare(*np.asarray(table).T)
    assert f["chi2"] == pytest.approx(ref.statistic) and f["p"] == pytest.approx(ref.pvalue)
    assert f["mean_ranks"]["w"] == pytest.approx((1 + 2 + 1 + 1 + 1) / 5)
    # Demšar 2006, Table 5(a): q_0.05 = 1.960, 2.343, 2.569, 2.728 for k = 2 … 5
    for k, q in ((2, 1.960), (3, 2.343), (4, 2.569), (5, 2.728)):
        assert nemenyi_cd(k, 6) == pytest.approx(q * math.sqrt(k * (k + 1) / 36), abs=2e-3)
    assert f["cd"] == pytest.approx(nemenyi_cd(4, 5))
    for clique in f["cliques"]:
        ranks = [f["mean_ranks"][t] for t in clique]
        assert max(ranks) - min(ranks) < f["cd"]
    two = friedman([[1.0, 2.0], [1.0, 2.0], [2.0, 1.0]], ["a", "b"])  # k = 2: scipy refuses, the formula holds
    assert two["chi2"] == pytest.approx(12 / (3 * 2 * 3) * (4 ** 2 + 5 ** 2) - 3 * 3 * 3)
    assert friedman([[1.0, 2.0]], ["a", "b"]) is None


def test_compare_samples_says_what_the_test_can():
    c = compare_samples([1.0, 2.0, None], [3.0, 4.0, 5.0])
    assert c["n"] == [2, 3] and c["min_p"] == pytest.approx(0.2)
    assert c["p"] == pytest.approx(0.2)  # fully separated: the bound itself
    assert c["a_lower"] == 1.0 and c["magnitude"] == "large"  # every a below every b
    assert c["median_diff"]["diff"] == pytest.approx(1.5 - 4.0)
    assert c["median_diff"]["hl"] == pytest.approx(-2.5)  # median of -2, -3, -4, -1, -2, -3
    assert (c["median_diff"]["low"], c["median_diff"]["high"]) == (-4.0, -1.0)
    assert "smallest possible p is 0.2" in c["warning"]
    assert compare_samples([], [1.0])["min_p"] is None
