"""numba kernels of the flyover operators, on solvers.exact's state graph (graph.py's arrays):
a windowed weighted-sum Dijkstra between two states of the heading-augmented graph (``reroute``)
and the exact level profile of a fixed cell row (``altitude``). Both read a plain edge's cost as
the weight vector times the edge's (length, energy, risk), computed when the edge is relaxed, so
no per-weight array over all edges is ever built. Both return how many edges they relaxed."""

from __future__ import annotations

import numpy as np
from numba import njit

HEADINGS = 3  # as solvers.exact.graph: 0 entered the column, 1 moving north, 2 moving south


@njit(cache=True)
def _push(keys, nodes, size, key, node):
    if size == len(keys):
        bigger_keys, bigger_nodes = np.empty(2 * size, np.float64), np.empty(2 * size, np.int64)
        bigger_keys[:size], bigger_nodes[:size] = keys, nodes
        keys, nodes = bigger_keys, bigger_nodes
    i = size
    while i > 0:
        parent = (i - 1) >> 1
        if keys[parent] <= key:
            break
        keys[i], nodes[i] = keys[parent], nodes[parent]
        i = parent
    keys[i], nodes[i] = key, node
    return keys, nodes, size + 1


@njit(cache=True)
def _pop(keys, nodes, size):
    key, node = keys[0], nodes[0]
    size -= 1
    last_key, last_node = keys[size], nodes[size]
    i = 0
    while True:
        child = 2 * i + 1
        if child >= size:
            break
        if child + 1 < size and keys[child + 1] < keys[child]:
            child += 1
        if keys[child] < last_key:
            keys[i], nodes[i] = keys[child], nodes[child]
            i = child
        else:
            break
    if size > 0:
        keys[i], nodes[i] = last_key, last_node
    return key, node, size


@njit(cache=True)
def window_dijkstra(
    aug_indptr,
    aug_target,
    aug_edge,
    costs,
    weights,
    state_cell,
    state_level,
    rows,
    source,
    target_state,
    target_headings,
    row_lo,
    row_hi,
    col_lo,
    col_hi,
    level_lo,
    level_hi,
    dist,
    pred,
):
    """Least weighted path from augmented node ``source`` to state ``target_state`` arriving with
    a heading h where target_headings[h], through states with row in [row_lo, row_hi], column in
    [col_lo, col_hi] and level in [level_lo, level_hi] only. ``dist`` (all inf) and ``pred`` are
    scratch over all nodes; dist is all inf again on return. Returns (the nodes of the path, or an
    empty array; edges relaxed)."""
    keys, nodes = np.empty(256, np.float64), np.empty(256, np.int64)
    touched = np.empty(256, np.int64)
    n_touched, size, relaxed, found = 1, 0, 0, -1
    touched[0] = source
    dist[source] = 0.0
    pred[source] = -1
    keys, nodes, size = _push(keys, nodes, size, 0.0, source)
    while size > 0:
        key, u, size = _pop(keys, nodes, size)
        if key > dist[u]:
            continue
        if u // HEADINGS == target_state and target_headings[u % HEADINGS]:
            found = u
            break
        for e in range(aug_indptr[u], aug_indptr[u + 1]):
            v = aug_target[e]
            level = state_level[v // HEADINGS]
            if level < level_lo or level > level_hi:
                continue
            cell = state_cell[v // HEADINGS]
            row, col = cell % rows, cell // rows
            if row < row_lo or row > row_hi or col < col_lo or col > col_hi:
                continue
            relaxed += 1
            plain = aug_edge[e]
            d = key + weights[0] * costs[plain, 0] + weights[1] * costs[plain, 1] + weights[2] * costs[plain, 2]
            if d < dist[v]:
                if dist[v] == np.inf:
                    if n_touched == len(touched):
                        bigger = np.empty(2 * n_touched, np.int64)
                        bigger[:n_touched] = touched
                        touched = bigger
                    touched[n_touched] = v
                    n_touched += 1
                dist[v] = d
                pred[v] = u
                keys, nodes, size = _push(keys, nodes, size, d, v)
    count = 0
    if found >= 0:
        v = found
        while v >= 0:
            count += 1
            v = pred[v]
    path = np.empty(count, np.int64)
    v = found
    for i in range(count - 1, -1, -1):
        path[i] = v
        v = pred[v]
    for i in range(n_touched):
        dist[touched[i]] = np.inf
    return path, relaxed


@njit(cache=True)
def level_profile(indptr, target, costs, weights, state_cell, cell_offset, cells, first_state):
    """The states of the least weighted path over the fixed cell row ``cells`` (the first cell in
    state ``first_state``): a dynamic programme over the levels of each cell, O(steps x levels^2)
    edge reads. Returns (states, edges relaxed); states is empty if no level profile exists."""
    m = len(cells)
    width = 1
    for t in range(m):
        width = max(width, cell_offset[cells[t] + 1] - cell_offset[cells[t]])
    best = np.full((m, width), np.inf)
    back = np.full((m, width), -1, np.int64)
    best[0, first_state - cell_offset[cells[0]]] = 0.0
    relaxed = 0
    for t in range(m - 1):
        here, there = cells[t], cells[t + 1]
        base, next_base = cell_offset[here], cell_offset[there]
        for a in range(cell_offset[here + 1] - base):
            if best[t, a] == np.inf:
                continue
            e, e_end = indptr[base + a], indptr[base + a + 1]
            while e < e_end:  # a state's edges come in one block per target cell: skip the others
                s = target[e]
                if state_cell[s] != there:
                    e += cell_offset[state_cell[s] + 1] - cell_offset[state_cell[s]]
                    continue
                relaxed += 1
                d = best[t, a] + weights[0] * costs[e, 0] + weights[1] * costs[e, 1] + weights[2] * costs[e, 2]
                b = s - next_base
                if d < best[t + 1, b]:
                    best[t + 1, b] = d
                    back[t + 1, b] = a
                e += 1
    last = cells[m - 1]
    end = -1
    for b in range(cell_offset[last + 1] - cell_offset[last]):
        if best[m - 1, b] < np.inf and (end < 0 or best[m - 1, b] < best[m - 1, end]):
            end = b
    if end < 0:
        return np.empty(0, np.int64), relaxed
    states = np.empty(m, np.int64)
    b = end
    for t in range(m - 1, -1, -1):
        states[t] = cell_offset[cells[t]] + b
        b = back[t, b]
    return states, relaxed
