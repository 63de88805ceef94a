"""Tri-objective (1+ε)-approximate search with apex-path pairs (after A*pex, Zhang, Salzman,
Kumar, Felner, Hernández, Koenig 2022) on NAMOA*dr's machinery, numba: this module holds the
pairs' open-list operations; the search loop is NAMOA*dr's (``namoa.namoa_apex``).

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

from numba import njit

from flyover.solvers.exact.open_lists import covered_at, drop_covered_after, lex_less3, lex_position, open_slot

WIDTH = 6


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
    return q, drop_covered_after(opool, opar, start, size, q + 1, opool[start + q, 1], opool[start + q, 2])


@njit(cache=True, _nrt=False)
def apex_insert(opool, opar, ostart, osize, ocap, c, node, new, parent, eps_scale):
    """Add the pair ``new`` to the node's open list: dropped if an open apex just before it is no
    worse, else merged with the open pair just before or just after it if that keeps a
    representative within bounds, else inserted as in :func:`open_lists.open_insert3`. Returns 1 if
    the node's first entry changed, 2 if another did, 0 if nothing changed."""
    a, b, d = new[0], new[1], new[2]
    start, size = ostart[node], osize[node]
    p = lex_position(opool, start, size, a, b, d)
    if covered_at(opool, start, size, p, a, b, d):
        return 0
    for q in (p - 1, p):
        if 0 <= q < size and _try_merge(opool, opar, start + q, new, parent, eps_scale):
            q, osize[node] = _settle(opool, opar, start, size, q)
            return 1 if q == 0 else 2
    size = drop_covered_after(opool, opar, start, size, p, b, d)
    row = open_slot(opool, opar, ostart, osize, ocap, c, node, size, p)
    for x in range(WIDTH):
        opool[row, x] = new[x]
    opar[row] = parent
    return 1 if p == 0 else 2
