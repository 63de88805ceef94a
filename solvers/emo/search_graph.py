"""The state graph the flyover operators search: solvers.exact's plain state graph (the same
states and the same edges in the same order) without arrays over its edges. Every state of cell c
has the same edges: for each move m out of c (``succ[c, m]``, in move order), an edge to every
state of the cell m enters (ascending level). An edge's costs are looked up when a search relaxes
it (kernels.py): length and energy depend only on the move's kind (straight or diagonal) and the
two levels, risk only on the source cell and the two levels, so the graph holds the objectives'
climb table (kinds x levels x levels) and risk (cells x levels) instead of solvers.exact's
(edges, 3) costs, which at 250 x 250 (29 M edges) take 0.7 GB and longer to write than a whole
run with the paper's operators. tests/solvers/test_emo_search_operators.py checks the states, the
moves and every edge's looked-up costs, bit for bit, against solvers.exact's graph.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flyover.core.cache import PerObject
from flyover.instances.model import MOVES, Instance
from flyover.solvers.exact.graph import PlainStates, states_and_moves
from flyover.solvers.objective_kernels import climb_table
from flyover.solvers.objectives import Objectives


@dataclass(frozen=True, eq=False)
class SearchGraph(PlainStates):
    """Plain states (solvers.exact's, augmented node = 3 x state + heading), the cells each move
    enters, and the tables that cost an edge."""

    succ: np.ndarray  # (cells, moves): the cell move m enters from c, -1 if none
    climb: np.ndarray  # (3, levels, levels, 2): length and energy by move kind and levels
    risk: np.ndarray  # (cells, levels) float64: the instance's risk

    @property
    def costing(self) -> tuple:
        """What a kernel needs to cost an edge: (climb, risk, state_level, rows)."""
        return self.climb, self.risk, self.state_level, int(self.instance.shape[0])

    def weighted_search(self, weights: np.ndarray) -> tuple:
        """The first arguments of the weighted searches (kernels.astar, kernels.window_dijkstra):
        (climb, risk, weights, state_cell, state_level, cell_offset, succ, rows)."""
        rows = self.instance.shape[0]
        return self.climb, self.risk, weights, self.state_cell, self.state_level, self.cell_offset, self.succ, rows


def build(instance: Instance, objectives: Objectives) -> SearchGraph:
    states, _, pairs = states_and_moves(instance)
    pairs = pairs.astype(np.int64)
    succ = np.full((instance.n_cells, len(MOVES)), -1, np.int64)
    succ[pairs[:, 0], pairs[:, 1]] = pairs[:, 2]
    _, cell_sq, speed, mg, altitude, power, table = objectives._kernel_tables
    return SearchGraph(
        **states,
        succ=succ,
        climb=climb_table(cell_sq, speed, mg, altitude, power),
        risk=np.ascontiguousarray(table[0]),
    )


GRAPHS_KEPT = 2  # instances whose search graph a process keeps
_GRAPHS: PerObject[Instance, SearchGraph] = PerObject(GRAPHS_KEPT)


def search_graph(instance: Instance, objectives: Objectives) -> SearchGraph:
    """The instance's :class:`SearchGraph`, built once per process for the last ``GRAPHS_KEPT``
    instance objects (every run of a worker on the same instance shares it)."""
    return _GRAPHS.get(instance, lambda i: build(i, objectives))
