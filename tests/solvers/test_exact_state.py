"""The resumable search state (search_state.py): in-place compaction of the segment pools, growth
from tiny capacities, and the guard on narrow closed-label indices."""

from __future__ import annotations

import numpy as np
import pytest

from flyover.solvers.exact import search_state as L
from flyover.solvers.exact.pareto import pareto_front
from tests.solvers.test_exact import TRIPLE


def random_segments(rng, nodes: int, width: int):
    """A pool of disjoint segments in random order with garbage between them, some empty."""
    size = rng.integers(0, 12, nodes)
    cap = size + rng.integers(0, 6, nodes)
    gaps = rng.integers(0, 5, nodes)
    order = rng.permutation(nodes)
    start = np.zeros(nodes, dtype=np.int64)
    used = 7  # garbage before the first segment
    for node in order:
        used += gaps[node]
        start[node] = used
        used += cap[node]
    rows = rng.random((used + 3, width))
    parents = rng.integers(-1, 10**6, used + 3).astype(np.int32)
    return rows, parents, start, size.astype(np.int64), cap.astype(np.int64)


@pytest.mark.parametrize("seed", range(5))
def test_compaction_in_place_keeps_every_segment(seed):
    rng = np.random.default_rng(seed)
    rows, parents, start, size, cap = random_segments(rng, 60, 3 + seed % 2 * 3)
    before = [(rows[s : s + n].copy(), parents[s : s + n].copy()) for s, n in zip(start, size)]
    old_cap = cap.copy()
    used = L.compact_segments(rows, parents, start, size, cap)
    assert used < len(rows)
    assert np.all(cap >= size) and np.all(cap <= np.maximum(old_cap, 0)) and np.all(cap[size == 0] == 0)
    spans = sorted((s, s + k) for s, k in zip(start, cap) if k > 0)
    assert all(a[1] <= b[0] for a, b in zip(spans, spans[1:])) and spans[-1][1] <= used
    for node, (r, p) in enumerate(before):
        s, n = start[node], size[node]
        assert np.array_equal(rows[s : s + n], r) and np.array_equal(parents[s : s + n], p)


def test_compaction_without_parents():
    rng = np.random.default_rng(9)
    rows, _, start, size, cap = random_segments(rng, 40, 2)
    before = [rows[s : s + n].copy() for s, n in zip(start, size)]
    L.compact_segments(rows, np.zeros(0, dtype=np.int64), start, size, cap)
    assert all(np.array_equal(rows[s : s + n], r) for s, n, r in zip(start, size, before))


@pytest.fixture(scope="module")
def t1_instance():
    from flyover.instances import load
    from tests.conftest import public_file

    return load(public_file("TestCase1_1"))


@pytest.mark.parametrize(
    "objs,eps", [(TRIPLE, 0.0), (TRIPLE, 0.01), (("length", "risk"), 0.0), (("length", "risk"), 0.05)]
)
def test_growth_from_tiny_capacities_changes_nothing(t1_instance, monkeypatch, objs, eps):
    method = "boa*" if len(objs) == 2 and eps == 0 else "auto"
    expected = pareto_front(t1_instance, objs, eps=eps, method=method)
    grown = []
    init, grow = L.SearchState.__init__, L.SearchState.grow

    def tiny(self, *args, **kwargs):
        init(self, *args, **dict(kwargs, closed_cap=8, sol_cap=2, pool_cap=64, open_cap=64))

    def counted(self, status, name="the search"):
        grown.append(status)
        grow(self, status, name)

    monkeypatch.setattr(L.SearchState, "__init__", tiny)
    monkeypatch.setattr(L.SearchState, "grow", counted)
    front = pareto_front(t1_instance, objs, eps=eps, method=method)
    assert {L.GROW_OPEN, L.GROW_CLOSED, L.GROW_SOLUTIONS, L.GROW_POOL} <= set(grown)
    assert np.array_equal(front.points(), expected.points())
    for key in ("labels_popped", "labels_expanded", "labels_generated"):
        assert front.stats[key] == expected.stats[key]


def test_narrow_parent_indices_refuse_to_overflow():
    state = L.SearchState(10, 3, 0, np.zeros(3), closed_cap=96, parents=np.int8)
    with pytest.raises(OverflowError, match="int8"):
        state.grow(L.GROW_CLOSED)  # 144 rows
    state = L.SearchState(10, 3, 0, np.zeros(3), closed_cap=64, parents=np.int8)
    state.grow(L.GROW_CLOSED)
    assert len(state.lparent) == 96 and state.lparent.dtype == np.int8


def test_a_graph_the_memory_cannot_hold_is_refused_before_it_is_built(monkeypatch):
    """The edge count (and so the bytes) is known from the cells' levels before any array of the
    graph exists: more than the memory available is one line naming both."""
    import flyover.solvers.exact.graph as graph
    from flyover.core.errors import InputError
    from flyover.solvers.exact.graph import StateGraph
    from tests.conftest import tiny_instance

    instance = tiny_instance(5, rows=6, cols=6, levels=5)
    built = StateGraph.build(instance)
    edges = len(built.target)
    monkeypatch.setattr(graph, "available_memory", lambda: edges * graph.BYTES_PER_EDGE - 1)
    with pytest.raises(InputError, match=rf"its state graph needs about .* GB \({edges:,} edges\), more than"):
        StateGraph.build(instance)
    monkeypatch.setattr(graph, "available_memory", lambda: edges * graph.BYTES_PER_EDGE)
    assert len(StateGraph.build(instance).target) == edges


def test_a_search_whose_labels_the_memory_cannot_hold_stops_in_one_line(monkeypatch):
    """The labels are not known before the search: each growth of its arrays is weighed against
    the memory available first, and one the memory cannot hold ends the search in one line naming
    the instance (a tri-objective search on a 250x250 grid passed 5 GB in minutes with no word)."""
    from flyover.core.errors import InputError
    from flyover.solvers.exact import search_state
    from flyover.solvers.exact.pareto import pareto_front
    from flyover.solvers.objectives import OBJECTIVES
    from tests.conftest import tiny_instance

    instance = tiny_instance(7, rows=9, cols=9, levels=6)
    monkeypatch.setattr(search_state, "LOWER_ROWS", 1)  # the lower-bound set grows within a tiny search
    roomy = pareto_front(instance, OBJECTIVES, eps=0.05)
    monkeypatch.setattr(search_state, "available_memory", lambda: 0)
    with pytest.raises(InputError, match=rf"^{instance.name}: the search holds .* GB of labels and wants .* more"):
        pareto_front(instance, OBJECTIVES, eps=0.05)
    monkeypatch.setattr(search_state, "available_memory", lambda: None)  # (unknown: no check)
    assert np.array_equal(pareto_front(instance, OBJECTIVES, eps=0.05).points(), roomy.points())


def test_a_growth_is_weighed_in_bytes_of_the_rows_it_adds(monkeypatch):
    from flyover.core.errors import InputError
    from flyover.solvers.exact import search_state as L

    state = L.SearchState(10, 3, 0, np.zeros(3), closed_cap=1000, parents=np.int32)
    added = 500 * (4 + 4)  # the closed labels grow by half: an int32 node and an int32 parent per row
    monkeypatch.setattr(L, "available_memory", lambda: added // 2 - 1)  # the first of the two arrays fails
    with pytest.raises(InputError, match="^T: the search holds"):
        state.grow(L.GROW_CLOSED, "T")
    monkeypatch.setattr(L, "available_memory", lambda: added // 2)
    state.grow(L.GROW_CLOSED, "T")
    assert len(state.lnode) == len(state.lparent) == 1500
