"""numba kernels of the flyover operators, on the state graph of search_graph.py (solvers.exact's
plain graph, its edges costed by lookup): the costs to the goal of every augmented node under a
weight vector (one sweep: the augmented graph is acyclic), the seeds' A* from the start to the
goal with bounds combined from those, a windowed weighted-sum Dijkstra between two states
(``reroute``) and the exact level profile of a fixed cell row (``altitude``). A state's edges are
its cell's moves (``succ``) to every state of the cell entered, so a search touches only the
levels it may use. An edge's (length, energy, risk) is looked up when it is relaxed, bit for bit
the evaluator's: length and energy in the table of its move's kind and two levels, risk in the
row of its source state (:func:`objective_kernels.risk_row`), so no array over all edges is ever
built. The searches use solvers.exact's indexed heap. Each returns how many edges it relaxed."""

from __future__ import annotations

import numpy as np
from numba import njit

from flyover.solvers.exact.heap import pop_top, push_or_lower
from flyover.solvers.objective_kernels import risk_row

HEADINGS = 3  # as solvers.exact.graph: 0 entered the column, 1 moving north, 2 moving south
NORTH, SOUTH = 0, 1  # move numbers in instances.model.MOVES


@njit(cache=True, inline="always")
def move_kind(c, d, rows):
    """The horizontal extent squared, in cells, of the move from cell c to cell d (1 or 2): the
    first index of the climb table (objective_kernels.climb_table)."""
    d_row, d_col = d % rows - c % rows, d // rows - c // rows
    return d_row * d_row + d_col * d_col


@njit(cache=True, inline="always")
def entered_levels(succ, c, cell_offset, state_level):
    """The lowest and highest level of the states of the cells c's moves enter (-1, -2 if none)."""
    lo, hi = -1, -2
    for m in range(succ.shape[1]):
        d = succ[c, m]
        if d >= 0 and cell_offset[d + 1] > cell_offset[d]:
            low, high = state_level[cell_offset[d]], state_level[cell_offset[d + 1] - 1]
            if hi < lo:
                lo, hi = low, high
            else:
                lo, hi = min(lo, low), max(hi, high)
    return lo, hi


@njit(cache=True)
def edge_costs(climb, risk, state_cell, state_level, rows, sources, targets, out):
    """out[i] = (length, energy, risk) of the edge from state sources[i] to state targets[i], as
    the searches look it up."""
    row = np.empty(risk.shape[1])
    for i in range(len(sources)):
        s, t = sources[i], targets[i]
        c, k_from, k_to = state_cell[s], state_level[s], state_level[t]
        risk_row(risk, c, k_from, k_to, k_to, row)
        kind = move_kind(c, state_cell[t], rows)
        out[i, 0] = climb[kind, k_from, k_to, 0]
        out[i, 1] = climb[kind, k_from, k_to, 1]
        out[i, 2] = row[k_to]


@njit(cache=True)
def window_dijkstra(
    climb,
    risk,
    weights,
    state_cell,
    state_level,
    cell_offset,
    succ,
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
    edges of a node are its cell's moves (``succ``) to the levels inside the window, in the
    augmented graph's order (move, then level), costed by ``climb`` and ``risk``. ``dist``
    (all inf), ``pred`` and ``scratch`` (key, pos (all -1), heap, touched: the indexed heap of
    solvers.exact.heap) are over all augmented nodes and are reset on return. Returns (the nodes
    of the path, or an empty array; edges relaxed)."""
    key, pos, heap, touched = scratch
    n_touched, relaxed, found = 1, 0, -1
    touched[0] = source
    dist[source] = 0.0
    pred[source] = -1
    key[source, 0] = 0.0
    risk_to = np.empty(risk.shape[1])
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
        c, k_from = state_cell[s], state_level[s]
        lo, hi = entered_levels(succ, c, cell_offset, state_level)
        risk_row(risk, c, k_from, max(lo, level_lo), min(hi, level_hi), risk_to)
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
            by_level = climb[move_kind(c, d, rows), k_from]
            for b in range(b_lo, b_hi + 1):
                relaxed += 1
                k = low + b
                v = HEADINGS * (first + b) + heading_to
                dv = du + weights[0] * by_level[k, 0] + weights[1] * by_level[k, 1] + weights[2] * risk_to[k]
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
def reroute_segment(
    climb, risk, weights, state_cell, state_level, cell_offset, succ, rows, cells, levels, i, j, margin, *search
):
    """The least weighted sub-path between the states of cells[i] and cells[j] in the window of
    search_operators.reroute: states within ``margin`` rows and levels of the segment's rows and
    levels, between its end columns, arriving at cells[j] so that the path's move out of it does
    not turn back, leaving cells[i] with the heading the path arrived there with. Returns (the
    path's cells and levels with the segment replaced, or empty arrays when the best sub-path is
    the segment itself or none was found; whether one was found; edges relaxed). ``search``:
    window_dijkstra's dist, pred and scratch."""
    first = cell_offset[cells[i]] + levels[i] - state_level[cell_offset[cells[i]]]
    last = cell_offset[cells[j]] + levels[j] - state_level[cell_offset[cells[j]]]
    allowed = np.ones(HEADINGS, dtype=np.bool_)
    if j + 1 < len(cells) and cells[j + 1] // rows == cells[j] // rows:
        allowed[2 if cells[j + 1] < cells[j] else 1] = False
    heading = 0
    if i > 0 and cells[i] // rows == cells[i - 1] // rows:
        heading = 1 if cells[i] < cells[i - 1] else 2
    row_lo = row_hi = cells[i] % rows
    level_lo = level_hi = levels[i]
    for k in range(i + 1, j + 1):
        row_lo, row_hi = min(row_lo, cells[k] % rows), max(row_hi, cells[k] % rows)
        level_lo, level_hi = min(level_lo, levels[k]), max(level_hi, levels[k])
    col_i, col_j = cells[i] // rows, cells[j] // rows
    nodes, relaxed = window_dijkstra(
        climb,
        risk,
        weights,
        state_cell,
        state_level,
        cell_offset,
        succ,
        rows,
        HEADINGS * first + heading,
        last,
        allowed,
        row_lo - margin,
        row_hi + margin,
        min(col_i, col_j),
        max(col_i, col_j),
        level_lo - margin,
        level_hi + margin,
        *search,
    )
    none = np.empty(0, np.int64)
    if len(nodes) == 0:
        return none, none, False, relaxed
    same = len(nodes) == j + 1 - i
    for k in range(len(nodes)):
        if not same:
            break
        state = nodes[k] // HEADINGS
        same = state_cell[state] == cells[i + k] and state_level[state] == levels[i + k]
    if same:
        return none, none, True, relaxed
    n = len(cells) - (j + 1 - i) + len(nodes)
    new_cells, new_levels = np.empty(n, np.int64), np.empty(n, np.int64)  # as np.concatenate made them
    new_cells[:i], new_levels[:i] = cells[:i], levels[:i]
    for k in range(len(nodes)):
        state = nodes[k] // HEADINGS
        new_cells[i + k], new_levels[i + k] = state_cell[state], state_level[state]
    new_cells[i + len(nodes) :], new_levels[i + len(nodes) :] = cells[j + 1 :], levels[j + 1 :]
    return new_cells, new_levels, True, relaxed


@njit(cache=True)
def level_profile(climb, risk, state_level, rows, weights, cell_offset, succ, cells, first_state, last_state):
    """The states of the least weighted path over the fixed cell row ``cells`` (the first cell in
    state ``first_state``; the last in ``last_state``, or free when it is -1): a dynamic programme
    over the levels of each cell, O(steps x levels^2) edge reads, each step reading the edges
    between its two cells. Returns (states, edges relaxed); states is empty if no level profile
    exists."""
    m = len(cells)
    width = 1
    for t in range(m):
        width = max(width, cell_offset[cells[t] + 1] - cell_offset[cells[t]])
    best = np.full((m, width), np.inf)
    back = np.full((m, width), -1, np.int64)
    best[0, first_state - cell_offset[cells[0]]] = 0.0
    relaxed = 0
    w0, w1, w2 = weights[0], weights[1], weights[2]
    risk_to = np.empty(risk.shape[1])
    for t in range(m - 1):
        here, there = cells[t], cells[t + 1]
        base, n_there = cell_offset[here], cell_offset[there + 1] - cell_offset[there]
        moves_there = False
        for k in range(succ.shape[1]):
            moves_there = moves_there or succ[here, k] == there
        if not moves_there:
            return np.empty(0, np.int64), relaxed
        low = state_level[cell_offset[there]]
        kind = move_kind(here, there, rows)
        for a in range(cell_offset[here + 1] - base):
            da = best[t, a]
            if da == np.inf:
                continue
            k_from = state_level[base + a]
            risk_row(risk, here, k_from, low, low + n_there - 1, risk_to)
            by_level = climb[kind, k_from]
            relaxed += n_there
            for b in range(n_there):
                k = low + b
                d = da + w0 * by_level[k, 0] + w1 * by_level[k, 1] + w2 * risk_to[k]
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
def astar(
    climb,
    risk,
    weights,
    state_cell,
    state_level,
    cell_offset,
    succ,
    rows,
    to_goal,
    columns,
    shares,
    source,
    goal_cell,
    dist,
    pred,
    scratch,
):
    """Least weighted path of the heading-augmented graph from node ``source`` to any state of
    ``goal_cell``: A* with the consistent bound sum_i shares[i] x to_goal[v, columns[i]] of node
    v's cost to the goal (``to_goal``: nodes x bound weight vectors, :func:`dag_to_goal`'s;
    inf: the goal is out of reach), expanding edges in the augmented graph's order; a node
    whose cost is lowered after it left the heap (only by rounding) goes back in. ``dist``,
    ``pred`` and ``scratch`` as in :func:`window_dijkstra`. Returns (the nodes of the path,
    edges relaxed)."""
    key, pos, heap, touched = scratch
    n_touched, relaxed, found = 1, 0, -1
    touched[0] = source
    dist[source] = 0.0
    pred[source] = -1
    w0, w1, w2 = weights[0], weights[1], weights[2]
    i0, i1, i2 = columns[0], columns[1], columns[2]
    l0, l1, l2 = shares[0], shares[1], shares[2]
    key[source, 0] = l0 * to_goal[source, i0] + l1 * to_goal[source, i1] + l2 * to_goal[source, i2]
    risk_to = np.empty(risk.shape[1])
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
        k_from = state_level[s]
        lo, hi = entered_levels(succ, c, cell_offset, state_level)
        risk_row(risk, c, k_from, lo, hi, risk_to)
        for m in range(n_moves):
            d = succ[c, m]
            if d < 0 or (h == 1 and m == SOUTH) or (h == 2 and m == NORTH):
                continue
            first = cell_offset[d]
            low = state_level[first]
            heading_to = 1 if m == NORTH else (2 if m == SOUTH else 0)
            by_level = climb[move_kind(c, d, rows), k_from]
            for b in range(cell_offset[d + 1] - first):
                v = HEADINGS * (first + b) + heading_to
                if to_goal[v, i0] == np.inf:
                    continue
                hd = l0 * to_goal[v, i0] + l1 * to_goal[v, i1] + l2 * to_goal[v, i2]
                relaxed += 1
                k = low + b
                dv = du + w0 * by_level[k, 0] + w1 * by_level[k, 1] + w2 * risk_to[k]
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
def shared_cells(a, b):
    """The positions in a and in b of the cells both visit, in a's order (each path visits a cell
    at most once): what ``np.intersect1d(a, b, assume_unique=True, return_indices=True)`` gives,
    ordered by the positions in a, in one pass over a and a binary search of b's sorted cells."""
    order = np.argsort(b)
    sorted_b = b[order]
    in_a = np.empty(min(len(a), len(b)), np.int64)
    in_b = np.empty(min(len(a), len(b)), np.int64)
    n = 0
    for k in range(len(a)):
        j = np.searchsorted(sorted_b, a[k])
        if j < len(sorted_b) and sorted_b[j] == a[k]:
            in_a[n], in_b[n] = k, order[j]
            n += 1
    return in_a[:n], in_b[:n]


@njit(cache=True)
def relink_usable(a_cells, a_levels, b_cells, b_levels, in_a, in_b, p, q):
    """Do the shared cells number p < q give two relinked children that are elementary and not
    the parents themselves? (b's part must run forwards and differ from a's.)"""
    pa, qa, pb, qb = in_a[p], in_a[q], in_b[p], in_b[q]
    if pb >= qb:
        return False
    if qa - pa == qb - pb:
        same = True
        for k in range(qa - pa):
            if a_cells[pa + k] != b_cells[pb + k] or a_levels[pa + k] != b_levels[pb + k]:
                same = False
                break
        if same:
            return False
    return relink_elementary(in_a, in_b, pa, qa, pb, qb)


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
def dag_to_goal(climb, risk, state_level, weights, cell_offset, succ, rows, cols, east, goal_cell):
    """Each augmented node's least weighted cost to the goal under each weight vector (row of
    ``weights``, K x 3, times (length, energy, risk)); inf where the goal cannot be reached.
    The heading-augmented graph is acyclic (columns advance towards the goal; in a column,
    heading 1 only moves north and heading 2 only south), so one sweep over the columns from
    the goal's side, in each column north to south for heading 1 and then south to north for
    headings 2 and 0, settles every node from nodes already final, reading each plain edge once
    for all K vectors. Exact (not a walk bound): dist[u, k] = min over u's edges of cost +
    dist[v, k], so each column is consistent edge by edge. Returns (dist (nodes 3 x state +
    heading, K), plain edges read)."""
    n_states = len(state_level)
    n_w = weights.shape[0]
    risk_to = np.empty(risk.shape[1])
    dist = np.full((HEADINGS * n_states, n_w), np.inf)
    column_states = 0
    for col in range(cols):
        column_states = max(column_states, cell_offset[rows * (col + 1)] - cell_offset[rows * col])
    # a column's best east and north continuations, by state of the column (then discarded)
    east_best = np.empty((column_states, n_w))
    north_best = np.empty((column_states, n_w))
    best_s = np.empty(n_w)
    n_moves = succ.shape[1]
    for s in range(cell_offset[goal_cell], cell_offset[goal_cell + 1]):
        for h in range(HEADINGS):
            dist[HEADINGS * s + h, :] = 0.0
    read = 0
    for step in range(cols):
        col = cols - 1 - step if east > 0 else step
        base = cell_offset[rows * col]
        east_best[:] = np.inf
        north_best[:] = np.inf
        for row in range(rows):  # heading 1 (north moves reach rows already done)
            c = row + rows * col
            if c == goal_cell:
                continue
            lo, hi = entered_levels(succ, c, cell_offset, state_level)
            for s in range(cell_offset[c], cell_offset[c + 1]):
                k_from = state_level[s]
                risk_row(risk, c, k_from, lo, hi, risk_to)
                for m in range(n_moves):
                    d = succ[c, m]
                    if d < 0 or m == SOUTH:
                        continue
                    heading_to = 1 if m == NORTH else 0
                    by_level = climb[move_kind(c, d, rows), k_from]
                    for t in range(cell_offset[d], cell_offset[d + 1]):
                        v = HEADINGS * t + heading_to
                        if dist[v, 0] < np.inf:
                            k_to = state_level[t]
                            c0, c1, c2 = by_level[k_to, 0], by_level[k_to, 1], risk_to[k_to]
                            for k in range(n_w):
                                x = dist[v, k] + (weights[k, 0] * c0 + weights[k, 1] * c1 + weights[k, 2] * c2)
                                if m == NORTH:
                                    if x < north_best[s - base, k]:
                                        north_best[s - base, k] = x
                                elif x < east_best[s - base, k]:
                                    east_best[s - base, k] = x
                    read += cell_offset[d + 1] - cell_offset[d]
                for k in range(n_w):
                    dist[HEADINGS * s + 1, k] = min(east_best[s - base, k], north_best[s - base, k])
        for row in range(rows - 1, -1, -1):  # headings 2 and 0 (south moves reach rows done)
            c = row + rows * col
            if c == goal_cell:
                continue
            d = succ[c, SOUTH]
            for s in range(cell_offset[c], cell_offset[c + 1]):
                best_s[:] = np.inf
                if d >= 0:
                    k_from = state_level[s]
                    lo, hi = state_level[cell_offset[d]], state_level[cell_offset[d + 1] - 1]
                    risk_row(risk, c, k_from, lo, hi, risk_to)
                    by_level = climb[move_kind(c, d, rows), k_from]
                    for t in range(cell_offset[d], cell_offset[d + 1]):
                        v = HEADINGS * t + 2
                        if dist[v, 0] < np.inf:
                            k_to = state_level[t]
                            c0, c1, c2 = by_level[k_to, 0], by_level[k_to, 1], risk_to[k_to]
                            for k in range(n_w):
                                x = dist[v, k] + (weights[k, 0] * c0 + weights[k, 1] * c1 + weights[k, 2] * c2)
                                if x < best_s[k]:
                                    best_s[k] = x
                    read += cell_offset[d + 1] - cell_offset[d]
                for k in range(n_w):
                    dist[HEADINGS * s + 2, k] = min(east_best[s - base, k], best_s[k])
                    dist[HEADINGS * s, k] = min(east_best[s - base, k], north_best[s - base, k], best_s[k])
    return dist, read


@njit(cache=True)
def guided_walk(successors, alive, steps, start, goal, weight_of, uniforms):
    """The cells of a guided walk from ``start`` to ``goal``: at each step the moves (in move
    order) into a cell from which the goal stays reachable (``alive``, entered with the move's
    heading; no turning back in a column) are weighted weight_of[steps gained + 4] (exp(-bias x
    change in steps-to-goal), tabulated by numpy) and one is drawn as numpy's Generator.choice
    draws it with those probabilities (cdf of w / sum w, divided by its last value; the first
    entry above the uniform), taking the uniforms in order. Returns (cells, uniforms used)."""
    n_moves = successors.shape[1]
    cells = np.empty(len(uniforms) + 1, np.int64)
    option_cell = np.empty(n_moves, np.int64)
    option_heading = np.empty(n_moves, np.int64)
    weight = np.empty(n_moves)
    cdf = np.empty(n_moves)
    here, heading, n, used = start, 0, 1, 0
    cells[0] = start
    while here != goal:
        k = 0
        for move in range(n_moves):
            nxt = successors[here, move]
            if nxt < 0 or (heading == 1 and move == SOUTH) or (heading == 2 and move == NORTH):
                continue
            to = 1 if move == NORTH else (2 if move == SOUTH else 0)
            if alive[nxt, to]:
                option_cell[k], option_heading[k] = nxt, to
                weight[k] = weight_of[steps[nxt] - steps[here] + 4]
                k += 1
        total = 0.0
        for i in range(k):
            total += weight[i]
        acc = 0.0
        for i in range(k):
            acc += weight[i] / total
            cdf[i] = acc
        last = cdf[k - 1]
        u = uniforms[used]
        used += 1
        pick = 0
        while pick < k - 1 and cdf[pick] / last <= u:
            pick += 1
        here, heading = option_cell[pick], option_heading[pick]
        cells[n] = here
        n += 1
    return cells[:n].copy(), used
