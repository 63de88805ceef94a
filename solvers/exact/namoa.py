"""Tri-objective NAMOA* with dimensionality reduction (NAMOA*dr, Pulido, Mandow, Pérez de la Cruz
2015) over the CSR arrays of the augmented state graph, with one open-list entry per node (numba).

Labels are popped in lexicographic order of f = g + h (h: the exact single-objective distances
to the goal, consistent). Labels popped earlier at the same node are lexicographically no
greater, so dominance needs only the last two objectives: each node keeps the 2-D non-dominated
set of (g2, g3) popped there and the goal one of (f2, f3) (staircase.py), both checked by binary
search after a test of the staircase's corners. Equal vectors count as dominated.

A label is also dropped when a label expanded at another node of its cell covers it: at its
heading-0 twin with a cost no worse, or up to ``graph.LEVEL_OFFSET_DEPTH`` levels up or down with a
cost that stays no worse after the offsets of ``graph.level_offsets`` (:func:`covered_elsewhere`;
docs/exact.md, "Cover across levels"). Those tests need all three objectives of the expanded
labels: each staircase row keeps the first one beside it (``pg1``, :func:`staircase.dominated3`).

One search loop serves both tri-objective kernels: :data:`namoa_dr` (exact, over labels) and
:data:`namoa_apex` (the (1+ε)-approximate search over apex-path pairs of apex.py, whose open
rows and merging apex.py defines). ``_label_search`` compiles the loop once for each, the
choice a closure constant, so neither kernel carries the other's branches.

The kernel and its helpers are compiled without numba's reference counting (``_nrt=False``):
they never allocate, and the atomic increments and decrements of array reference counts that
numba otherwise emits around every helper call took a sixth of the search time (TestCase2_1:
29 s -> 24 s).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from flyover.solvers.exact.apex import apex_insert
from flyover.solvers.exact.heap import pop_top, push_or_lower, sift_down
from flyover.solvers.exact.open_lists import open_dominated3, open_insert3, take_open
from flyover.solvers.exact.search_state import (
    BUDGET,
    DONE,
    GROW_BOUND,
    HEAP_SIZE,
    MAX_CAP,
    N_LOWER,
    N_SOL,
    OMAX_CAP,
    POPS,
    PUSHES,
    RECENT,
    ROOM,
    close_label,
    growth,
)
from flyover.solvers.exact.staircase import dominated3, dominated_c, insert_c3


@njit(cache=True, _nrt=False, inline="always")
def recent_dominates(recent, node, a, b, d):
    for i in range(node * RECENT, node * RECENT + RECENT):
        if recent[i, 0] <= a and recent[i, 1] <= b and recent[i, 2] <= d:
            return True
    return False


@njit(cache=True, _nrt=False, inline="always")
def record_lower(lower, c, a, b, d):
    """Add (a, b, d) to the apex search's lower-bound set (the caller has checked the room)."""
    k = c[N_LOWER]
    lower[k, 0], lower[k, 1], lower[k, 2] = a, b, d
    c[N_LOWER] = k + 1


@njit(cache=True, _nrt=False, inline="always")
def covered_elsewhere(node, g1, g2, g3, pool, pg1, fstart, fsize, fmeta, offs):
    """Is a label at ``node`` with cost g covered by a label expanded at a state ``d`` = 1, 2, ...
    levels up or down in the same cell, heading the same or 0 (so its moves include this node's),
    whose cost plus ``offs`` (graph.level_offsets: the most a step from there costs more than the
    same step from here) is no worse? Then every path through this label costs no less than the
    one through that label with the same steps after it."""
    s = node // 3
    heading = node - 3 * s
    for j in range(offs.shape[1]):
        o1 = offs[s, j, 0]
        if o1 == np.inf:
            continue
        d = j // 2 + 1
        other = 3 * (s + d if j % 2 == 0 else s - d)
        x1, x2, x3 = g1 - o1, g2 - offs[s, j, 1], g3 - offs[s, j, 2]
        if dominated3(pool, pg1, fstart, fsize, fmeta, other + heading, x1, x2, x3):
            return True
        if heading != 0 and dominated3(pool, pg1, fstart, fsize, fmeta, other, x1, x2, x3):
            return True
    return False


@njit(cache=True, _nrt=False, inline="always")
def drop_dominated_open(
    node,
    twin,
    goal,
    h1,
    h2,
    scale,
    max_pops,
    c,
    pool,
    pg1,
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
    lower,
    lower_room,
):
    """After a pop: the node's next open labels that would be dropped when popped leave now (the goal test
    on f scaled by ``scale``: 1 for an exact search, 1 + eps for A*pex), then the node is re-keyed by its
    new first open label or leaves the heap. ``lower`` (apex searches; empty otherwise): the f of
    each label the goal test drops goes into the lower-bound set, as long as ``lower_room`` rows
    stay free in it (the pop's children may each add one: those rows are theirs)."""
    while osize[node] > 0 and c[POPS] < max_pops:
        j = ostart[node]
        a1, a2, a3 = opool[j, 0], opool[j, 1], opool[j, 2]
        if dominated_c(pool, fstart, fsize, fmeta, goal, (a2 + h1) * scale, (a3 + h2) * scale):
            if len(lower) > 0:
                if c[N_LOWER] + lower_room >= len(lower):
                    break  # (the label stays open: it is dropped when popped)
                record_lower(lower, c, a1 + h[node, 0], a2 + h1, a3 + h2)
        elif not (
            dominated_c(pool, fstart, fsize, fmeta, node, a2, a3)
            or (twin != node and dominated3(pool, pg1, fstart, fsize, fmeta, twin, a1, a2, a3))
        ):
            break
        take_open(ostart, ocap, osize, c, node, 1)
    if osize[node] > 0:
        j = ostart[node]
        for x in range(3):
            keys[node, x] = opool[j, x] + h[node, x]
        sift_down(nheap, npos, keys, 0, c[HEAP_SIZE])
    else:
        c[HEAP_SIZE] = pop_top(nheap, npos, keys, c[HEAP_SIZE])


def _label_search(apex: bool):
    """The search loop, compiled once per ``apex`` (a closure constant, so each kernel holds only
    its own branches): NAMOA*dr over labels (``apex`` False) or over apex-path pairs (True)."""

    @njit(cache=True, _nrt=False)
    def search(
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
        pg1,
        recent,
        opool,
        opar,
        ostart,
        osize,
        ocap,
        new,
        lower,
        offs,
    ):
        goal = len(fstart) - 1
        while c[HEAP_SIZE] > 0:
            if c[POPS] >= max_pops:
                return BUDGET
            if apex and c[N_LOWER] + max_degree + 2 > len(lower):
                return GROW_BOUND
            grow = growth(  # the staircases' pool: room for two relocations
                c, lnode, sol_label, pool, 4 * max(c[MAX_CAP], 4) + 8, opool, max_degree * 2 * max(c[OMAX_CAP], 4) + 8
            )
            if grow != ROOM:
                return grow
            node = nheap[0]
            twin = node - node % 3
            i = ostart[node]
            g1, g2, g3, parent = opool[i, 0], opool[i, 1], opool[i, 2], opar[i]
            if apex:  # the representative path's cost
                r1, r2, r3 = opool[i, 3], opool[i, 4], opool[i, 5]
            else:
                r1, r2, r3 = g1, g2, g3
            take_open(ostart, ocap, osize, c, node, 1)
            h1, h2 = h[node, 1], h[node, 2]
            a2, a3 = ((g2 + h1) * eps_scale, (g3 + h2) * eps_scale) if apex else (g2 + h1, g3 + h2)
            goal_drops = dominated_c(pool, fstart, fsize, fmeta, goal, a2, a3)
            if apex and (goal_drops or is_goal[node]):  # every point the pair stands for is >= its f
                record_lower(lower, c, g1 + h[node, 0], g2 + h1, g3 + h2)
            expand = not (
                goal_drops
                or dominated_c(pool, fstart, fsize, fmeta, node, g2, g3)
                or (twin != node and dominated3(pool, pg1, fstart, fsize, fmeta, twin, g1, g2, g3))
            )
            if expand:
                fmeta[node, 0] = g1
                insert_c3(pool, pg1, fstart, fsize, fcap, fmeta, c, node, g2, g3, g1)
                if is_goal[node]:
                    # (exact: the goal test above has shown (g2, g3) not dominated there, h being 0)
                    if not apex or not dominated_c(pool, fstart, fsize, fmeta, goal, r2, r3):
                        insert_c3(pool, pg1, fstart, fsize, fcap, fmeta, c, goal, r2, r3, r1)
                elif covered_elsewhere(node, g1, g2, g3, pool, pg1, fstart, fsize, fmeta, offs):
                    # covered at another level: not expanded, yet in the staircase (what it
                    # dominates here, the label covering it covers too)
                    expand = False
            # the next open labels of the node that would be dropped when popped leave now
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
                pg1,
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
                lower,
                max_degree + 1,
            )
            if not expand:
                continue
            label = close_label(c, lnode, lparent, node, parent)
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
                if f2 == np.inf:
                    continue
                if apex:
                    if dominated_c(pool, fstart, fsize, fmeta, goal, f2 * eps_scale, f3 * eps_scale):
                        record_lower(lower, c, g1 + costs[k, 0] + h[t, 0], f2, f3)
                        continue
                elif dominated_c(pool, fstart, fsize, fmeta, goal, f2, f3):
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
                    if dominated3(pool, pg1, fstart, fsize, fmeta, t0, n1, n2, n3):
                        continue
                if recent_dominates(recent, t, n1, n2, n3):
                    continue
                if not is_goal[t] and covered_elsewhere(t, n1, n2, n3, pool, pg1, fstart, fsize, fmeta, offs):
                    continue
                if apex:
                    new[0], new[1], new[2] = n1, n2, n3
                    new[3], new[4], new[5] = r1 + costs[k, 0], r2 + costs[k, 1], r3 + costs[k, 2]
                    where = apex_insert(opool, opar, ostart, osize, ocap, c, t, new, label, eps_scale)
                else:
                    where = open_insert3(opool, opar, ostart, osize, ocap, c, t, n1, n2, n3, label)
                if where == 0:
                    continue
                slot = t * RECENT + (c[PUSHES] % RECENT)
                recent[slot, 0], recent[slot, 1], recent[slot, 2] = n1, n2, n3
                c[PUSHES] += 1
                if where == 1:  # (the node's first open entry: the new label, or a pair merged with it)
                    j = ostart[t]
                    for x in range(3):
                        keys[t, x] = opool[j, x] + h[t, x]
                    c[HEAP_SIZE] = push_or_lower(nheap, npos, keys, t, c[HEAP_SIZE])
        return DONE

    return search


namoa_dr = _label_search(False)
namoa_dr.__doc__ = """Tri-objective NAMOA* with dimensionality reduction and one heap entry per node. Returns a
status; ``eps_scale`` (1) and ``new`` are unused (the arguments are :data:`namoa_apex`'s). A
generated label is dropped when the 2-D (g2, g3) set of the labels expanded at its node or
the goal's (f2, f3) set covers it, when an open label of its node is no worse (open labels
it dominates are removed), and, for a state entered northwards or southwards, when an open
label of the same state with heading 0 (which has every continuation) or one of the last
RECENT labels generated there is no worse, or when a label expanded there is (the twin's
staircase with the first objective of each row), and when a label expanded at another level
of the cell covers it (:func:`covered_elsewhere`). A popped label is tested again in the
same ways; one covered at another level still enters its node's staircase. Before the node's
open segment is searched, the last RECENT labels generated at the node itself are compared
with the new one (a label among them that has left the open list was expanded or is
dominated by one that was or is open, so this drops nothing the open-list test would keep).
After a pop, the labels now first in the node's segment that these tests drop (the
staircases only grow) are taken out before the heap is updated, so they cost no heap
operation each.

The goal's staircase is tested before the node's: it is in cache and rejects more
(on TestCase2_1 it rejects 51 % of the relaxations, the node's 40 %)."""

namoa_apex = _label_search(True)
namoa_apex.__doc__ = """NAMOA*dr over apex-path pairs (apex.py): open rows of WIDTH columns (the apex, then the
representative's cost), ``new`` a scratch row of WIDTH floats, ``eps_scale`` = 1 + eps. The
tests on apexes are NAMOA*dr's, the goal tests on f scaled by ``eps_scale``; a goal solution
is the representative path, and the goal's staircase holds the (f2, f3) of the solutions (a
solution another one dominates is not put in it)."""
