"""The state graph the flyover operators search: solvers.exact's plain state graph (the same
states, the same edges in the same order, the same costs) without what only the exact solvers
read (the edges' targets and moves, the heading-augmented CSR), built by one numba pass.

solvers.exact's build (graph.py) lays the edges out with numpy, several arrays of one entry per
edge at a time, and then builds the augmented graph; on a 250 x 250 grid (29 M plain edges) that
takes about twice a whole run with the paper's operators. The operators only read a state's
edges by (cell, move) blocks (:func:`kernels.move_blocks`), so here the layout is computed per
cell: the edges of state (c, a) are, for each move m out of c in move order, an edge to every
state of the cell m enters (ascending level), and their costs come from the objectives' own step
kernel (SPEC §3, bit for bit ``Objectives.step_costs``). tests/solvers/test_emo_search_operators.py
checks every array against solvers.exact's graph.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass

import numpy as np
from numba import njit

from flyover.instances.model import Instance
from flyover.solvers.exact.graph import _cell_moves, _states
from flyover.solvers.objective_kernels import _step
from flyover.solvers.objectives import Objectives

HEADINGS = 3  # as solvers.exact.graph: augmented node = 3 x state + heading


@dataclass(frozen=True, eq=False)
class SearchGraph:
    """Plain states and edges with costs, and the (cell, move) blocks of the edge lists."""

    instance: Instance
    state_cell: np.ndarray  # (states,) int32
    state_level: np.ndarray  # (states,) int16
    cell_offset: np.ndarray  # (cells + 1,) first state of each cell
    start_state: int
    goal_states: np.ndarray
    indptr: np.ndarray  # (states + 1,) int64: the edges of state s are indptr[s]..indptr[s + 1]
    costs: np.ndarray  # (edges + 1, 3) float64; the last row is zero, as solvers.exact's
    succ: np.ndarray  # (cells, moves): the cell move m enters from c, -1 if none
    block: np.ndarray  # (cells, moves): where that move's block starts in each state's list

    @property
    def n_states(self) -> int:
        return len(self.state_cell)

    @property
    def n_edges(self) -> int:
        return int(self.indptr[-1])

    @property
    def n_nodes(self) -> int:
        return HEADINGS * self.n_states

    @property
    def start_node(self) -> int:
        return HEADINGS * self.start_state

    def node_cells_levels(self, nodes) -> tuple[np.ndarray, np.ndarray]:
        states = np.asarray(nodes, dtype=np.int64) // HEADINGS
        return self.state_cell[states].astype(np.int64), self.state_level[states].astype(np.int64)


def build(instance: Instance, objectives: Objectives) -> SearchGraph:
    from flyover.instances.model import MOVES

    _, count, offset, state_cell, state_level = _states(instance)
    pairs = _cell_moves(instance, count).astype(np.int64)
    indptr, succ, block, n_edges = _layout(count, offset, pairs, len(MOVES))
    costs = np.zeros((n_edges + 1, 3))
    _fill_costs(*objectives._kernel_tables, offset, state_level.astype(np.int64), indptr, succ, costs)
    return SearchGraph(
        instance=instance,
        state_cell=state_cell,
        state_level=state_level,
        cell_offset=offset,
        start_state=int(offset[instance.start_cell]),
        goal_states=np.arange(offset[instance.goal_cell], offset[instance.goal_cell + 1]),
        indptr=indptr,
        costs=costs,
        succ=succ,
        block=block,
    )


@njit(cache=True)
def _layout(count, offset, pairs, n_moves):
    """indptr, succ, block and the number of edges from the (source, move, target) cell moves
    (sorted by source, then move)."""
    n_cells = len(count)
    succ = np.full((n_cells, n_moves), -1, np.int64)
    block = np.full((n_cells, n_moves), -1, np.int64)
    list_len = np.zeros(n_cells, np.int64)
    for p in range(len(pairs)):
        c, m, d = pairs[p, 0], pairs[p, 1], pairs[p, 2]
        succ[c, m] = d
        block[c, m] = list_len[c]
        list_len[c] += count[d]
    n_states = offset[-1]
    indptr = np.zeros(n_states + 1, np.int64)
    for c in range(n_cells):
        for a in range(count[c]):
            s = offset[c] + a
            indptr[s + 1] = indptr[s] + list_len[c]
    return indptr, succ, block, indptr[n_states]


@njit(cache=True)
def _fill_costs(rows, cell_sq, speed, mg, altitude, power, table, offset, state_level, indptr, succ, costs):
    n_cells, n_moves = succ.shape
    for c in range(n_cells):
        for a in range(offset[c + 1] - offset[c]):
            s = offset[c] + a
            e = indptr[s]
            k_from = state_level[s]
            for m in range(n_moves):
                d = succ[c, m]
                if d < 0:
                    continue
                for t in range(offset[d], offset[d + 1]):
                    _step(rows, cell_sq, speed, mg, altitude, power, table, c, d, k_from, state_level[t], costs, e)
                    e += 1


GRAPHS_KEPT = 2  # instances whose search graph a process keeps
_GRAPHS: dict[int, tuple] = {}


def search_graph(instance: Instance, objectives: Objectives) -> SearchGraph:
    """The instance's :class:`SearchGraph`, built once per process for the last ``GRAPHS_KEPT``
    instance objects (every run of a worker on the same instance shares it)."""
    hit = _GRAPHS.get(id(instance))
    if hit is not None and hit[0]() is instance:
        return hit[1]
    graph = build(instance, objectives)
    while len(_GRAPHS) >= GRAPHS_KEPT:
        _GRAPHS.pop(next(iter(_GRAPHS)))
    _GRAPHS[id(instance)] = (weakref.ref(instance), graph)
    return graph
