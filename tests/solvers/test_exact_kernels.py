"""The BOA* kernel's building blocks against the plain versions they replace: the open-list
insertion with its shortcuts (boa.open_insert2 against open_lists.open_insert), the staircase
test (boa.staircase_dominated against staircase.dominated), and the heap with keys in heap
order (heap.*2 against the per-node-key heap): same results, same arrays, same order of ties."""

from __future__ import annotations

import numpy as np
import pytest

from flyover.solvers.exact import heap as H
from flyover.solvers.exact.boa import open_insert2, staircase_dominated
from flyover.solvers.exact.open_lists import open_insert
from flyover.solvers.exact.search_state import N_COUNTERS, OPOOL_USED
from flyover.solvers.exact.staircase import dominated


def _open_state(nodes, pool):
    c = np.zeros(N_COUNTERS, dtype=np.int64)
    c[OPOOL_USED] = 0
    return (
        np.zeros((pool, 2)),
        np.full(pool, -1, dtype=np.int64),
        np.zeros(nodes, dtype=np.int64),
        np.zeros(nodes, dtype=np.int64),
        np.zeros(nodes, dtype=np.int64),
        c,
    )


@pytest.mark.parametrize("seed", range(6))
def test_open_insert2_leaves_the_segments_open_insert_leaves(seed):
    rng = np.random.default_rng(seed)
    nodes, steps = 5, 4000
    a_state, b_state = _open_state(nodes, 1 << 16), _open_state(nodes, 1 << 16)
    # small integer grids make ties (equal first or second coordinates) frequent
    values = rng.integers(0, 12 if seed % 2 else 200, size=(steps, 2)).astype(float)
    for step, (a, b) in enumerate(values):
        node = int(rng.integers(nodes))
        r1 = open_insert(*a_state[:5], a_state[5], node, a, b, step)
        r2 = open_insert2(*b_state[:5], b_state[5], node, a, b, step)
        assert r1 == r2
        for n in range(nodes):
            pa, pb = a_state, b_state
            sa, sb = slice(pa[2][n], pa[2][n] + pa[3][n]), slice(pb[2][n], pb[2][n] + pb[3][n])
            assert np.array_equal(pa[0][sa], pb[0][sb]) and np.array_equal(pa[1][sa], pb[1][sb])
        if rng.random() < 0.05:  # pop a node's first label, as the search does
            for st in (a_state, b_state):
                if st[3][node] > 0:
                    st[2][node] += 1
                    st[4][node] -= 1
                    st[3][node] -= 1


@pytest.mark.parametrize("seed", range(4))
def test_staircase_dominated_agrees_with_dominated(seed):
    rng = np.random.default_rng(seed)
    for size in (0, 1, 2, 3, 7, 64, 200):
        a = np.sort(rng.choice(1000, size=size, replace=False)).astype(float)
        b = np.sort(rng.choice(1000, size=size, replace=False))[::-1].astype(float)
        pool = np.zeros((size + 3, 2))
        pool[3:, 0], pool[3:, 1] = a, b
        fstart, fsize = np.array([3]), np.array([size])
        for qa, qb in rng.integers(-5, 1005, size=(300, 2)).astype(float):
            assert staircase_dominated(pool, 3, size, qa, qb) == dominated(pool, fstart, fsize, 0, qa, qb)
        for i in range(size):  # the staircase's own points, and their coordinates crossed
            for qa, qb in ((a[i], b[i]), (a[i], b[0]), (a[-1], b[i]), (a[i] - 0.5, b[i])):
                assert staircase_dominated(pool, 3, size, qa, qb) == dominated(pool, fstart, fsize, 0, qa, qb)


def test_heap_with_keys_in_heap_order_pops_as_the_node_key_heap():
    rng = np.random.default_rng(3)
    n = 300
    node_keys = np.zeros((n, 2))
    heap_a, pos_a = np.zeros(n, dtype=np.int64), np.full(n, -1, dtype=np.int64)
    heap_b, pos_b, hkeys = np.zeros(n, dtype=np.int64), np.full(n, -1, dtype=np.int64), np.zeros((n, 2))
    size_a = size_b = 0
    for _ in range(20000):
        op = rng.random()
        if op < 0.55:  # push a node or lower its key (integer keys: many ties)
            node = int(rng.integers(n))
            k = rng.integers(0, 30, size=2).astype(float)
            if pos_a[node] >= 0:
                old = node_keys[node]
                if not (k[0] < old[0] or (k[0] == old[0] and k[1] < old[1])):
                    continue
            node_keys[node] = k
            size_a = H.push_or_lower(heap_a, pos_a, node_keys, node, size_a)
            size_b = H.push_or_lower2(heap_b, pos_b, hkeys, node, k[0], k[1], size_b)
        elif op < 0.8 and size_a > 0:  # the top's key rises
            node = heap_a[0]
            k = node_keys[node] + rng.integers(0, 5, size=2)
            node_keys[node] = k
            H.sift_down(heap_a, pos_a, node_keys, 0, size_a)
            H.raise_top2(heap_b, pos_b, hkeys, k[0], k[1], size_b)
        elif size_a > 0:
            size_a = H.pop_top(heap_a, pos_a, node_keys, size_a)
            size_b = H.pop_top2(heap_b, pos_b, hkeys, size_b)
        assert size_a == size_b
        assert np.array_equal(heap_a[:size_a], heap_b[:size_b])
        assert np.array_equal(pos_a, pos_b)
        assert np.array_equal(node_keys[heap_a[:size_a]], hkeys[:size_b])
