"""The label-setting kernels (numba): bi-objective A* (BOA*, Hernández et al. 2020) and
tri-objective NAMOA* with dimensionality reduction (Pulido, Mandow, Pérez de la Cruz 2015) over
the CSR arrays of the augmented state graph.

Written by hand because no maintained Python library does multi-objective label setting on a
graph of this size; the kernels are plain array loops so numba compiles them (cached on disk).
NAMOA*dr and its helpers (and the staircase helpers BOA* shares) are compiled without numba's
reference counting (``_nrt=False``): they never allocate, and the atomic increments and
decrements of array reference counts that numba otherwise emits around every helper call took
a sixth of the tri-objective search time (TestCase2_1: 29 s -> 24 s).
A kernel runs until the open list is empty or ``max_pops`` labels have been popped, and returns a
status; it never allocates: when an array is full it returns and the caller (pareto.py) grows it
and calls again, and the caller checks the time budget between calls. The search state lives in
the arrays of :class:`SearchState` so a call resumes where the last one stopped.

Labels are popped in lexicographic order of f = g + h (h: the exact single-objective distances
to the goal, consistent). BOA*: a label at node n survives if its g2 is below every g2 popped
at n before and its f2 below every goal solution's. NAMOA*dr: labels popped earlier at the same
node are lexicographically no greater, so dominance needs only the last two objectives: each node
keeps the 2-D non-dominated set of (g2, g3) popped there (sorted by g2) and the goal keeps one
of (f2, f3); both are checked by binary search, after a test of the staircase's corners (kept
per node in one row of ``fmeta``) that decides most cases without touching the segment. Equal
vectors count as dominated (one path per cost vector is kept).

The open list holds at most one entry per node (as in the bi-objective Dijkstra of Maristany de
las Casas et al. 2021): each node keeps its open labels sorted, in a segment of a shared pool,
and the heap orders the nodes by the f of their first open label. A label dominated by a later
one at its node is removed from the segment at once instead of being popped and discarded.
"""

from __future__ import annotations

import numpy as np
from numba import njit

DONE, BUDGET, GROW_OPEN, GROW_CLOSED, GROW_SOLUTIONS, GROW_POOL = 0, 1, 2, 3, 4, 5
# counters: indices into the int64 array that holds the scalar search state
# (HEAP_SIZE: nodes in the heap; PUSHES: labels put in the open list; *_USED, *MAX_CAP: pools)
HEAP_SIZE, N_CLOSED, N_SOL, POPS, PUSHES, POOL_USED, MAX_CAP, OPOOL_USED, OMAX_CAP = range(9)
N_COUNTERS = 9


class SearchState:
    """All arrays of a resumable search (grown by the caller when a kernel asks)."""

    def __init__(self, n_nodes: int, dims: int, start_node: int, start_f, closed_cap=1 << 16,
                 sol_cap=1 << 10, pool_cap=1 << 16, open_cap=1 << 16, max_degree=0):
        self.dims = dims
        self.max_degree = max_degree
        self.counters = np.zeros(N_COUNTERS, dtype=np.int64)
        self.lnode = np.zeros(closed_cap, dtype=np.int32)  # closed labels: node, parent
        self.lparent = np.zeros(closed_cap, dtype=np.int64)
        self.sol_label = np.zeros(sol_cap, dtype=np.int64)
        self.sol_g = np.zeros((sol_cap, dims))
        self.g2min = np.full(n_nodes, np.inf)  # BOA*
        # 2-D staircases of expanded labels (BOA*: heading-0 nodes' (g1, g2); NAMOA*dr: every
        # node's (g2, g3), the last one the goal's (f2, f3))
        self.fstart = np.full(n_nodes + 1, -1, dtype=np.int64)
        self.fsize = np.zeros(n_nodes + 1, dtype=np.int64)
        self.fcap = np.zeros(n_nodes + 1, dtype=np.int64)
        self.pool = np.zeros((pool_cap, 2))
        self.recent = np.full((n_nodes * RECENT, 3), np.inf) if dims == 3 else np.zeros((0, 3))
        # NAMOA*dr, per node (the last row the goal's): the g1 of the last label expanded there
        # and the staircase's corners (least a, greatest a, least b), so most dominance tests
        # need neither the segment nor its offsets
        self.fmeta = np.full((n_nodes + 1 if dims == 3 else 0, 4), np.inf)
        # the open list: a heap of nodes keyed by the f of their first open label
        self.heap = np.zeros(n_nodes, dtype=np.int64)
        self.npos = np.full(n_nodes, -1, dtype=np.int64)
        self.k1, self.k2 = np.zeros(n_nodes), np.zeros(n_nodes)  # BOA*
        self.keys = np.zeros((n_nodes, dims))  # NAMOA*dr
        # per-node open labels (g, parent closed label) in segments of a shared pool
        self.opool = np.zeros((open_cap, dims))
        self.opar = np.zeros(open_cap, dtype=np.int64)
        self.ostart = np.zeros(n_nodes, dtype=np.int64)
        self.osize = np.zeros(n_nodes, dtype=np.int64)
        self.ocap = np.zeros(n_nodes, dtype=np.int64)
        # the start label
        self.heap[0], self.npos[start_node] = start_node, 0
        self.k1[start_node], self.k2[start_node] = start_f[0], start_f[1]
        self.keys[start_node] = start_f
        self.opar[0] = -1
        self.osize[start_node], self.ocap[start_node] = 1, 4
        self.counters[HEAP_SIZE] = 1
        self.counters[OPOOL_USED] = 4

    def _grow_open_pool(self):
        """Copy the open segments compactly into a larger pool."""
        live = int(self.osize.sum())
        reserve = self.max_degree * 2 * max(int(self.counters[OMAX_CAP]), 4) + 8
        size = max(2 * len(self.opool), 4 * live + 2 * reserve)
        pool, parent = np.zeros((size, self.dims)), np.zeros(size, dtype=np.int64)
        self.counters[OPOOL_USED] = compact_open(self.opool, self.opar, self.ostart, self.osize, self.ocap,
                                                 pool, parent)
        self.counters[OMAX_CAP] = int(self.ocap.max())
        self.opool, self.opar = pool, parent

    def grow(self, status: int):
        if status == GROW_OPEN:
            self._grow_open_pool()
        elif status == GROW_CLOSED:
            self.lnode, self.lparent = _doubled(self.lnode), _doubled(self.lparent)
        elif status == GROW_SOLUTIONS:
            self.sol_label, self.sol_g = _doubled(self.sol_label), _doubled(self.sol_g)
        elif status == GROW_POOL:
            self.pool = _doubled(self.pool)

    @property
    def n_closed(self) -> int:
        return int(self.counters[N_CLOSED])

    @property
    def n_solutions(self) -> int:
        return int(self.counters[N_SOL])


def _doubled(array: np.ndarray) -> np.ndarray:
    out = np.zeros((2 * len(array),) + array.shape[1:], dtype=array.dtype)
    out[:len(array)] = array
    return out


# -- 2-D non-dominated sets in a shared pool (NAMOA*dr) ----------------------------------------

@njit(cache=True, _nrt=False)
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
def _dominated(pool, fstart, fsize, node, a, b):
    """Is (a, b) no better than an element of ``node``'s staircase (sorted by a, b decreasing)?"""
    size = fsize[node]
    if size == 0:
        return False
    k = _upper(pool, fstart[node], size, a)
    return k > 0 and pool[fstart[node] + k - 1, 1] <= b


@njit(cache=True, _nrt=False, inline="always")
def _dominated_c(pool, fstart, fsize, fmeta, node, a, b):
    """:func:`_dominated` that first decides from the staircase's corners in ``fmeta`` (least
    first coordinate, greatest first coordinate, least second coordinate; inf when empty)."""
    if a < fmeta[node, 1] or b < fmeta[node, 3]:  # (also when the staircase is empty)
        return False
    if a >= fmeta[node, 2]:  # the last element (least b) has a no greater
        return True
    start = fstart[node]
    lo, hi = 0, fsize[node]  # _upper written out: a call here would cost one per relaxation
    while lo < hi:
        mid = (lo + hi) >> 1
        if pool[start + mid, 0] <= a:
            lo = mid + 1
        else:
            hi = mid
    return pool[start + lo - 1, 1] <= b


@njit(cache=True, _nrt=False, inline="always")
def _insert_c(pool, fstart, fsize, fcap, fmeta, c, node, a, b):
    """:func:`_insert` that keeps the staircase's corners in ``fmeta`` up to date."""
    _insert(pool, fstart, fsize, fcap, c, node, a, b)
    start, last = fstart[node], fstart[node] + fsize[node] - 1
    fmeta[node, 1], fmeta[node, 2], fmeta[node, 3] = pool[start, 0], pool[last, 0], pool[last, 1]


@njit(cache=True, _nrt=False)
def _insert(pool, fstart, fsize, fcap, c, node, a, b):
    """Insert (a, b), known not to be dominated, removing the elements it dominates."""
    start, size = fstart[node], fsize[node]
    lo, hi = 0, size  # first element with first coordinate >= a
    while lo < hi:
        mid = (lo + hi) >> 1
        if pool[start + mid, 0] < a:
            lo = mid + 1
        else:
            hi = mid
    q = lo
    while q < size and pool[start + q, 1] >= b:
        q += 1
    removed = q - lo
    if removed == 0 and size == fcap[node]:
        cap = max(4, 2 * fcap[node])
        new = c[POOL_USED]
        for i in range(size):
            pool[new + i, 0] = pool[start + i, 0]
            pool[new + i, 1] = pool[start + i, 1]
        c[POOL_USED] += cap
        c[MAX_CAP] = max(c[MAX_CAP], cap)
        fstart[node], fcap[node], start = new, cap, new
    if removed == 0:
        for i in range(size, lo, -1):
            pool[start + i, 0] = pool[start + i - 1, 0]
            pool[start + i, 1] = pool[start + i - 1, 1]
    elif removed > 1:
        for i in range(q, size):
            pool[start + i - removed + 1, 0] = pool[start + i, 0]
            pool[start + i - removed + 1, 1] = pool[start + i, 1]
    pool[start + lo, 0] = a
    pool[start + lo, 1] = b
    fsize[node] = size - removed + 1


# -- the searches -------------------------------------------------------------------------------

RECENT = 4  # generated labels remembered per node by NAMOA*dr's cheap dominance filter


@njit(cache=True, _nrt=False, inline="always")
def _recent_dominates(recent, node, a, b, d):
    for i in range(node * RECENT, node * RECENT + RECENT):
        if recent[i, 0] <= a and recent[i, 1] <= b and recent[i, 2] <= d:
            return True
    return False


@njit(cache=True)
def trace(lnode, lparent, labels):
    """Nodes of the paths ending at the given closed labels, flat, with offsets."""
    lengths = np.zeros(len(labels), dtype=np.int64)
    for i in range(len(labels)):
        label = labels[i]
        while label >= 0:
            lengths[i] += 1
            label = lparent[label]
    offsets = np.zeros(len(labels) + 1, dtype=np.int64)
    for i in range(len(labels)):
        offsets[i + 1] = offsets[i] + lengths[i]
    nodes = np.zeros(offsets[-1], dtype=np.int64)
    for i in range(len(labels)):
        label = labels[i]
        pos = offsets[i + 1] - 1
        while label >= 0:
            nodes[pos] = lnode[label]
            pos -= 1
            label = lparent[label]
    return nodes, offsets


# -- BOA* with one open-list entry per node -----------------------------------------------------
# A node's open labels are sorted by g1 (so by f, h being fixed per node) and mutually
# non-dominated (g2 strictly decreasing).

@njit(cache=True, inline="always")
def _key_less(k1, k2, a, b):
    return k1[a] < k1[b] or (k1[a] == k1[b] and k2[a] < k2[b])


@njit(cache=True)
def _nheap_up(heap, pos, k1, k2, i):
    node = heap[i]
    while i > 0:
        parent = (i - 1) >> 1
        if not _key_less(k1, k2, node, heap[parent]):
            break
        heap[i] = heap[parent]
        pos[heap[i]] = i
        i = parent
    heap[i] = node
    pos[node] = i


@njit(cache=True)
def _nheap_down(heap, pos, k1, k2, i, size):
    node = heap[i]
    while True:
        child = 2 * i + 1
        if child >= size:
            break
        if child + 1 < size and _key_less(k1, k2, heap[child + 1], heap[child]):
            child += 1
        if _key_less(k1, k2, heap[child], node):
            heap[i] = heap[child]
            pos[heap[i]] = i
            i = child
        else:
            break
    heap[i] = node
    pos[node] = i


@njit(cache=True)
def _open_insert(opool, opar, ostart, osize, ocap, c, node, a, b, parent):
    """Insert the open label (a, b) of ``node`` unless an open label there is no worse; remove
    the open labels it dominates. Returns 1 if inserted at the front of the segment, 2 if
    inserted elsewhere, 0 if dominated."""
    start, size = ostart[node], osize[node]
    lo, hi = 0, size  # first element with first coordinate >= a
    while lo < hi:
        mid = (lo + hi) >> 1
        if opool[start + mid, 0] < a:
            lo = mid + 1
        else:
            hi = mid
    if lo > 0 and opool[start + lo - 1, 1] <= b:
        return 0
    if lo < size and opool[start + lo, 0] == a and opool[start + lo, 1] <= b:
        return 0
    q = lo
    while q < size and opool[start + q, 1] >= b:
        q += 1
    removed = q - lo
    if removed == 0 and size == ocap[node]:
        cap = max(4, 2 * ocap[node])
        new = c[OPOOL_USED]
        for i in range(size):
            opool[new + i, 0] = opool[start + i, 0]
            opool[new + i, 1] = opool[start + i, 1]
            opar[new + i] = opar[start + i]
        c[OPOOL_USED] += cap
        c[OMAX_CAP] = max(c[OMAX_CAP], cap)
        ostart[node], ocap[node], start = new, cap, new
    if removed == 0:
        for i in range(size, lo, -1):
            opool[start + i, 0] = opool[start + i - 1, 0]
            opool[start + i, 1] = opool[start + i - 1, 1]
            opar[start + i] = opar[start + i - 1]
    elif removed > 1:
        for i in range(q, size):
            opool[start + i - removed + 1, 0] = opool[start + i, 0]
            opool[start + i - removed + 1, 1] = opool[start + i, 1]
            opar[start + i - removed + 1] = opar[start + i]
    opool[start + lo, 0] = a
    opool[start + lo, 1] = b
    opar[start + lo] = parent
    osize[node] = size - removed + 1
    return 1 if lo == 0 else 2


@njit(cache=True)
def compact_open(opool, opar, ostart, osize, ocap, new_pool, new_par):
    """Copy every open segment into fresh arrays (room to double each); returns the used size."""
    used = 0
    for node in range(len(ostart)):
        size = osize[node]
        if size == 0:
            ostart[node], ocap[node] = 0, 0
            continue
        s = ostart[node]
        for i in range(size):
            for d in range(opool.shape[1]):
                new_pool[used + i, d] = opool[s + i, d]
            new_par[used + i] = opar[s + i]
        ostart[node], ocap[node] = used, 2 * size
        used += 2 * size
    return used


@njit(cache=True)
def boa_star(indptr, target, edge, costs, h, is_goal, max_degree, max_pops,
                   c, nheap, npos, k1, k2, lnode, lparent, sol_label, sol_g, g2min,
                   fstart, fsize, fcap, pool, opool, opar, ostart, osize, ocap):
    """BOA* over the first two cost columns with one heap entry per node. Returns a status.

    Labels at a node pop in lexicographic order, so a label there is dominated by an earlier
    popped one exactly when its g2 is not below g2min; open labels of the node are filtered
    against each other on insertion. A label for a state entered northwards or southwards is
    also dropped when a label of the same state with heading 0 (which has every continuation)
    is no worse: open ones (its segment) and expanded ones (fstart/fsize: the 2-D staircase of
    the labels expanded at each node)."""
    g2_goal = sol_g[c[N_SOL] - 1, 1] if c[N_SOL] > 0 else np.inf
    while c[HEAP_SIZE] > 0:
        if c[POPS] >= max_pops:
            return BUDGET
        if c[N_CLOSED] >= len(lnode):
            return GROW_CLOSED
        if c[N_SOL] >= len(sol_label):
            return GROW_SOLUTIONS
        if c[POOL_USED] + 2 * max(c[MAX_CAP], 4) + 8 > len(pool):
            return GROW_POOL
        if c[OPOOL_USED] + max_degree * 2 * max(c[OMAX_CAP], 4) + 8 > len(opool):
            return GROW_OPEN
        node = nheap[0]
        i = ostart[node]
        g1, g2, parent = opool[i, 0], opool[i, 1], opar[i]
        ostart[node] += 1
        ocap[node] -= 1
        osize[node] -= 1
        if osize[node] > 0:
            k1[node] = opool[i + 1, 0] + h[node, 0]
            k2[node] = opool[i + 1, 1] + h[node, 1]
            _nheap_down(nheap, npos, k1, k2, 0, c[HEAP_SIZE])
        else:
            c[HEAP_SIZE] -= 1
            npos[node] = -1
            if c[HEAP_SIZE] > 0:
                nheap[0] = nheap[c[HEAP_SIZE]]
                npos[nheap[0]] = 0
                _nheap_down(nheap, npos, k1, k2, 0, c[HEAP_SIZE])
        c[POPS] += 1
        if g2 >= g2min[node] or g2 + h[node, 1] >= g2_goal:
            continue
        g2min[node] = g2
        if node % 3 == 0:
            _insert(pool, fstart, fsize, fcap, c, node, g1, g2)
        label = c[N_CLOSED]
        lnode[label], lparent[label] = node, parent
        c[N_CLOSED] += 1
        if is_goal[node]:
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
            twin = t - t % 3
            if twin != t:  # the same state entered with heading 0 has every continuation of t
                if n2 >= g2min[twin] and _dominated(pool, fstart, fsize, twin, n1, n2):
                    continue
                if _dominated(opool, ostart, osize, twin, n1, n2):  # open labels: a staircase too
                    continue
            where = _open_insert(opool, opar, ostart, osize, ocap, c, t, n1, n2, label)
            if where == 0:
                continue
            c[PUSHES] += 1
            if where == 1:
                k1[t], k2[t] = n1 + h[t, 0], f2
                if npos[t] < 0:
                    nheap[c[HEAP_SIZE]] = t
                    npos[t] = c[HEAP_SIZE]
                    c[HEAP_SIZE] += 1
                _nheap_up(nheap, npos, k1, k2, npos[t])
    return DONE


# -- NAMOA*dr with one open-list entry per node -------------------------------------------------
# Each node keeps its open labels sorted lexicographically and mutually non-dominated (3-D
# dominance, checked by a scan of the node's list on insertion); the heap holds the nodes keyed
# by the f of their first open label, as in the BOA* above.

@njit(cache=True, _nrt=False, inline="always")
def _key3_less(k, a, b):
    for d in range(3):
        if k[a, d] < k[b, d]:
            return True
        if k[a, d] > k[b, d]:
            return False
    return False


@njit(cache=True, _nrt=False)
def _heap3_up(heap, pos, k, i):
    node = heap[i]
    while i > 0:
        parent = (i - 1) >> 1
        if not _key3_less(k, node, heap[parent]):
            break
        heap[i] = heap[parent]
        pos[heap[i]] = i
        i = parent
    heap[i] = node
    pos[node] = i


@njit(cache=True, _nrt=False)
def _heap3_down(heap, pos, k, i, size):
    node = heap[i]
    while True:
        child = 2 * i + 1
        if child >= size:
            break
        if child + 1 < size and _key3_less(k, heap[child + 1], heap[child]):
            child += 1
        if _key3_less(k, heap[child], node):
            heap[i] = heap[child]
            pos[heap[i]] = i
            i = child
        else:
            break
    heap[i] = node
    pos[node] = i


@njit(cache=True, _nrt=False, inline="always")
def _lex_less3(pool, i, a, b, d):
    return pool[i, 0] < a or (pool[i, 0] == a and (pool[i, 1] < b or (pool[i, 1] == b and pool[i, 2] < d)))


SCAN = 8  # open labels compared with a new one on each side of its place (the filter is optional)


@njit(cache=True, _nrt=False)
def _lex_position(opool, start, size, a, b, d):
    """Number of the node's open labels lexicographically less than (a, b, d)."""
    lo, hi = 0, size
    while lo < hi:
        mid = (lo + hi) >> 1
        if _lex_less3(opool, start + mid, a, b, d):
            lo = mid + 1
        else:
            hi = mid
    return lo


@njit(cache=True, _nrt=False)
def _open_dominated3(opool, ostart, osize, node, a, b, d):
    """Is one of the SCAN open labels of ``node`` just before (a, b, d) in lexicographic order
    no worse than it? (Only labels lexicographically no greater can be.)"""
    start = ostart[node]
    p = _lex_position(opool, start, osize[node], a, b, d)
    for i in range(start + p - 1, max(start - 1, start + p - 1 - SCAN), -1):
        if opool[i, 1] <= b and opool[i, 2] <= d:
            return True
    return p < osize[node] and opool[start + p, 0] == a and opool[start + p, 1] == b and opool[start + p, 2] == d


@njit(cache=True, _nrt=False)
def _open_insert3(opool, opar, ostart, osize, ocap, c, node, a, b, d, parent):
    """Insert (a, b, d) in the node's lexicographically sorted open list unless one of the SCAN
    labels before it (or an equal one) is no worse (the test of :func:`_open_dominated3`, on the
    one binary search); of the SCAN labels after it, drop those it dominates. Returns 1 if it is now first, 2 if elsewhere, 0 if dominated. Labels missed by
    the bounded scans are dropped when popped instead (the labels that cover them pop first)."""
    start, size = ostart[node], osize[node]
    p = _lex_position(opool, start, size, a, b, d)
    for i in range(start + p - 1, max(start - 1, start + p - 1 - SCAN), -1):
        if opool[i, 1] <= b and opool[i, 2] <= d:
            return 0
    if p < size and opool[start + p, 0] == a and opool[start + p, 1] == b and opool[start + p, 2] == d:
        return 0
    end = min(size, p + SCAN)
    kept = p
    for i in range(p, end):
        if opool[start + i, 1] >= b and opool[start + i, 2] >= d:
            continue
        if kept != i:
            for x in range(3):
                opool[start + kept, x] = opool[start + i, x]
            opar[start + kept] = opar[start + i]
        kept += 1
    removed = end - kept
    if removed > 0:
        for i in range(end, size):
            for x in range(3):
                opool[start + i - removed, x] = opool[start + i, x]
            opar[start + i - removed] = opar[start + i]
        size -= removed
    if size == ocap[node]:
        cap = max(4, 2 * ocap[node])
        new = c[OPOOL_USED]
        for i in range(size):
            for x in range(3):
                opool[new + i, x] = opool[start + i, x]
            opar[new + i] = opar[start + i]
        c[OPOOL_USED] += cap
        c[OMAX_CAP] = max(c[OMAX_CAP], cap)
        ostart[node], ocap[node], start = new, cap, new
    for i in range(size, p, -1):
        for x in range(3):
            opool[start + i, x] = opool[start + i - 1, x]
        opar[start + i] = opar[start + i - 1]
    opool[start + p, 0], opool[start + p, 1], opool[start + p, 2] = a, b, d
    opar[start + p] = parent
    osize[node] = size + 1
    return 1 if p == 0 else 2


@njit(cache=True, _nrt=False)
def namoa_dr(indptr, target, edge, costs, h, is_goal, max_degree, max_pops,
                   c, nheap, npos, keys, lnode, lparent, sol_label, sol_g,
                   fstart, fsize, fcap, fmeta, pool, recent, opool, opar, ostart, osize, ocap):
    """Tri-objective NAMOA* with dimensionality reduction and one heap entry per node. Returns
    a status.

    A generated label is dropped when the 2-D (g2, g3) set of the labels expanded at its node
    or the goal's (f2, f3) set covers it, when an open label of its node is no worse (open
    labels it dominates are removed), and, for a state entered northwards or southwards, when
    an open label of the same state with heading 0 (which has every continuation) or one of
    the last RECENT labels generated there is no worse, or when a label expanded there is (only
    tested when the label's g1 is no less than that of the twin's last expanded label, so that
    the twin's 2-D staircase decides it: its labels all have a g1 no greater). A popped label is
    tested again in the same ways. Before the node's open segment is searched, the last RECENT
    labels generated at the node itself are compared with the new one (a label among them that
    has left the open list was expanded or is dominated by one that was or is open, so this
    drops nothing the open-list test would keep). After a pop, the labels now first in the
    node's segment that these tests drop (the staircases only grow) are taken out before the
    heap is updated, so they cost no heap operation each.

    The goal's staircase is tested before the node's: it is in cache and rejects more
    (on TestCase2_1 it rejects 51 % of the relaxations, the node's 40 %)."""
    goal = len(fstart) - 1
    while c[HEAP_SIZE] > 0:
        if c[POPS] >= max_pops:
            return BUDGET
        if c[N_CLOSED] >= len(lnode):
            return GROW_CLOSED
        if c[N_SOL] >= len(sol_label):
            return GROW_SOLUTIONS
        if c[POOL_USED] + 4 * max(c[MAX_CAP], 4) + 8 > len(pool):  # room for two relocations
            return GROW_POOL
        if c[OPOOL_USED] + max_degree * 2 * max(c[OMAX_CAP], 4) + 8 > len(opool):
            return GROW_OPEN
        node = nheap[0]
        twin = node - node % 3
        i = ostart[node]
        g1, g2, g3, parent = opool[i, 0], opool[i, 1], opool[i, 2], opar[i]
        ostart[node] += 1
        ocap[node] -= 1
        osize[node] -= 1
        c[POPS] += 1
        h1, h2 = h[node, 1], h[node, 2]
        expand = not (_dominated_c(pool, fstart, fsize, fmeta, goal, g2 + h1, g3 + h2)
                      or _dominated_c(pool, fstart, fsize, fmeta, node, g2, g3)
                      or (twin != node and g1 >= fmeta[twin, 0]
                          and _dominated_c(pool, fstart, fsize, fmeta, twin, g2, g3)))
        if expand:
            fmeta[node, 0] = g1
            _insert_c(pool, fstart, fsize, fcap, fmeta, c, node, g2, g3)
            if is_goal[node]:
                _insert_c(pool, fstart, fsize, fcap, fmeta, c, goal, g2, g3)
        # the next open labels of the node that would be dropped when popped leave now
        while osize[node] > 0 and c[POPS] < max_pops:
            j = ostart[node]
            a1, a2, a3 = opool[j, 0], opool[j, 1], opool[j, 2]
            if not (_dominated_c(pool, fstart, fsize, fmeta, goal, a2 + h1, a3 + h2)
                    or _dominated_c(pool, fstart, fsize, fmeta, node, a2, a3)
                    or (twin != node and a1 >= fmeta[twin, 0]
                        and _dominated_c(pool, fstart, fsize, fmeta, twin, a2, a3))):
                break
            ostart[node] += 1
            ocap[node] -= 1
            osize[node] -= 1
            c[POPS] += 1
        if osize[node] > 0:
            j = ostart[node]
            for x in range(3):
                keys[node, x] = opool[j, x] + h[node, x]
            _heap3_down(nheap, npos, keys, 0, c[HEAP_SIZE])
        else:
            c[HEAP_SIZE] -= 1
            npos[node] = -1
            if c[HEAP_SIZE] > 0:
                nheap[0] = nheap[c[HEAP_SIZE]]
                npos[nheap[0]] = 0
                _heap3_down(nheap, npos, keys, 0, c[HEAP_SIZE])
        if not expand:
            continue
        label = c[N_CLOSED]
        lnode[label], lparent[label] = node, parent
        c[N_CLOSED] += 1
        if is_goal[node]:
            sol_label[c[N_SOL]] = label
            sol_g[c[N_SOL], 0], sol_g[c[N_SOL], 1], sol_g[c[N_SOL], 2] = g1, g2, g3
            c[N_SOL] += 1
            continue
        for e in range(indptr[node], indptr[node + 1]):
            t = target[e]
            k = edge[e]
            n2, n3 = g2 + costs[k, 1], g3 + costs[k, 2]
            f2, f3 = n2 + h[t, 1], n3 + h[t, 2]
            if f2 == np.inf or _dominated_c(pool, fstart, fsize, fmeta, goal, f2, f3):
                continue
            if _dominated_c(pool, fstart, fsize, fmeta, t, n2, n3):
                continue
            n1 = g1 + costs[k, 0]
            t0 = t - t % 3
            if t0 != t:  # heading 0 at the same state has every continuation of t
                if _recent_dominates(recent, t0, n1, n2, n3):
                    continue
                if _open_dominated3(opool, ostart, osize, t0, n1, n2, n3):
                    continue
                if n1 >= fmeta[t0, 0] and _dominated_c(pool, fstart, fsize, fmeta, t0, n2, n3):
                    continue
            if _recent_dominates(recent, t, n1, n2, n3):
                continue
            where = _open_insert3(opool, opar, ostart, osize, ocap, c, t, n1, n2, n3, label)
            if where == 0:
                continue
            slot = t * RECENT + (c[PUSHES] % RECENT)
            recent[slot, 0], recent[slot, 1], recent[slot, 2] = n1, n2, n3
            c[PUSHES] += 1
            if where == 1:
                keys[t, 0], keys[t, 1], keys[t, 2] = n1 + h[t, 0], f2, f3
                if npos[t] < 0:
                    nheap[c[HEAP_SIZE]] = t
                    npos[t] = c[HEAP_SIZE]
                    c[HEAP_SIZE] += 1
                _heap3_up(nheap, npos, keys, npos[t])
    return DONE
