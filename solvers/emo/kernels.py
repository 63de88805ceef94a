"""numba kernels of the flyover operators, on solvers.exact's state graph (graph.py's arrays):
the seeds' A* from the start to the goal with a consistent cell-graph bound, a windowed
weighted-sum Dijkstra between two states of the heading-augmented graph (``reroute``) and the
exact level profile of a fixed cell row (``altitude``). They read a state's edges from the plain
graph by (cell, move) blocks (:func:`move_blocks`), so a search touches only the levels it may
use, and a plain edge's cost as the weight vector times its (length, energy, risk), computed
when the edge is relaxed, so no per-weight array over all edges is ever built. The searches use
solvers.exact's indexed heap. Each returns how many edges it relaxed."""

from __future__ import annotations

import numpy as np
from numba import njit

from flyover.solvers.exact.heap import pop_top, push_or_lower

HEADINGS = 3  # as solvers.exact.graph: 0 entered the column, 1 moving north, 2 moving south
NORTH, SOUTH = 0, 1  # move numbers in instances.model.MOVES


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
def move_blocks(indptr, target, move, state_cell, cell_offset, n_moves):
    """The state graph's edge layout per cell: every state of cell c has the same edge list, one
    block per move m, holding an edge to every state (ascending level) of the cell the move enters.
    Returns (succ, block): succ[c, m] the cell entered (-1: no such edge), block[c, m] the position
    of that block in the list of each state of c."""
    n_cells = len(cell_offset) - 1
    succ = np.full((n_cells, n_moves), -1, np.int64)
    block = np.full((n_cells, n_moves), -1, np.int64)
    for c in range(n_cells):
        if cell_offset[c + 1] == cell_offset[c]:
            continue
        s = cell_offset[c]
        e = indptr[s]
        while e < indptr[s + 1]:
            d = state_cell[target[e]]
            succ[c, move[e]] = d
            block[c, move[e]] = e - indptr[s]
            e += cell_offset[d + 1] - cell_offset[d]
    return succ, block


@njit(cache=True)
def window_dijkstra(
    indptr,
    costs,
    weights,
    state_cell,
    state_level,
    cell_offset,
    succ,
    block,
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
    scratch,
):
    """Least weighted path from augmented node ``source`` (3 x state + heading) to state
    ``target_state`` arriving with a heading h where target_headings[h], through states with row
    in [row_lo, row_hi], column in [col_lo, col_hi] and level in [level_lo, level_hi] only. The
    edges of a node are read from the plain graph by (succ, block) of :func:`move_blocks`, only
    the levels inside the window, in the augmented graph's order (move, then level). ``dist``
    (all inf), ``pred`` and ``scratch`` (key, pos (all -1), heap, touched: the indexed heap of
    solvers.exact.heap) are over all augmented nodes and are reset on return. Returns (the nodes
    of the path, or an empty array; edges relaxed)."""
    key, pos, heap, touched = scratch
    n_touched, relaxed, found = 1, 0, -1
    touched[0] = source
    dist[source] = 0.0
    pred[source] = -1
    key[source, 0] = 0.0
    size = push_or_lower(heap, pos, key, source, 0)
    n_moves = succ.shape[1]
    while size > 0:
        u = heap[0]
        size = pop_top(heap, pos, key, size)
        du = dist[u]
        s, h = u // HEADINGS, u % HEADINGS
        if s == target_state and target_headings[h]:
            found = u
            break
        c = state_cell[s]
        for m in range(n_moves):
            d = succ[c, m]
            if d < 0 or (h == 1 and m == SOUTH) or (h == 2 and m == NORTH):
                continue
            row, col = d % rows, d // rows
            if row < row_lo or row > row_hi or col < col_lo or col > col_hi:
                continue
            first = cell_offset[d]
            low = state_level[first]
            b_lo = max(level_lo - low, 0)
            b_hi = min(level_hi - low, cell_offset[d + 1] - first - 1)
            heading_to = 1 if m == NORTH else (2 if m == SOUTH else 0)
            e0 = indptr[s] + block[c, m]
            for b in range(b_lo, b_hi + 1):
                relaxed += 1
                e = e0 + b
                v = HEADINGS * (first + b) + heading_to
                dv = du + weights[0] * costs[e, 0] + weights[1] * costs[e, 1] + weights[2] * costs[e, 2]
                if dv < dist[v]:
                    if dist[v] == np.inf:
                        touched[n_touched] = v
                        n_touched += 1
                    dist[v] = dv
                    pred[v] = u
                    key[v, 0] = dv
                    size = push_or_lower(heap, pos, key, v, size)
    return _finish(found, pred, dist, pos, touched, n_touched), relaxed


@njit(cache=True)
def _finish(found, pred, dist, pos, touched, n_touched):
    """The path to ``found`` (empty if -1) by ``pred``; the scratch reset for the next search."""
    count = 0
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
        pos[touched[i]] = -1
    return path


@njit(cache=True)
def level_profile(indptr, costs, weights, cell_offset, succ, block, cells, first_state, last_state):
    """The states of the least weighted path over the fixed cell row ``cells`` (the first cell in
    state ``first_state``; the last in ``last_state``, or free when it is -1): a dynamic programme
    over the levels of each cell, O(steps x levels^2) edge reads, each step reading the one block
    of edges between its two cells. Returns (states, edges relaxed); states is empty if no level
    profile exists."""
    m = len(cells)
    width = 1
    for t in range(m):
        width = max(width, cell_offset[cells[t] + 1] - cell_offset[cells[t]])
    best = np.full((m, width), np.inf)
    back = np.full((m, width), -1, np.int64)
    best[0, first_state - cell_offset[cells[0]]] = 0.0
    relaxed = 0
    w0, w1, w2 = weights[0], weights[1], weights[2]
    for t in range(m - 1):
        here, there = cells[t], cells[t + 1]
        base, n_there = cell_offset[here], cell_offset[there + 1] - cell_offset[there]
        offset = -1
        for k in range(succ.shape[1]):
            if succ[here, k] == there:
                offset = block[here, k]
        if offset < 0:
            return np.empty(0, np.int64), relaxed
        for a in range(cell_offset[here + 1] - base):
            da = best[t, a]
            if da == np.inf:
                continue
            e0 = indptr[base + a] + offset
            relaxed += n_there
            for b in range(n_there):
                e = e0 + b
                d = da + w0 * costs[e, 0] + w1 * costs[e, 1] + w2 * costs[e, 2]
                if d < best[t + 1, b]:
                    best[t + 1, b] = d
                    back[t + 1, b] = a
    last = cells[m - 1]
    end = -1
    if last_state >= 0:
        if best[m - 1, last_state - cell_offset[last]] < np.inf:
            end = last_state - cell_offset[last]
    else:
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


@njit(cache=True)
def move_minima(indptr, costs, cell_offset, succ, block):
    """least[c, m, k]: the least objective-k cost of any edge of move m out of cell c (inf where
    there is no such move), one pass over the edges."""
    n_cells, n_moves = succ.shape
    least = np.full((n_cells, n_moves, 3), np.inf)
    for c in range(n_cells):
        for m in range(n_moves):
            d = succ[c, m]
            if d < 0:
                continue
            n_there = cell_offset[d + 1] - cell_offset[d]
            for a in range(cell_offset[c + 1] - cell_offset[c]):
                e0 = indptr[cell_offset[c] + a] + block[c, m]
                for e in range(e0, e0 + n_there):
                    for k in range(3):
                        if costs[e, k] < least[c, m, k]:
                            least[c, m, k] = costs[e, k]
    return least


@njit(cache=True)
def cell_bound(least, succ, weights, goal_cell):
    """A lower bound on the weighted cost from each cell to the goal: the least weighted cost on
    the cell graph whose move m out of c costs sum_k weights[k] x least[c, m, k] (every state
    path maps onto a cell walk at most as costly), by a Dijkstra backwards from the goal. The
    bound is consistent: bound[c] <= weighted cost of any edge out of c + bound[its cell]."""
    n_cells, n_moves = succ.shape
    # predecessors of each cell (the cell graph reversed)
    count = np.zeros(n_cells + 1, np.int64)
    for c in range(n_cells):
        for m in range(n_moves):
            if succ[c, m] >= 0:
                count[succ[c, m] + 1] += 1
    for c in range(n_cells):
        count[c + 1] += count[c]
    fill = count[:-1].copy()
    source = np.empty(count[-1], np.int64)
    cost = np.empty(count[-1], np.float64)
    for c in range(n_cells):
        for m in range(n_moves):
            d = succ[c, m]
            if d >= 0:
                source[fill[d]] = c
                cost[fill[d]] = weights[0] * least[c, m, 0] + weights[1] * least[c, m, 1] + weights[2] * least[c, m, 2]
                fill[d] += 1
    bound = np.full(n_cells, np.inf)
    keys, nodes = np.empty(256, np.float64), np.empty(256, np.int64)
    size = 0
    bound[goal_cell] = 0.0
    keys, nodes, size = _push(keys, nodes, size, 0.0, goal_cell)
    while size > 0:
        key, u, size = _pop(keys, nodes, size)
        if key > bound[u]:
            continue
        for r in range(count[u], count[u + 1]):
            v = source[r]
            dv = key + cost[r]
            if dv < bound[v]:
                bound[v] = dv
                keys, nodes, size = _push(keys, nodes, size, dv, v)
    return bound


@njit(cache=True)
def astar(
    indptr, costs, weights, state_cell, cell_offset, succ, block, bound, to_goal, source, goal_cell, dist, pred, scratch
):
    """Least weighted path of the heading-augmented graph from node ``source`` to any state of
    ``goal_cell``: A* with the larger of two consistent bounds, the cell bound ``bound``
    (:func:`cell_bound`) and the weighted per-objective least costs ``to_goal`` (states x 3) of
    each state to the goal on the plain graph (walks allowed, so a bound too), expanding
    edges in the augmented graph's order; a node whose cost is lowered after it left the heap
    (only by rounding) goes back in. ``dist``, ``pred`` and ``scratch`` as in
    :func:`window_dijkstra`. Returns (the nodes of the path, edges relaxed)."""
    key, pos, heap, touched = scratch
    n_touched, relaxed, found = 1, 0, -1
    touched[0] = source
    dist[source] = 0.0
    pred[source] = -1
    key[source, 0] = bound[state_cell[source // HEADINGS]]
    w0, w1, w2 = weights[0], weights[1], weights[2]
    size = push_or_lower(heap, pos, key, source, 0)
    n_moves = succ.shape[1]
    while size > 0:
        u = heap[0]
        size = pop_top(heap, pos, key, size)
        s, h = u // HEADINGS, u % HEADINGS
        c = state_cell[s]
        du = dist[u]
        if c == goal_cell:
            found = u
            break
        for m in range(n_moves):
            d = succ[c, m]
            if d < 0 or (h == 1 and m == SOUTH) or (h == 2 and m == NORTH) or bound[d] == np.inf:
                continue
            first = cell_offset[d]
            heading_to = 1 if m == NORTH else (2 if m == SOUTH else 0)
            e0 = indptr[s] + block[c, m]
            for b in range(cell_offset[d + 1] - first):
                t = first + b
                hd = w0 * to_goal[t, 0] + w1 * to_goal[t, 1] + w2 * to_goal[t, 2]
                if hd == np.inf:
                    continue
                hd = max(hd, bound[d])
                relaxed += 1
                e = e0 + b
                v = HEADINGS * t + heading_to
                dv = du + w0 * costs[e, 0] + w1 * costs[e, 1] + w2 * costs[e, 2]
                if dv < dist[v]:
                    if dist[v] == np.inf:
                        touched[n_touched] = v
                        n_touched += 1
                    dist[v] = dv
                    pred[v] = u
                    key[v, 0] = dv + hd
                    size = push_or_lower(heap, pos, key, v, size)
    return _finish(found, pred, dist, pos, touched, n_touched), relaxed


@njit(cache=True)
def alive_mask(successors, goal):
    """alive[c, h]: the goal is reachable from cell c entered with heading h, moving by
    ``successors`` (cell x move, -1 where not allowed) without turning back in a column; the
    least fixed point from the goal, by sweeps until nothing changes."""
    n, n_moves = successors.shape
    alive = np.zeros((n, HEADINGS), dtype=np.bool_)
    alive[goal, :] = True
    changed = True
    while changed:
        changed = False
        for c in range(n - 1, -1, -1):
            for h in range(HEADINGS):
                if alive[c, h]:
                    continue
                for m in range(n_moves):
                    nxt = successors[c, m]
                    if nxt < 0 or (h == 1 and m == SOUTH) or (h == 2 and m == NORTH):
                        continue
                    if alive[nxt, 1 if m == NORTH else (2 if m == SOUTH else 0)]:
                        alive[c, h] = True
                        changed = True
                        break
    return alive


@njit(cache=True)
def relink_elementary(in_a, in_b, pa, qa, pb, qb):
    """Are both relinked children a[..pa) + b[pb..qb) + a[qa..] and b[..pb) + a[pa..qa) + b[qb..]
    elementary? in_a, in_b: the positions in a and b of the cells both visit. Each parent is
    elementary, so only a shared cell can repeat: in the first child when it lies inside b's part
    but outside a's, in the second the other way round."""
    for k in range(len(in_a)):
        if (pa <= in_a[k] < qa) != (pb <= in_b[k] < qb):
            return False
    return True


@njit(cache=True)
def reverse_cells(succ):
    """The cell moves reversed: for cell d, pred_cell[ptr[d]:ptr[d + 1]] and pred_move[...] are
    the (c, m) with succ[c, m] == d, in ascending c, then m."""
    n_cells, n_moves = succ.shape
    ptr = np.zeros(n_cells + 1, np.int64)
    for c in range(n_cells):
        for m in range(n_moves):
            if succ[c, m] >= 0:
                ptr[succ[c, m] + 1] += 1
    for d in range(n_cells):
        ptr[d + 1] += ptr[d]
    fill = ptr[:-1].copy()
    pred_cell = np.empty(ptr[-1], np.int64)
    pred_move = np.empty(ptr[-1], np.int64)
    for c in range(n_cells):
        for m in range(n_moves):
            d = succ[c, m]
            if d >= 0:
                pred_cell[fill[d]] = c
                pred_move[fill[d]] = m
                fill[d] += 1
    return ptr, pred_cell, pred_move


@njit(cache=True)
def costs_to_goal(indptr, costs, weights, state_cell, cell_offset, block, ptr, pred_cell, pred_move, goal_states):
    """Each state's least weighted cost (weights . (length, energy, risk)) to a goal state on the
    plain graph (walks allowed: a lower bound for paths), by a Dijkstra over the reversed edges
    (read by blocks through :func:`reverse_cells`). dist[v] = min over the edges v -> u of
    dist[u] + cost, as solvers.exact's Dijkstra on the transposed graph; with a unit weight
    vector the sums are its single-objective ones. Returns (dist over states, edges relaxed)."""
    n = len(state_cell)
    dist = np.full(n, np.inf)
    keys = dist.reshape((n, 1))
    pos = np.full(n, -1, np.int64)
    heap = np.zeros(n, np.int64)
    settled = np.zeros(n, np.bool_)
    size, relaxed = 0, 0
    w0, w1, w2 = weights[0], weights[1], weights[2]
    for g in goal_states:
        dist[g] = 0.0
        size = push_or_lower(heap, pos, keys, g, size)
    while size > 0:
        t = heap[0]
        size = pop_top(heap, pos, keys, size)
        settled[t] = True
        dt = dist[t]
        d = state_cell[t]
        b = t - cell_offset[d]
        for r in range(ptr[d], ptr[d + 1]):
            c, m = pred_cell[r], pred_move[r]
            first = cell_offset[c]
            for a in range(cell_offset[c + 1] - first):
                s = first + a
                if settled[s]:
                    continue
                relaxed += 1
                e = indptr[s] + block[c, m] + b
                ds = dt + (w0 * costs[e, 0] + w1 * costs[e, 1] + w2 * costs[e, 2])
                if ds < dist[s]:
                    dist[s] = ds
                    size = push_or_lower(heap, pos, keys, s, size)
    return dist, relaxed
