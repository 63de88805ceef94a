"""Per-node open lists of the label-setting searches (numba): each node's open labels (g, parent
closed label) sorted lexicographically in a segment of a shared pool, so that the heap holds
one entry per node (as in the bi-objective Dijkstra of Maristany de las Casas et al. 2021),
keyed by the f of the node's first open label, and a label dominated by a later one at its node
leaves the segment at once instead of being popped and discarded.

Two objectives: a node's open labels are mutually non-dominated (g2 strictly decreasing), kept
so by binary search on insertion. Three: the insertion compares the new label with the SCAN
labels on each side of its place only; a dominated label the scan misses is dropped when popped.
"""

from __future__ import annotations

from numba import njit

from flyover.solvers.exact.search_state import OMAX_CAP, OPOOL_USED, POPS, grown
from flyover.solvers.exact.staircase import first_not_below, place


@njit(cache=True, _nrt=False, inline="always")
def take_open(ostart, ocap, osize, c, node, n):
    """Take the first ``n`` open labels off ``node``'s segment, counted as popped."""
    ostart[node] += n
    ocap[node] -= n
    osize[node] -= n
    c[POPS] += n


@njit(cache=True)
def open_insert(opool, opar, ostart, osize, ocap, c, node, a, b, parent):
    """Insert the open label (a, b) of ``node`` unless an open label there is no worse; remove
    the open labels it dominates. Returns 1 if inserted at the front of the segment, 2 if
    inserted elsewhere, 0 if dominated."""
    start, size = ostart[node], osize[node]
    lo = first_not_below(opool, start, size, a)
    if lo > 0 and opool[start + lo - 1, 1] <= b:
        return 0
    if lo < size and opool[start + lo, 0] == a and opool[start + lo, 1] <= b:
        return 0
    return place2(opool, opar, ostart, osize, ocap, c, node, start, size, lo, a, b, parent)


@njit(cache=True, _nrt=False, inline="always")
def place2(opool, opar, ostart, osize, ocap, c, node, start, size, lo, a, b, parent):
    """Put the open label (a, b) at row ``lo`` of ``node``'s segment (the first row whose first
    coordinate is >= a, the label not dominated there), dropping the rows after it that it
    dominates and growing the segment when it is full (staircase.place, with the parents).
    Returns 1 if placed at the front, else 2."""
    return place(opool, opar, ostart, osize, ocap, c, OPOOL_USED, OMAX_CAP, node, start, size, lo, a, b, parent, True)


@njit(cache=True, _nrt=False, inline="always")
def lex_less3(pool, i, a, b, d):
    return pool[i, 0] < a or (pool[i, 0] == a and (pool[i, 1] < b or (pool[i, 1] == b and pool[i, 2] < d)))


SCAN = 8  # open labels compared with a new one on each side of its place (the filter is optional)


@njit(cache=True, _nrt=False)
def lex_position(opool, start, size, a, b, d):
    """Number of the node's open labels lexicographically less than (a, b, d)."""
    lo, hi = 0, size
    while lo < hi:
        mid = (lo + hi) >> 1
        if lex_less3(opool, start + mid, a, b, d):
            lo = mid + 1
        else:
            hi = mid
    return lo


@njit(cache=True, _nrt=False, inline="always")
def copy_row(opool, opar, src, dst):
    for x in range(opool.shape[1]):
        opool[dst, x] = opool[src, x]
    opar[dst] = opar[src]


@njit(cache=True, _nrt=False, inline="always")
def covered_before(opool, start, p, b, d):
    """Is one of the SCAN rows before place p no worse than (b, d) in the last two objectives?
    (Rows before p are lexicographically no greater, so this is 3-D dominance.)"""
    for i in range(start + p - 1, max(start - 1, start + p - 1 - SCAN), -1):
        if opool[i, 1] <= b and opool[i, 2] <= d:
            return True
    return False


@njit(cache=True, _nrt=False, inline="always")
def drop_covered_after(opool, opar, start, size, p, b, d):
    """Remove those of the SCAN rows from place p on that (b, d) dominates (they are
    lexicographically greater); returns the new size."""
    end = min(size, p + SCAN)
    kept = p
    for i in range(p, end):
        if opool[start + i, 1] >= b and opool[start + i, 2] >= d:
            continue
        if kept != i:
            copy_row(opool, opar, start + i, start + kept)
        kept += 1
    removed = end - kept
    if removed > 0:
        for i in range(end, size):
            copy_row(opool, opar, start + i, start + i - removed)
    return size - removed


@njit(cache=True, _nrt=False, inline="always")
def open_slot(opool, opar, ostart, osize, ocap, c, node, size, p):
    """Make place p free in the node's segment of ``size`` rows (relocating the segment to the end
    of the pool with half as much room again when it is full); returns the row to write, and the segment
    then has size + 1 rows."""
    start = ostart[node]
    if size == ocap[node]:
        cap = grown(ocap[node])
        moved = c[OPOOL_USED]
        for i in range(size):
            copy_row(opool, opar, start + i, moved + i)
        c[OPOOL_USED] += cap
        c[OMAX_CAP] = max(c[OMAX_CAP], cap)
        ostart[node], ocap[node], start = moved, cap, moved
    for i in range(size, p, -1):
        copy_row(opool, opar, start + i - 1, start + i)
    osize[node] = size + 1
    return start + p


@njit(cache=True, _nrt=False, inline="always")
def covered_at(opool, start, size, p, a, b, d):
    """Is (a, b, d), whose lexicographic place among the ``size`` rows from ``start`` is p, no
    better than one of the SCAN rows before p (:func:`covered_before`) or equal to the row at p?"""
    if covered_before(opool, start, p, b, d):
        return True
    return p < size and opool[start + p, 0] == a and opool[start + p, 1] == b and opool[start + p, 2] == d


@njit(cache=True, _nrt=False)
def open_dominated3(opool, ostart, osize, node, a, b, d):
    """Is one of the SCAN open labels of ``node`` just before (a, b, d) in lexicographic order
    no worse than it? (Only labels lexicographically no greater can be.)"""
    start = ostart[node]
    return covered_at(opool, start, osize[node], lex_position(opool, start, osize[node], a, b, d), a, b, d)


@njit(cache=True, _nrt=False)
def open_insert3(opool, opar, ostart, osize, ocap, c, node, a, b, d, parent):
    """Insert (a, b, d) in the node's lexicographically sorted open list unless one of the SCAN
    labels before it (or an equal one) is no worse (the test of :func:`open_dominated3`, on the
    one binary search); of the SCAN labels after it, drop those it dominates. Returns 1 if it is
    now first, 2 if elsewhere, 0 if dominated. Labels missed by the bounded scans are dropped
    when popped instead (the labels that cover them pop first)."""
    start, size = ostart[node], osize[node]
    p = lex_position(opool, start, size, a, b, d)
    if covered_at(opool, start, size, p, a, b, d):
        return 0
    size = drop_covered_after(opool, opar, start, size, p, b, d)
    row = open_slot(opool, opar, ostart, osize, ocap, c, node, size, p)
    opool[row, 0], opool[row, 1], opool[row, 2] = a, b, d
    opar[row] = parent
    return 1 if p == 0 else 2
