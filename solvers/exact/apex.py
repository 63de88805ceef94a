"""Tri-objective (1+ε)-approximate search with apex-path pairs (after A*pex, Zhang, Salzman,
Kumar, Felner, Hernández, Koenig 2022) on NAMOA*dr's machinery (namoa.py), numba.

Each open entry is a pair (apex A, representative path π at the same node) with
c(π) <= (1 + ε) A componentwise; the apex is a lower bound on the cost of every path the pair
stands for. The search orders, prunes and compares the apexes exactly as NAMOA*dr does its labels
(lexicographic f = A + h, 2-D staircases of expanded apexes per node); what it adds is merging:
a new pair at a node is merged with the open pair just before it in the node's lexicographic
order, or the one just after, when one of the two paths is within 1 + ε of the merged apex
min(A1, A2). A goal solution is the representative path; a pair is dropped when a solution
found is no worse than its f times 1 + ε.

Why the front is (1+ε)-approximate: along every Pareto-optimal path P some open pair's apex is
no worse than P's prefix (merging only lowers apexes, and a pair is only dropped for an apex no
better than another's); at the goal its representative costs at most (1 + ε) c(P), and a pair
dropped for a solution s has s <= (1 + ε) f(A) <= (1 + ε) c(P) (the first objective too: s was
found first, within 1 + ε of an apex popped before). Apexes pop in nondecreasing f1 (a merged
apex takes the smaller first coordinate of two open ones), which is all the 2-D staircases need.
The returned points are feasible paths, not necessarily Pareto-optimal.

Open entries are rows of 6 columns: the apex (0-2), then the representative's cost (3-5);
``opar`` holds the representative's parent closed label.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from flyover.solvers.exact.heap import push_or_lower
from flyover.solvers.exact.namoa import drop_dominated_open, recent_dominates
from flyover.solvers.exact.open_lists import SCAN, lex_less3, lex_position, open_dominated3
from flyover.solvers.exact.search_state import (
    BUDGET,
    DONE,
    GROW_CLOSED,
    GROW_OPEN,
    GROW_POOL,
    GROW_SOLUTIONS,
    HEAP_SIZE,
    MAX_CAP,
    N_CLOSED,
    N_SOL,
    OMAX_CAP,
    OPOOL_USED,
    POOL_USED,
    POPS,
    PUSHES,
    RECENT,
)
from flyover.solvers.exact.staircase import dominated_c, insert_c

WIDTH = 6


@njit(cache=True, _nrt=False, inline="always")
def _copy_row(opool, opar, src, dst):
    for x in range(WIDTH):
        opool[dst, x] = opool[src, x]
    opar[dst] = opar[src]


@njit(cache=True, _nrt=False)
def _try_merge(opool, opar, row, new, parent, eps_scale):
    """Merge the pair ``new`` (apex, representative cost) into open row ``row`` if one of the two
    representatives is within eps_scale of the merged apex; returns whether it did."""
    m0, m1, m2 = min(opool[row, 0], new[0]), min(opool[row, 1], new[1]), min(opool[row, 2], new[2])
    if opool[row, 3] <= eps_scale * m0 and opool[row, 4] <= eps_scale * m1 and opool[row, 5] <= eps_scale * m2:
        pass  # keep the row's representative
    elif new[3] <= eps_scale * m0 and new[4] <= eps_scale * m1 and new[5] <= eps_scale * m2:
        opool[row, 3], opool[row, 4], opool[row, 5] = new[3], new[4], new[5]
        opar[row] = parent
    else:
        return False
    opool[row, 0], opool[row, 1], opool[row, 2] = m0, m1, m2
    return True


@njit(cache=True, _nrt=False)
def _settle(opool, opar, start, size, q):
    """After row q's apex was lowered: move it left to its lexicographic place, then drop the
    SCAN rows after it that its apex dominates. Returns (its place, the new size)."""
    while q > 0 and lex_less3(
        opool, start + q, opool[start + q - 1, 0], opool[start + q - 1, 1], opool[start + q - 1, 2]
    ):
        for x in range(WIDTH):
            opool[start + q, x], opool[start + q - 1, x] = opool[start + q - 1, x], opool[start + q, x]
        opar[start + q], opar[start + q - 1] = opar[start + q - 1], opar[start + q]
        q -= 1
    b, d = opool[start + q, 1], opool[start + q, 2]
    end = min(size, q + 1 + SCAN)
    kept = q + 1
    for i in range(q + 1, end):
        if opool[start + i, 1] >= b and opool[start + i, 2] >= d:
            continue
        if kept != i:
            _copy_row(opool, opar, start + i, start + kept)
        kept += 1
    removed = end - kept
    if removed > 0:
        for i in range(end, size):
            _copy_row(opool, opar, start + i, start + i - removed)
    return q, size - removed


@njit(cache=True, _nrt=False)
def apex_insert(opool, opar, ostart, osize, ocap, c, node, new, parent, eps_scale):
    """Add the pair ``new`` to the node's open list: dropped if an open apex just before it is no
    worse, else merged with the open pair just before or just after it if that keeps a
    representative within bounds, else inserted as in :func:`open_lists.open_insert3`. Returns 1 if
    the node's first entry changed, 2 if another did, 0 if nothing changed."""
    a, b, d = new[0], new[1], new[2]
    start, size = ostart[node], osize[node]
    p = lex_position(opool, start, size, a, b, d)
    for i in range(start + p - 1, max(start - 1, start + p - 1 - SCAN), -1):
        if opool[i, 1] <= b and opool[i, 2] <= d:
            return 0
    if p < size and opool[start + p, 0] == a and opool[start + p, 1] == b and opool[start + p, 2] == d:
        return 0
    for q in (p - 1, p):
        if 0 <= q < size and _try_merge(opool, opar, start + q, new, parent, eps_scale):
            q, osize[node] = _settle(opool, opar, start, size, q)
            return 1 if q == 0 else 2
    end = min(size, p + SCAN)
    kept = p
    for i in range(p, end):
        if opool[start + i, 1] >= b and opool[start + i, 2] >= d:
            continue
        if kept != i:
            _copy_row(opool, opar, start + i, start + kept)
        kept += 1
    removed = end - kept
    if removed > 0:
        for i in range(end, size):
            _copy_row(opool, opar, start + i, start + i - removed)
        size -= removed
    if size == ocap[node]:
        cap = max(4, 2 * ocap[node])
        moved = c[OPOOL_USED]
        for i in range(size):
            _copy_row(opool, opar, start + i, moved + i)
        c[OPOOL_USED] += cap
        c[OMAX_CAP] = max(c[OMAX_CAP], cap)
        ostart[node], ocap[node], start = moved, cap, moved
    for i in range(size, p, -1):
        _copy_row(opool, opar, start + i - 1, start + i)
    for x in range(WIDTH):
        opool[start + p, x] = new[x]
    opar[start + p] = parent
    osize[node] = size + 1
    return 1 if p == 0 else 2


@njit(cache=True, _nrt=False)
def namoa_apex(
    indptr,
    target,
    edge,
    costs,
    h,
    is_goal,
    max_degree,
    max_pops,
    eps_scale,
    c,
    nheap,
    npos,
    keys,
    lnode,
    lparent,
    sol_label,
    sol_g,
    fstart,
    fsize,
    fcap,
    fmeta,
    pool,
    recent,
    opool,
    opar,
    ostart,
    osize,
    ocap,
    new,
):
    """NAMOA*dr (namoa.py) over apex-path pairs; ``new`` is a scratch row of WIDTH floats. The
    tests on apexes are NAMOA*dr's; a goal solution is the representative path, and the goal's
    staircase holds the (f2, f3) of the solutions (a solution another one dominates is not put
    in it)."""
    goal = len(fstart) - 1
    while c[HEAP_SIZE] > 0:
        if c[POPS] >= max_pops:
            return BUDGET
        if c[N_CLOSED] >= len(lnode):
            return GROW_CLOSED
        if c[N_SOL] >= len(sol_label):
            return GROW_SOLUTIONS
        if c[POOL_USED] + 4 * max(c[MAX_CAP], 4) + 8 > len(pool):
            return GROW_POOL
        if c[OPOOL_USED] + max_degree * 2 * max(c[OMAX_CAP], 4) + 8 > len(opool):
            return GROW_OPEN
        node = nheap[0]
        twin = node - node % 3
        i = ostart[node]
        g1, g2, g3 = opool[i, 0], opool[i, 1], opool[i, 2]
        r1, r2, r3, parent = opool[i, 3], opool[i, 4], opool[i, 5], opar[i]
        ostart[node] += 1
        ocap[node] -= 1
        osize[node] -= 1
        c[POPS] += 1
        h1, h2 = h[node, 1], h[node, 2]
        expand = not (
            dominated_c(pool, fstart, fsize, fmeta, goal, (g2 + h1) * eps_scale, (g3 + h2) * eps_scale)
            or dominated_c(pool, fstart, fsize, fmeta, node, g2, g3)
            or (twin != node and g1 >= fmeta[twin, 0] and dominated_c(pool, fstart, fsize, fmeta, twin, g2, g3))
        )
        if expand:
            fmeta[node, 0] = g1
            insert_c(pool, fstart, fsize, fcap, fmeta, c, node, g2, g3)
            if is_goal[node] and not dominated_c(pool, fstart, fsize, fmeta, goal, r2, r3):
                insert_c(pool, fstart, fsize, fcap, fmeta, c, goal, r2, r3)
        drop_dominated_open(
            node,
            twin,
            goal,
            h1,
            h2,
            eps_scale,
            max_pops,
            c,
            pool,
            fstart,
            fsize,
            fmeta,
            opool,
            ostart,
            ocap,
            osize,
            keys,
            h,
            nheap,
            npos,
        )
        if not expand:
            continue
        label = c[N_CLOSED]
        lnode[label], lparent[label] = node, parent
        c[N_CLOSED] += 1
        if is_goal[node]:
            sol_label[c[N_SOL]] = label
            sol_g[c[N_SOL], 0], sol_g[c[N_SOL], 1], sol_g[c[N_SOL], 2] = r1, r2, r3
            c[N_SOL] += 1
            continue
        for e in range(indptr[node], indptr[node + 1]):
            t = target[e]
            k = edge[e]
            n2, n3 = g2 + costs[k, 1], g3 + costs[k, 2]
            f2, f3 = n2 + h[t, 1], n3 + h[t, 2]
            if f2 == np.inf or dominated_c(pool, fstart, fsize, fmeta, goal, f2 * eps_scale, f3 * eps_scale):
                continue
            if dominated_c(pool, fstart, fsize, fmeta, t, n2, n3):
                continue
            n1 = g1 + costs[k, 0]
            t0 = t - t % 3
            if t0 != t:  # heading 0 at the same state has every continuation of t
                if recent_dominates(recent, t0, n1, n2, n3):
                    continue
                if open_dominated3(opool, ostart, osize, t0, n1, n2, n3):
                    continue
                if n1 >= fmeta[t0, 0] and dominated_c(pool, fstart, fsize, fmeta, t0, n2, n3):
                    continue
            if recent_dominates(recent, t, n1, n2, n3):
                continue
            new[0], new[1], new[2] = n1, n2, n3
            new[3], new[4], new[5] = r1 + costs[k, 0], r2 + costs[k, 1], r3 + costs[k, 2]
            where = apex_insert(opool, opar, ostart, osize, ocap, c, t, new, label, eps_scale)
            if where == 0:
                continue
            slot = t * RECENT + (c[PUSHES] % RECENT)
            recent[slot, 0], recent[slot, 1], recent[slot, 2] = n1, n2, n3
            c[PUSHES] += 1
            if where == 1:
                j = ostart[t]
                for x in range(3):
                    keys[t, x] = opool[j, x] + h[t, x]
                c[HEAP_SIZE] = push_or_lower(nheap, npos, keys, t, c[HEAP_SIZE])
    return DONE
