"""NAMOA*dr's and the apex search's cover across levels (namoa.covered_elsewhere): the offsets
against the evaluator's step costs, the fronts with and without the cover, and a planted bug."""

from __future__ import annotations

import numpy as np
import pytest

from flyover.instances.generator import generate
from flyover.solvers.exact import pareto
from flyover.solvers.exact.graph import LEVEL_OFFSET_DEPTH, StateGraph, level_offsets
from flyover.solvers.objectives import Objectives
from tests.conftest import tiny_instance

TRIPLE = ("length", "energy", "risk")


def test_offsets_are_the_largest_extra_step_cost_of_the_other_level():
    instance = tiny_instance(7, 4, 4, levels=8, obstacle_share=0.3)
    graph = StateGraph.build(instance)
    objectives = Objectives(instance)
    offsets = level_offsets(graph.indptr, graph.state_cell, graph.costs)
    checked = 0
    for s in range(graph.n_states):
        cell, level = int(graph.state_cell[s]), int(graph.state_level[s])
        targets = graph.target[graph.indptr[s] : graph.indptr[s + 1]]
        for d in range(1, LEVEL_OFFSET_DEPTH + 1):
            for side, other in ((0, level + d), (1, level - d)):
                row = offsets[s, 2 * (d - 1) + side]
                at = np.flatnonzero((graph.state_cell == cell) & (graph.state_level == other))
                if len(targets) == 0 or len(at) == 0:
                    assert np.all(row == np.inf)
                    continue
                to_cells, to_levels = graph.state_cell[targets], graph.state_level[targets]
                n = len(targets)
                here = objectives.step_costs(np.full(n, cell), to_cells, np.full(n, level), to_levels)
                there = objectives.step_costs(np.full(n, cell), to_cells, np.full(n, other), to_levels)
                most = (there - here).max(axis=0)
                assert np.all(row >= most) and np.allclose(row, most, rtol=0, atol=1e-8)
                checked += 1
    assert checked > 50


def _without_cover(monkeypatch):
    def no_offsets(indptr, state_cell, costs, depth=LEVEL_OFFSET_DEPTH):
        return np.full((len(indptr) - 1, 2 * depth, costs.shape[1]), np.inf)

    monkeypatch.setattr(pareto, "level_offsets", no_offsets)


def _points(front):
    return front.points(TRIPLE)


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("eps", [0.0, 0.02])
def test_the_cover_changes_no_front_and_expands_fewer_labels(seed, eps, monkeypatch):
    instance = generate(30, version=1, seed=seed)
    with_cover = pareto.pareto_front(instance, TRIPLE, eps=eps)
    _without_cover(monkeypatch)
    without = pareto.pareto_front(instance, TRIPLE, eps=eps)
    if eps == 0:
        np.testing.assert_array_equal(_points(with_cover), _points(without))
    else:  # the cover changes which pairs merge: check the guarantee against the exact front instead
        exact = _points(pareto.pareto_front(instance, TRIPLE))
        found = _points(with_cover)
        assert np.all(np.any(np.all(found[None, :, :] <= (1 + eps) * exact[:, None, :], axis=2), axis=1))
        lower = with_cover.lower
        assert np.all(np.any(np.all(lower[None, :, :] <= exact[:, None, :] * (1 + 1e-12), axis=2), axis=1))
    assert with_cover.stats["labels_expanded"] < without.stats["labels_expanded"]


def test_a_cover_with_offsets_too_small_loses_pareto_points(monkeypatch):
    """The planted bug: half the offsets (a label at another level covers too much)."""
    instance = generate(30, version=1, seed=0)
    exact = _points(pareto.pareto_front(instance, TRIPLE))
    true_offsets = pareto.level_offsets

    def halved(indptr, state_cell, costs, depth=LEVEL_OFFSET_DEPTH):
        return true_offsets(indptr, state_cell, costs, depth) * 0.5

    monkeypatch.setattr(pareto, "level_offsets", halved)
    wrong = _points(pareto.pareto_front(instance, TRIPLE))
    assert wrong.shape != exact.shape or not np.allclose(wrong, exact)
