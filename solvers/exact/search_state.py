"""The state of a resumable label-setting search (BOA*, NAMOA*dr): the arrays the kernels
read and write, grown by the caller when a kernel returns a GROW_* status, and the paths of
the closed labels.

A kernel runs until the open list is empty or ``max_pops`` labels have been popped, and returns
a status; it never allocates: when an array is full it returns and the caller (pareto.py) grows
it and calls again, and the caller checks the time budget between calls. The search state lives
in the arrays of :class:`SearchState` so a call resumes where the last one stopped.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from flyover.core.errors import InputError
from flyover.solvers.exact.graph import available_memory

RECENT = 4  # generated labels remembered per node by NAMOA*dr's cheap dominance filter
DONE, BUDGET, GROW_OPEN, GROW_CLOSED, GROW_SOLUTIONS, GROW_POOL, GROW_BOUND = 0, 1, 2, 3, 4, 5, 6
# counters: indices into the int64 array that holds the scalar search state
# (HEAP_SIZE: nodes in the heap; PUSHES: labels put in the open list; *_USED, *MAX_CAP: pools;
# N_LOWER: rows of the apex search's lower-bound set in use)
HEAP_SIZE, N_CLOSED, N_SOL, POPS, PUSHES, POOL_USED, MAX_CAP, OPOOL_USED, OMAX_CAP, N_LOWER = range(10)
N_COUNTERS = 10
LOWER_ROWS = 1 << 16  # the lower-bound set's first room (apex searches), doubled as it fills
ROOM = -1  # (no status) what :func:`growth` returns when every array has room for the next pop


class SearchState:
    """All arrays of a resumable search (grown by the caller when a kernel asks)."""

    def __init__(
        self,
        n_nodes: int,
        dims: int,
        start_node: int,
        start_f,
        closed_cap=1 << 16,
        sol_cap=1 << 10,
        pool_cap=1 << 16,
        open_cap=1 << 16,
        max_degree=0,
        open_columns=None,
        parents=np.int64,
    ):
        self.dims = dims
        self.max_degree = max_degree
        self.counters = np.zeros(N_COUNTERS, dtype=np.int64)
        # closed labels: node, parent (``parents``: the dtype of the closed-label indices, here and
        # in ``opar``; int32 halves them, and a search stops with an error before it overflows)
        self.lnode = np.zeros(closed_cap, dtype=np.int32)
        self.lparent = np.zeros(closed_cap, dtype=parents)
        self.sol_label = np.zeros(sol_cap, dtype=np.int64)
        self.sol_g = np.zeros((sol_cap, dims))
        self.g2min = np.full(n_nodes, np.inf)  # BOA*
        # 2-D staircases of expanded labels (BOA*: heading-0 nodes' (g1, g2); NAMOA*dr: every
        # node's (g2, g3), the last one the goal's (f2, f3))
        self.fstart = np.full(n_nodes + 1, -1, dtype=np.int64)
        self.fsize = np.zeros(n_nodes + 1, dtype=np.int64)
        self.fcap = np.zeros(n_nodes + 1, dtype=np.int64)
        self.pool = np.zeros((pool_cap, 2))
        # NAMOA*dr: beside each staircase row, the first objective of the label it came from
        self.pg1 = np.zeros(pool_cap if dims == 3 else 0)
        self.recent = np.full((n_nodes * RECENT, 3), np.inf) if dims == 3 else np.zeros((0, 3))
        # NAMOA*dr, per node (the last row the goal's): the g1 of the last label expanded there
        # and the staircase's corners (least a, greatest a, least b), so most dominance tests
        # need neither the segment nor its offsets
        self.fmeta = np.full((n_nodes + 1 if dims == 3 else 0, 4), np.inf)
        # the open list: a heap of nodes keyed by the f of their first open label
        self.heap = np.zeros(n_nodes, dtype=np.int64)
        self.npos = np.full(n_nodes, -1, dtype=np.int64)
        self.keys = np.zeros((n_nodes, dims))
        # per-node open labels (g, parent closed label) in segments of a shared pool
        # (apex searches: each open label's apex, then its representative path's cost)
        self.opool = np.zeros((open_cap, open_columns or dims))
        self.opar = np.zeros(open_cap, dtype=parents)
        self.ostart = np.zeros(n_nodes, dtype=np.int64)
        self.osize = np.zeros(n_nodes, dtype=np.int64)
        self.ocap = np.zeros(n_nodes, dtype=np.int64)
        # apex searches: the lower-bound set, the f of every pair dropped by the goal test and the
        # apex of every pair popped at the goal (every Pareto-optimal point is no less than one
        # row); the rows are filtered to their non-dominated ones whenever the array is full
        self.lower = np.zeros((LOWER_ROWS if open_columns else 0, 3))
        # the start label
        self.heap[0], self.npos[start_node] = start_node, 0
        self.keys[start_node] = start_f
        self.opar[0] = -1
        self.osize[start_node], self.ocap[start_node] = 1, 4
        self.counters[HEAP_SIZE] = 1
        self.counters[OPOOL_USED] = 4

    def _grow_open_pool(self):
        """Compact the open segments in place; enlarge the pool only if that leaves too little room."""
        reserve = self.max_degree * 2 * max(int(self.counters[OMAX_CAP]), 4) + 8
        self.counters[OPOOL_USED] = compact_segments(self.opool, self.opar, self.ostart, self.osize, self.ocap)
        self.counters[OMAX_CAP] = int(self.ocap.max())
        need = _room(int(self.counters[OPOOL_USED]), reserve)
        if need > len(self.opool):
            _resize(self.opool, need)
            _resize(self.opar, need)

    def _grow_staircase_pool(self):
        """The same for the staircases' pool (the kernels ask for room for two relocations)."""
        reserve = 4 * max(int(self.counters[MAX_CAP]), 4) + 8
        beside = self.pg1 if self.dims == 3 else NO_PARENTS
        self.counters[POOL_USED] = compact_segments(self.pool, beside, self.fstart, self.fsize, self.fcap)
        self.counters[MAX_CAP] = int(self.fcap.max())
        need = _room(int(self.counters[POOL_USED]), reserve)
        if need > len(self.pool):
            _resize(self.pool, need)
            if self.dims == 3:
                _resize(self.pg1, need)

    def grow(self, status: int, name: str = "the search"):
        """Make the room ``status`` asks for; InputError naming ``name`` where the memory cannot."""
        try:
            self._grow(status)
        except OutOfMemory as error:
            raise InputError(
                f"{name}: the search holds {self.nbytes / 2**30:.1f} GB of labels and wants "
                f"{error.wanted / 2**30:.1f} GB more, more than the {error.available / 2**30:.1f} GB of memory "
                "available (a time limit, or a larger eps, ends it sooner)"
            ) from None

    def _grow(self, status: int):
        if status == GROW_OPEN:
            self._grow_open_pool()
        elif status == GROW_CLOSED:
            if grown(len(self.lparent)) > np.iinfo(self.lparent.dtype).max:
                raise OverflowError(f"more closed labels than {self.lparent.dtype} indices can number")
            rows = grown(len(self.lnode))
            _resize(self.lnode, rows)
            _resize(self.lparent, rows)
        elif status == GROW_SOLUTIONS:
            _resize(self.sol_label, 2 * len(self.sol_label))
            _resize(self.sol_g, 2 * len(self.sol_g))
        elif status == GROW_POOL:
            self._grow_staircase_pool()
        elif status == GROW_BOUND:
            self._filter_lower()

    def _filter_lower(self):
        """Keep the non-dominated rows of the lower-bound set (a dominated row bounds nothing the
        row dominating it does not); double the array when that frees less than half."""
        lower = nondominated_rows(self.lower[: int(self.counters[N_LOWER])])
        self.lower[: len(lower)] = lower
        self.counters[N_LOWER] = len(lower)
        room = len(lower) + self.max_degree + 2  # what the kernel asks for before a pop
        if 2 * len(lower) > len(self.lower) or room > len(self.lower):
            _resize(self.lower, max(2 * len(self.lower), room))

    def check_lower(self) -> None:
        """The lower-bound set never holds more rows than its array: a kernel that wrote past it
        would have corrupted memory (and lost the rows that bound the front)."""
        if self.counters[N_LOWER] > len(self.lower):
            raise RuntimeError(f"the lower-bound set overflowed: {self.counters[N_LOWER]} rows in {len(self.lower)}")

    def lower_set(self) -> np.ndarray:
        """The non-dominated rows of the lower-bound set (apex searches)."""
        return nondominated_rows(self.lower[: int(self.counters[N_LOWER])])

    def boa_arrays(self) -> tuple:
        """The state's arrays in the order the BOA* kernel (``boa.boa_star``) takes them."""
        return (
            self.counters,
            self.heap,
            self.npos,
            self.keys,
            self.lnode,
            self.lparent,
            self.sol_label,
            self.sol_g,
            self.g2min,
            self.fstart,
            self.fsize,
            self.fcap,
            self.pool,
            self.opool,
            self.opar,
            self.ostart,
            self.osize,
            self.ocap,
        )

    @property
    def nbytes(self) -> int:
        """Bytes the state's arrays hold."""
        return sum(value.nbytes for value in vars(self).values() if isinstance(value, np.ndarray))

    @property
    def n_closed(self) -> int:
        return int(self.counters[N_CLOSED])

    @property
    def n_solutions(self) -> int:
        return int(self.counters[N_SOL])


NO_PARENTS = np.zeros(0, dtype=np.int64)  # (the staircases have none)


def nondominated_rows(F: np.ndarray) -> np.ndarray:
    """The rows of F (n, 3) that no other row weakly dominates (one of equal rows), a copy."""
    if len(F) == 0:
        return np.zeros((0, F.shape[1]))
    import moocore

    return np.ascontiguousarray(F[moocore.is_nondominated(F, keep_weakly=False)])


def _room(used: int, reserve: int) -> int:
    """Pool rows wanted after a compaction to ``used`` rows: a quarter as much again, and the
    kernels' reserve twice. (Half as much again made the pools of a 250x250 apex search about
    2.2 times their live rows, and the search 19.7 GB; a compaction copies the live rows once, a
    small part of the time the quarter lasts.)"""
    return used + used // 4 + 2 * reserve


@njit(cache=True, _nrt=False, inline="always")
def grown(rows):
    """The room of an array or a segment that is full: half as much again, at least 4."""
    return max(4, rows + (rows >> 1))


class OutOfMemory(MemoryError):
    """A growth of the search's arrays that the memory available cannot hold."""

    def __init__(self, wanted: int, available: int):
        self.wanted, self.available = wanted, available
        super().__init__(f"{wanted / 2**30:.1f} GB more wanted, {available / 2**30:.1f} GB available")


def _resize(array: np.ndarray, rows: int):
    """Grow ``array`` to ``rows`` rows in place, new rows zero; OutOfMemory, before any of it is
    allocated, when the memory available cannot hold the new rows (a tri-objective search on a
    250x250 grid passes 5 GB in minutes, and the kernel would be killed with no word).
    ``ndarray.resize`` reallocates, which for arrays this large moves pages instead of copying
    them, so the old and the new array are never both resident (a copy into a fresh array briefly
    holds both). The state's arrays have no views (the kernels hold none after they return), as
    ``refcheck=False`` requires."""
    wanted = (rows - len(array)) * array.itemsize * int(np.prod(array.shape[1:]))
    available = available_memory()
    if available is not None and wanted > available:
        raise OutOfMemory(wanted, available)
    array.resize((rows,) + array.shape[1:], refcheck=False)


@njit(cache=True, _nrt=False, inline="always")
def growth(c, lnode, sol_label, pool, pool_reserve, opool, open_reserve):
    """The status asking for the first array without room for the next pop, in this order: the
    closed labels, the solutions, the staircases' pool (``pool_reserve`` rows to spare), the open
    pool (``open_reserve``); ROOM when all have room. The kernels' check before each pop."""
    if c[N_CLOSED] >= len(lnode):
        return GROW_CLOSED
    if c[N_SOL] >= len(sol_label):
        return GROW_SOLUTIONS
    if c[POOL_USED] + pool_reserve > len(pool):
        return GROW_POOL
    if c[OPOOL_USED] + open_reserve > len(opool):
        return GROW_OPEN
    return ROOM


@njit(cache=True, _nrt=False, inline="always")
def close_label(c, lnode, lparent, node, parent):
    """Record a closed label of ``node`` with ``parent`` (a closed label, -1 for the start's);
    returns its number. The kernels' check before the pop has made room (GROW_CLOSED)."""
    label = c[N_CLOSED]
    lnode[label], lparent[label] = node, parent
    c[N_CLOSED] += 1
    return label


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


@njit(cache=True)
def compact_segments(rows, parents, start, size, cap):
    """Move every node's segment of ``rows`` (and of ``parents`` unless it is empty) down to the
    front of the pool, in the order of the segments, leaving each min(its capacity, its size plus
    a quarter) of room; empty segments get none. In place: a segment never moves up, so it never
    overwrites one not yet moved. Returns the rows used."""
    live = np.flatnonzero(size)
    for node in np.flatnonzero(size == 0):
        start[node], cap[node] = 0, 0
    used = 0
    for node in live[np.argsort(start[live])]:  # (the live segments' starts are distinct)
        n = size[node]
        s = start[node]
        if s != used:
            for i in range(n):
                for d in range(rows.shape[1]):
                    rows[used + i, d] = rows[s + i, d]
                if len(parents) > 0:
                    parents[used + i] = parents[s + i]
        room = min(cap[node], n + max(4, n >> 2))
        start[node], cap[node] = used, room
        used += room
    return used
