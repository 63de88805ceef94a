"""Holm's correction, the rank-sum wrapper and the median/IQR summary against hand computations."""

import numpy as np
import pytest
from scipy import stats as scipy_stats

from flyover.reports.stats import compare_all, holm, ranksum, summary


def test_holm_matches_a_hand_computation():
    # p sorted: 0.01 (x4 = 0.04), 0.02 (x3 = 0.06), 0.03 (x2 = 0.06), 0.04 (x1 = 0.04 -> 0.06 monotone)
    adjusted = holm([0.03, 0.01, 0.04, 0.02])
    assert adjusted == pytest.approx([0.06, 0.04, 0.06, 0.06])


def test_holm_caps_at_one_and_skips_nan():
    adjusted = holm([0.5, np.nan, 0.4])
    assert adjusted[0] == pytest.approx(0.8) and adjusted[2] == pytest.approx(0.8)
    assert np.isnan(adjusted[1])
    assert holm([0.9, 0.8]).tolist() == [1.0, 1.0]


def test_ranksum_is_scipys_and_handles_ties_and_empty():
    tuned, default = [5.0, 6, 7, 8, 9], [1.0, 2, 3, 4, 5.5]
    z, p = ranksum(tuned, default)
    assert (z, p) == pytest.approx(tuple(scipy_stats.ranksums(tuned, default)))
    assert ranksum([1, 1], [1, 1]) == (0.0, 1.0)
    assert np.isnan(ranksum([], [1.0])[1])


def test_compare_all_names_the_better_variant_after_correction():
    rng = np.random.default_rng(0)
    strong = (rng.normal(10, 0.1, 12), rng.normal(0, 0.1, 12))
    weak = (rng.normal(0, 1, 3), rng.normal(0, 1, 3))
    better, unclear = compare_all([strong, weak])
    assert better.verdict == "tuned" and unclear.verdict == "none"
    assert better.p_holm == pytest.approx(min(1, 2 * min(better.p, unclear.p)))
    (worse,) = compare_all([strong], larger_is_better=False)
    assert worse.verdict == "default"


def test_summary_median_and_quartiles():
    s = summary([4, 1, 3, 2, np.nan])
    assert (s.median, s.q25, s.q75, s.n) == (2.5, 1.75, 3.25, 4)
    assert summary([]).n == 0
