"""Bi-objective A* (BOA*, Hernández, Yeoh, Baier, Zhang, Felner, Koenig 2020) over the CSR arrays
of the augmented state graph, with one open-list entry per node (numba).

Labels are popped in lexicographic order of f = g + h (h: the exact single-objective distances
to the goal, consistent). A label at node n survives if its g2 is below every g2 popped at n
before and its f2 below every goal solution's. Equal vectors count as dominated (one path per
cost vector is kept). A node's open labels are sorted by g1 (so by f, h being fixed per node)
and mutually non-dominated (g2 strictly decreasing).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from flyover.solvers.exact.heap import pop_top2, push_or_lower2, raise_top2
from flyover.solvers.exact.open_lists import place2, take_open
from flyover.solvers.exact.search_state import (
    BUDGET,
    DONE,
    HEAP_SIZE,
    MAX_CAP,
    N_SOL,
    OMAX_CAP,
    POPS,
    PUSHES,
    ROOM,
    close_label,
    growth,
)
from flyover.solvers.exact.staircase import insert


@njit(cache=True, _nrt=False, inline="always")
def count_le(pool, start, size, a):
    """Number of the ``size`` rows from ``start`` whose first coordinate is <= a (sorted by it),
    by a branch-free binary search (the selects compile to conditional moves: the probes'
    outcomes are unpredictable, so branches would mispredict about every other probe)."""
    if size == 0:
        return 0
    base, n = start, size
    while n > 1:
        half = n >> 1
        base += half * (pool[base + half, 0] <= a)
        n -= half
    return base - start + (pool[base, 0] <= a)


@njit(cache=True, _nrt=False, inline="always")
def count_lt(pool, start, size, a):
    """Number of rows whose first coordinate is < a (as :func:`count_le`)."""
    if size == 0:
        return 0
    base, n = start, size
    while n > 1:
        half = n >> 1
        base += half * (pool[base + half, 0] < a)
        n -= half
    return base - start + (pool[base, 0] < a)


@njit(cache=True, _nrt=False, inline="always")
def staircase_dominated(pool, start, size, a, b):
    """Is (a, b) no better than a row of the staircase ``pool[start:start + size]`` (first
    coordinate increasing, second strictly decreasing)? The last row (least second coordinate)
    and the first decide most queries without the search."""
    if size == 0:
        return False
    last = start + size - 1
    if a >= pool[last, 0]:
        return pool[last, 1] <= b
    if a < pool[start, 0]:
        return False
    k = count_le(pool, start, size, a)
    return pool[start + k - 1, 1] <= b


@njit(cache=True, _nrt=False, inline="always")
def open_insert2(opool, opar, ostart, osize, ocap, c, node, a, b, parent):
    """Insert the open label (a, b) of ``node`` unless an open label there is no worse; remove
    the open labels it dominates. Returns 1 if inserted at the front of the segment, 2 if
    inserted elsewhere, 0 if dominated. The segment afterwards is the one
    ``open_lists.open_insert`` leaves (the tests compare them); the first and last rows decide
    the common cases without the binary search."""
    start, size = ostart[node], osize[node]
    if size == 0:
        lo = 0
    else:
        last = start + size - 1
        if a > opool[last, 0]:
            if opool[last, 1] <= b:
                return 0
            lo = size  # after every row; it dominates none of them (their a are smaller)
        elif a < opool[start, 0]:
            lo = 0
        else:
            lo = count_lt(opool, start, size, a)  # first row with first coordinate >= a
            if lo > 0 and opool[start + lo - 1, 1] <= b:
                return 0
            if lo < size and opool[start + lo, 0] == a and opool[start + lo, 1] <= b:
                return 0
    return place2(opool, opar, ostart, osize, ocap, c, node, start, size, lo, a, b, parent)


@njit(cache=True, nogil=True)
def boa_star(
    indptr,
    target,
    edge,
    costs,
    h,
    is_goal,
    max_degree,
    max_pops,
    c,
    nheap,
    npos,
    keys,
    lnode,
    lparent,
    sol_label,
    sol_g,
    g2min,
    fstart,
    fsize,
    fcap,
    pool,
    opool,
    opar,
    ostart,
    osize,
    ocap,
    twins,
    bound1,
    early,
    ub,
    sol_kind,
):
    """BOA* over the first two cost columns with one heap entry per node. Returns a status.

    Labels at a node pop in lexicographic order, so a label there is dominated by an earlier
    popped one exactly when its g2 is not below g2min; open labels of the node are filtered
    against each other on insertion. A label for a state entered northwards or southwards is
    also dropped when a label of the same state with heading 0 (which has every continuation)
    is no worse: open ones (its segment) and expanded ones (fstart/fsize: the 2-D staircase of
    the labels expanded at each node); ``twins`` False turns this off (the reversed graph of
    BOBA*'s backward search has no such twins). Labels with f1 >= ``bound1`` are dropped and the
    search ends when the least f1 open reaches it (BOBA*: the other direction has found every
    point beyond it, see boba.py). With ``early``, a label that survives its pop is also a
    solution through its node's completion paths (BOBA*'s early solutions): ``ub[n, 1]`` is the
    second cost of the node's lexicographic (1, 2)-least path to the goal (first cost h1),
    ``ub[n, 0]`` the first cost of its (2, 1)-least path (second cost h2). The solution (g1 + h1,
    g2 + ub2) is recorded when its g2 is below the last one's (replacing the last one if its
    first coordinate is equal), ``sol_kind`` saying which completion; a label whose (2, 1) path
    is also least in the first cost (ub1 = h1) has that path as its one non-dominated
    completion and is not expanded. Goal labels are such labels (h = ub = 0)."""
    g2_goal = sol_g[c[N_SOL] - 1, 1] if c[N_SOL] > 0 else np.inf
    while c[HEAP_SIZE] > 0:
        if c[POPS] >= max_pops:
            return BUDGET
        grow = growth(
            c, lnode, sol_label, pool, 2 * max(c[MAX_CAP], 4) + 8, opool, max_degree * 2 * max(c[OMAX_CAP], 4) + 8
        )
        if grow != ROOM:
            return grow
        node = nheap[0]
        if keys[0, 0] >= bound1:
            return DONE
        i = ostart[node]
        g1, g2, parent = opool[i, 0], opool[i, 1], opar[i]
        # the labels after it that the goal bound already drops leave with it (g2 falls along
        # the segment: they are its next ones); they would be popped and dropped in turn, as
        # the bound only falls, so they count as popped (within the budget of pops)
        h2 = h[node, 1]
        k = i + 1
        end = i + osize[node]
        last = min(end, i + max_pops - c[POPS])
        while k < last and opool[k, 1] + h2 >= g2_goal:
            k += 1
        take_open(ostart, ocap, osize, c, node, k - i)
        if k < end:
            raise_top2(nheap, npos, keys, opool[k, 0] + h[node, 0], opool[k, 1] + h2, c[HEAP_SIZE])
        else:
            c[HEAP_SIZE] = pop_top2(nheap, npos, keys, c[HEAP_SIZE])
        if g2 >= g2min[node] or g2 + h[node, 1] >= g2_goal:
            continue
        g2min[node] = g2
        if twins and node % 3 == 0:
            insert(pool, fstart, fsize, fcap, c, node, g1, g2)
        label = close_label(c, lnode, lparent, node, parent)
        if early:
            unique = ub[node, 0] == h[node, 0]
            s1 = g1 + h[node, 0]
            s2 = g2 + (h[node, 1] if unique else ub[node, 1])
            if s2 < g2_goal:
                n = c[N_SOL]
                if n > 0 and sol_g[n - 1, 0] == s1:
                    n -= 1  # the last solution has the same first cost and a greater second
                else:
                    c[N_SOL] += 1
                sol_label[n], sol_kind[n] = label, 2 if unique else 1
                sol_g[n, 0], sol_g[n, 1] = s1, s2
                g2_goal = s2
            if unique:
                continue
        elif is_goal[node]:
            sol_label[c[N_SOL]] = label
            sol_g[c[N_SOL], 0], sol_g[c[N_SOL], 1] = g1, g2
            c[N_SOL] += 1
            g2_goal = g2
            continue
        for e in range(indptr[node], indptr[node + 1]):
            t = target[e]
            k = edge[e]
            n2 = g2 + costs[k, 1]
            if n2 >= g2min[t]:
                continue
            f2 = n2 + h[t, 1]
            if f2 >= g2_goal:  # also drops nodes that cannot reach the goal (h = inf)
                continue
            n1 = g1 + costs[k, 0]
            if n1 + h[t, 0] >= bound1:
                continue
            twin = t - t % 3
            if twins and twin != t:  # the same state entered with heading 0 has every continuation of t
                if n2 >= g2min[twin] and staircase_dominated(pool, fstart[twin], fsize[twin], n1, n2):
                    continue
                if staircase_dominated(opool, ostart[twin], osize[twin], n1, n2):  # open labels: a staircase too
                    continue
            where = open_insert2(opool, opar, ostart, osize, ocap, c, t, n1, n2, label)
            if where == 0:
                continue
            c[PUSHES] += 1
            if where == 1:
                c[HEAP_SIZE] = push_or_lower2(nheap, npos, keys, t, n1 + h[t, 0], f2, c[HEAP_SIZE])
    return DONE
