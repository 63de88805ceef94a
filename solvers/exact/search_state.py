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

RECENT = 4  # generated labels remembered per node by NAMOA*dr's cheap dominance filter
DONE, BUDGET, GROW_OPEN, GROW_CLOSED, GROW_SOLUTIONS, GROW_POOL = 0, 1, 2, 3, 4, 5
# counters: indices into the int64 array that holds the scalar search state
# (HEAP_SIZE: nodes in the heap; PUSHES: labels put in the open list; *_USED, *MAX_CAP: pools)
HEAP_SIZE, N_CLOSED, N_SOL, POPS, PUSHES, POOL_USED, MAX_CAP, OPOOL_USED, OMAX_CAP = range(9)
N_COUNTERS = 9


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
    ):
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
        self.keys = np.zeros((n_nodes, dims))
        # per-node open labels (g, parent closed label) in segments of a shared pool
        # (apex searches: each open label's apex, then its representative path's cost)
        self.opool = np.zeros((open_cap, open_columns or dims))
        self.opar = np.zeros(open_cap, dtype=np.int64)
        self.ostart = np.zeros(n_nodes, dtype=np.int64)
        self.osize = np.zeros(n_nodes, dtype=np.int64)
        self.ocap = np.zeros(n_nodes, dtype=np.int64)
        # the start label
        self.heap[0], self.npos[start_node] = start_node, 0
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
        pool, parent = np.zeros((size, self.opool.shape[1])), np.zeros(size, dtype=np.int64)
        self.counters[OPOOL_USED] = compact_open(
            self.opool, self.opar, self.ostart, self.osize, self.ocap, pool, parent
        )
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
    def n_closed(self) -> int:
        return int(self.counters[N_CLOSED])

    @property
    def n_solutions(self) -> int:
        return int(self.counters[N_SOL])


def _doubled(array: np.ndarray) -> np.ndarray:
    out = np.zeros((2 * len(array),) + array.shape[1:], dtype=array.dtype)
    out[: len(array)] = array
    return out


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
