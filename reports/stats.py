"""Medians, interquartile ranges and the tuned-versus-default test with Holm's correction.

Holm's step-down adjustment is a few lines; statsmodels (``multipletests(method="holm")``) would
be the only reason to add that package, so it is written here and tested against a hand
computation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats

ALPHA = 0.05


@dataclass(frozen=True)
class Summary:
    median: float
    q25: float
    q75: float
    n: int


@dataclass(frozen=True)
class Comparison:
    statistic: float  # Wilcoxon rank-sum z of tuned against default (positive: tuned larger)
    p: float  # two-sided p-value
    p_holm: float  # Holm-adjusted within its family (set by ``compare_all``)
    verdict: str  # "tuned", "default" (the significantly better one) or "none"


def summary(values) -> Summary:
    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values)]
    if not len(values):
        return Summary(np.nan, np.nan, np.nan, 0)
    q25, median, q75 = np.percentile(values, [25, 50, 75])
    return Summary(float(median), float(q25), float(q75), len(values))


def holm(pvalues) -> np.ndarray:
    """Holm (1979) step-down adjusted p-values; NaN entries are left out of the family."""
    p = np.asarray(pvalues, dtype=float)
    adjusted = np.full_like(p, np.nan)
    finite = np.flatnonzero(np.isfinite(p))
    order = finite[np.argsort(p[finite], kind="stable")]
    m = len(order)
    running = 0.0
    for rank, index in enumerate(order):
        running = max(running, (m - rank) * p[index])  # monotone step-down
        adjusted[index] = min(1.0, running)
    return adjusted


def ranksum(tuned, default) -> tuple[float, float]:
    """Two-sided Wilcoxon rank-sum test (scipy); NaN when either sample is empty or both are
    constant and equal (no evidence either way)."""
    tuned = np.asarray(tuned, dtype=float)
    default = np.asarray(default, dtype=float)
    tuned, default = tuned[np.isfinite(tuned)], default[np.isfinite(default)]
    if not len(tuned) or not len(default):
        return np.nan, np.nan
    if np.ptp(np.concatenate([tuned, default])) == 0:
        return 0.0, 1.0
    result = stats.ranksums(tuned, default)
    return float(result.statistic), float(result.pvalue)


def compare_all(pairs, larger_is_better: bool = True) -> list[Comparison]:
    """Test each (tuned, default) sample pair and Holm-correct over the whole family."""
    tests = [ranksum(tuned, default) for tuned, default in pairs]
    adjusted = holm([p for _, p in tests])
    out = []
    for (z, p), p_holm in zip(tests, adjusted):
        verdict = "none"
        if np.isfinite(p_holm) and p_holm < ALPHA and z != 0:
            verdict = "tuned" if (z > 0) == larger_is_better else "default"
        out.append(Comparison(z, p, float(p_holm), verdict))
    return out
