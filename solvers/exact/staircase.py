"""2-D non-dominated sets ("staircases") in segments of a shared pool, one per node (numba).

A node's staircase holds points (a, b) sorted by a, b strictly decreasing. BOA* keeps one of
the (g1, g2) expanded at each heading-0 node; NAMOA*dr one of the (g2, g3) expanded at every
node and one of the goal's (f2, f3). Membership tests and insertions are binary searches; a
segment that is full moves to the end of the pool with half as much room again (the caller grows the
pool between kernel calls, see search_state.py). NAMOA*dr also keeps each staircase's corners
in a row of ``fmeta`` (``dominated_c``, ``insert_c3``), which decides most tests without the
segment, and beside each row the first objective of its label (``pg1``, for ``dominated3``).

BOA*'s open lists (open_lists.py) are such staircases too, with a parent per row: :func:`place`
is the one insertion of both.
"""

from __future__ import annotations

from numba import njit

from flyover.solvers.exact.search_state import MAX_CAP, POOL_USED, grown


@njit(cache=True, _nrt=False, inline="always")
def _upper(pool, start, size, a):
    """Number of elements with first coordinate <= a (they are sorted by it)."""
    lo, hi = 0, size
    while lo < hi:
        mid = (lo + hi) >> 1
        if pool[start + mid, 0] <= a:
            lo = mid + 1
        else:
            hi = mid
    return lo


@njit(cache=True, _nrt=False)
def dominated(pool, fstart, fsize, node, a, b):
    """Is (a, b) no better than an element of ``node``'s staircase (sorted by a, b decreasing)?"""
    size = fsize[node]
    if size == 0:
        return False
    k = _upper(pool, fstart[node], size, a)
    return k > 0 and pool[fstart[node] + k - 1, 1] <= b


@njit(cache=True, _nrt=False, inline="always")
def dominated_c(pool, fstart, fsize, fmeta, node, a, b):
    """:func:`_dominated` that first decides from the staircase's corners in ``fmeta`` (least
    first coordinate, greatest first coordinate, least second coordinate; inf when empty)."""
    if a < fmeta[node, 1] or b < fmeta[node, 3]:  # (also when the staircase is empty)
        return False
    if a >= fmeta[node, 2]:  # the last element (least b) has a no greater
        return True
    start = fstart[node]
    return pool[start + _upper(pool, start, fsize[node], a) - 1, 1] <= b  # (_upper is inlined: no call)


@njit(cache=True, _nrt=False, inline="always")
def insert_c3(pool, pg1, fstart, fsize, fcap, fmeta, c, node, a, b, g1):
    """Insert (a, b), known not to be dominated, removing the rows it dominates, and keep the
    staircase's corners in ``fmeta`` up to date and, in ``pg1`` beside each row, the first
    objective of the label the row came from (for :func:`dominated3`)."""
    start, size = fstart[node], fsize[node]
    lo = first_not_below(pool, start, size, a)
    place(pool, pg1, fstart, fsize, fcap, c, POOL_USED, MAX_CAP, node, start, size, lo, a, b, g1, True)
    start, last = fstart[node], fstart[node] + fsize[node] - 1
    fmeta[node, 1], fmeta[node, 2], fmeta[node, 3] = pool[start, 0], pool[last, 0], pool[last, 1]


@njit(cache=True, _nrt=False, inline="always")
def dominated3(pool, pg1, fstart, fsize, fmeta, node, x1, a, b):
    """Is (x1, a, b) no better than a row of ``node``'s staircase, its first objective from
    ``pg1``? The rows no worse in (a, b) are those with a first coordinate <= a and a second
    <= b: a run of the segment ending at the last row with a first coordinate <= a."""
    if a < fmeta[node, 1] or b < fmeta[node, 3]:
        return False
    start = fstart[node]
    i = start + _upper(pool, start, fsize[node], a) - 1
    while i >= start and pool[i, 1] <= b:
        if pg1[i] <= x1:
            return True
        i -= 1
    return False


@njit(cache=True, _nrt=False, inline="always")
def first_not_below(pool, start, size, a):
    """The first of the ``size`` rows from ``start`` (sorted by the first coordinate) whose first
    coordinate is >= a (``size`` if none)."""
    lo, hi = 0, size
    while lo < hi:
        mid = (lo + hi) >> 1
        if pool[start + mid, 0] < a:
            lo = mid + 1
        else:
            hi = mid
    return lo


@njit(cache=True, _nrt=False, inline="always")
def place(pool, par, fstart, fsize, fcap, c, used, max_cap, node, start, size, lo, a, b, parent, parents):
    """Put (a, b) at row ``lo`` of ``node``'s segment of ``size`` rows from ``start`` (the first
    row whose first coordinate is >= a; (a, b) is not dominated there), dropping the rows after it
    that it dominates. A full segment first moves to the end of the pool (counter ``c[used]``)
    with half as much room again (``c[max_cap]``: the largest room). With ``parents`` (a constant of the
    caller), ``par`` holds a parent per row, moved with the rows, and the new row's is ``parent``;
    else ``par`` is not read. Returns 1 if placed at the front, else 2."""
    q = lo
    while q < size and pool[start + q, 1] >= b:
        q += 1
    removed = q - lo
    if removed == 0 and size == fcap[node]:
        cap = grown(fcap[node])
        new = c[used]
        for i in range(size):
            pool[new + i, 0] = pool[start + i, 0]
            pool[new + i, 1] = pool[start + i, 1]
            if parents:
                par[new + i] = par[start + i]
        c[used] += cap
        c[max_cap] = max(c[max_cap], cap)
        fstart[node], fcap[node], start = new, cap, new
    if removed == 0:
        for i in range(size, lo, -1):
            pool[start + i, 0] = pool[start + i - 1, 0]
            pool[start + i, 1] = pool[start + i - 1, 1]
            if parents:
                par[start + i] = par[start + i - 1]
    elif removed > 1:
        for i in range(q, size):
            pool[start + i - removed + 1, 0] = pool[start + i, 0]
            pool[start + i - removed + 1, 1] = pool[start + i, 1]
            if parents:
                par[start + i - removed + 1] = par[start + i]
    pool[start + lo, 0] = a
    pool[start + lo, 1] = b
    if parents:
        par[start + lo] = parent
    fsize[node] = size - removed + 1
    return 1 if lo == 0 else 2


@njit(cache=True, _nrt=False)
def insert(pool, fstart, fsize, fcap, c, node, a, b):
    """Insert (a, b), known not to be dominated, removing the elements it dominates."""
    start, size = fstart[node], fsize[node]
    lo = first_not_below(pool, start, size, a)
    place(pool, fcap, fstart, fsize, fcap, c, POOL_USED, MAX_CAP, node, start, size, lo, a, b, 0, False)
