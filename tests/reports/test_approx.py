"""Table II against a (1+ε)-approximate reference: the interval given for the true HV % holds
(checked against the exact front of a synthetic instance) and the table says what it measures."""

import numpy as np
import pytest

from flyover.pipeline.records import InstanceEntry, ReferenceEntry
from flyover.pipeline.stages.report import Run, Study, instance_rows, score
from flyover.reports.scoring import exact_box, hv_percent, hv_true_factor
from flyover.reports.tables import table_two, table_two_csv, table_two_markdown
from flyover.solvers.emo.checkpoint import Checkpoint
from flyover.solvers.indicators import nondominated

IDEAL = np.array([10.0, 100.0, 1.0])
PAYOFF_NADIR = np.array([40.0, 600.0, 9.0])


def exact_front(seed=0, n=400) -> np.ndarray:
    """Non-dominated points on a convex-ish surface inside the box."""
    rng = np.random.default_rng(seed)
    w = rng.dirichlet([1, 1, 1], size=n)
    F = IDEAL + (PAYOFF_NADIR - IDEAL) * 0.8 * (1 - np.sqrt(1 - w))
    return F[nondominated(F)]


def eps_cover(F: np.ndarray, eps: float) -> np.ndarray:
    """A subset of F that (1+eps)-dominates every point of F (greedy, in lexicographic order)."""
    chosen = []
    for p in F[np.lexsort(F.T[::-1])]:
        if not any(np.all(c <= (1 + eps) * p) for c in chosen):
            chosen.append(p)
    return np.array(chosen)


@pytest.mark.parametrize("eps", [0.01, 0.05, 0.2])
def test_the_true_hv_percent_lies_in_the_interval(eps):
    exact = exact_front()
    approx = eps_cover(exact, eps)
    assert len(approx) < len(exact)
    box = exact_box(IDEAL, PAYOFF_NADIR, approx, exact=False)
    factor = hv_true_factor(approx, eps, box)
    assert 0 < factor < 1
    rng = np.random.default_rng(1)
    for _ in range(5):
        run = exact[rng.choice(len(exact), 20, replace=False)] * rng.uniform(1.0, 1.05, (20, 3))
        measured, true = hv_percent(run, approx, box), hv_percent(run, exact, box)
        assert factor * measured <= true * (1 + 1e-12) and true <= measured * (1 + 1e-12)


def test_table_two_names_an_approximate_reference_and_bounds_the_median():
    exact = exact_front()
    approx = eps_cover(exact, 0.05)
    rng = np.random.default_rng(2)
    runs = [
        Run("nsga2", variant, "X", seed, 100, F, [], (Checkpoint(100, F),))
        for variant in ("tuned", "default")
        for seed in range(3)
        for F in [exact[rng.choice(len(exact), 15, replace=False)] * 1.02]
    ]
    reference = {"X": _entry(exact=False, eps=0.05, ideal=tuple(IDEAL), payoff_nadir=tuple(PAYOFF_NADIR))}
    instances = [InstanceEntry("X", "X.mat", "X-1", "X", "generated", None, 8, 1, 0)]
    study = Study(None, instances, reference, {"X": approx}, runs={"X": runs})
    scores = score(study)
    eps, factor = scores.approximate["X"]
    assert eps == 0.05 and factor == pytest.approx(
        hv_true_factor(approx, 0.05, exact_box(IDEAL, PAYOFF_NADIR, approx, False))
    )
    (row,) = table_two(
        instance_rows(study), ("nsga2",), scores.hv_percent, scores.igd_plus, {"X": False}, scores.approximate
    )
    markdown = table_two_markdown([row])
    median = row.hv_percent["tuned"].median
    assert f"(1+0.05)-approximate, ρ {factor:.3f}" in markdown  # the row's rho beside its reference
    assert f"true {factor * median:.1f}–{median:.1f}%" in markdown
    assert table_two_csv([row]).splitlines()[1].split(",")[-2:] == ["0.05", f"{factor:.6g}"]
    (plain,) = table_two(instance_rows(study), ("nsga2",), scores.hv_percent, scores.igd_plus, {"X": False})
    assert "supported" in table_two_markdown([plain]) and "true" not in table_two_markdown([plain])


def test_the_reference_table_names_method_and_eps():
    from types import SimpleNamespace

    from flyover.reports.readme import reference_table

    entries = {
        "A": _entry(exact=True, method="namoa*dr", points=231, seconds=0.5, note="exact"),
        "B": _entry(exact=False, method="approx", eps=0.01, points=101, seconds=6.0, note="n"),
        "C": _entry(exact=False, method="supported", points=21, seconds=60.0, note="s"),
    }
    study = SimpleNamespace(instances=[SimpleNamespace(name=n, label=n + "-1") for n in entries], reference=entries)
    rows = reference_table(study, {"B": (0.01, 0.9712), "C": (None, 0.93)})[2:]
    assert rows[0].startswith("| A-1 (A) | exact | namoa*dr | – | exact | 231 |")
    assert rows[1].startswith("| B-1 (B) | (1+ε)-approximate | approx | 0.01 | 0.971 | 101 |")
    assert rows[2].startswith("| C-1 (C) | supported | supported | – | 0.930 | 21 |")
    # no bound known (an old index without weighted optima): a dash, not a number
    assert reference_table(study)[4].startswith("| C-1 (C) | supported | supported | – | – | 21 |")


def _entry(**fields) -> ReferenceEntry:
    box = (0.0, 0.0, 0.0)
    defaults = dict(
        exact=True, method="namoa*dr", eps=None, note="", points=1, ideal=box, payoff_nadir=box, seconds=0.0
    )
    return ReferenceEntry(**{**defaults, **fields})
