"""Single-objective and weighted-sum optima by Dijkstra (scipy.sparse.csgraph) on the
heading-augmented state graph, whose paths are exactly SPEC §2's elementary paths.

Ties: many paths share an optimal value (levels can change where the risk maximum does not, and
sums of the same steps in another order agree). ``single_objective_optima`` returns, per
objective, the lexicographic optimum: least in that objective, then least in the next ones in
the order length, energy, risk (each stage keeps only the edges on optimal paths of the stages
before, up to a relative tolerance). The payoff nadir of SPEC §7 is taken over those paths.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra

from instances.errors import InputError
from instances.model import Instance
from solvers.exact.front import Solution
from solvers.exact.graph import StateGraph
from solvers.objectives import Objectives, violations
from solvers.paths import Path

TIE_RTOL = 1e-9  # edges within this relative slack of an optimal value count as optimal


# -- one graph (and its distances) per instance -------------------------------------------------

@dataclass(eq=False)
class Search:
    """A state graph with the single-objective distances to the goal (the A* heuristics)."""

    graph: StateGraph
    objectives: Objectives
    _to_goal: dict | None = None

    def __post_init__(self):
        self._to_goal = {}

    def to_goal(self, objective: int) -> np.ndarray:
        """Least cost in one objective from every augmented node to the goal (inf if none)."""
        if objective not in self._to_goal:
            plain_edge, indptr, indices = self._reverse
            weights = self.graph.costs[:, objective][plain_edge]
            reverse = sp.csr_matrix((weights, indices, indptr), shape=(self.graph.n_nodes,) * 2)
            self._to_goal[objective] = dijkstra(reverse, directed=True, indices=self.graph.goal_nodes,
                                                min_only=True)
        return self._to_goal[objective]

    @cached_property
    def _reverse(self):
        """The transposed augmented graph's CSR structure (plain edge of each reversed edge,
        indptr, indices), built once."""
        graph = self.graph
        order = np.argsort(graph.aug_target, kind="stable")
        indptr = np.zeros(graph.n_nodes + 1, dtype=np.int64)
        np.cumsum(np.bincount(graph.aug_target, minlength=graph.n_nodes), out=indptr[1:])
        source = np.repeat(np.arange(graph.n_nodes, dtype=np.int32), np.diff(graph.aug_indptr))
        return graph.aug_edge[order], indptr, source[order]

    def heuristics(self, columns) -> np.ndarray:
        return np.stack([self.to_goal(c) for c in columns], axis=1)


_CACHE: dict[int, tuple] = {}


def search_for(instance: Instance) -> Search:
    """The cached Search of an instance (the last two instances are kept)."""
    hit = _CACHE.get(id(instance))
    if hit is not None and hit[0]() is instance:
        return hit[1]
    objectives = Objectives(instance)
    search = Search(StateGraph.build(instance, objectives), objectives)
    while len(_CACHE) >= 2:
        _CACHE.pop(next(iter(_CACHE)))
    _CACHE[id(instance)] = (weakref.ref(instance), search)
    return search


# -- Dijkstra on the augmented graph ------------------------------------------------------------

def _matrix(graph: StateGraph, weights: np.ndarray, mask=None) -> sp.csr_matrix:
    n = graph.n_nodes
    if mask is None:
        return sp.csr_matrix((weights, graph.aug_target, graph.aug_indptr), shape=(n, n))
    source = np.repeat(np.arange(n, dtype=np.int32), np.diff(graph.aug_indptr))
    return sp.csr_matrix((weights[mask], (source[mask], graph.aug_target[mask])), shape=(n, n))


def _forward(graph: StateGraph, weights: np.ndarray, mask=None):
    return dijkstra(_matrix(graph, weights, mask), directed=True, indices=graph.start_node,
                    return_predecessors=True)


def _backward(graph: StateGraph, weights: np.ndarray, mask=None) -> np.ndarray:
    return dijkstra(_matrix(graph, weights, mask).T.tocsr(), directed=True,
                    indices=graph.goal_nodes, min_only=True)


def _trace(graph: StateGraph, predecessors: np.ndarray, node: int) -> Path:
    nodes = [node]
    while nodes[-1] != graph.start_node:
        nodes.append(int(predecessors[nodes[-1]]))
        if nodes[-1] < 0:
            raise RuntimeError("broken predecessor chain")
    cells, levels = graph.node_cells_levels(nodes[::-1])
    return Path(cells, levels)


def _solution(search: Search, path: Path) -> Solution:
    problems = violations(search.graph.instance, path)
    if problems:  # the graph admits only feasible paths: this would be a bug in the build
        raise RuntimeError(f"Dijkstra returned an infeasible path: {problems[0]}")
    return Solution(path, search.objectives.evaluate(path))


def _tight(graph, weights, dist_from, dist_to, best) -> np.ndarray:
    """Mask of the augmented edges that lie on some optimal path (up to TIE_RTOL)."""
    source = np.repeat(np.arange(graph.n_nodes), np.diff(graph.aug_indptr))
    through = dist_from[source] + weights + dist_to[graph.aug_target]
    return through <= best + TIE_RTOL * abs(best) + 1e-300


def lexicographic_optimum(instance: Instance, order, search: Search | None = None) -> Solution:
    """The path least in objective order[0], then order[1], ... (columns of (length, energy, risk))."""
    search = search or search_for(instance)
    graph, mask = search.graph, None
    goal = graph.goal_nodes
    for stage, column in enumerate(order):
        weights = graph.aug_costs(np.eye(3)[column])
        dist, pred = _forward(graph, weights, mask)
        best_node = int(goal[np.argmin(dist[goal])])
        if stage == len(order) - 1:
            break
        to_goal = search.to_goal(column) if mask is None else _backward(graph, weights, mask)
        tight = _tight(graph, weights, dist, to_goal, dist[best_node])
        mask = tight if mask is None else (mask & tight)
    return _solution(search, _trace(graph, pred, best_node))


# -- the public functions ----------------------------------------------------------------------

def single_objective_optima(instance: Instance) -> list[Solution]:
    """Per objective (length, energy, risk), its lexicographic optimum (see the module doc)."""
    search = search_for(instance)
    return [lexicographic_optimum(instance, [i] + [j for j in range(3) if j != i], search)
            for i in range(3)]


def ideal_point(instance: Instance) -> np.ndarray:
    """Least value of each objective over all paths (one Dijkstra per objective)."""
    search = search_for(instance)
    return np.array([search.to_goal(i)[search.graph.start_node] for i in range(3)])


def reference_box(instance: Instance) -> tuple[np.ndarray, np.ndarray]:
    """SPEC §7: the ideal point and the payoff-table nadir (worst value of each objective over
    the single-objective optimal paths, ties broken lexicographically)."""
    optima = single_objective_optima(instance)
    table = np.array([s.objectives for s in optima])
    return table.diagonal().copy(), table.max(axis=0)


def optimum(instance: Instance, weights=(1.0, 1.0, 1.0), normalise: bool = True) -> Solution:
    """The path minimising sum_i w_i Z_i (Z_i / ideal_i when ``normalise``)."""
    weights = np.asarray(weights, dtype=np.float64)
    if weights.shape != (3,) or np.any(weights < 0) or not np.any(weights > 0):
        raise InputError(f"weights must be 3 non-negative numbers, not all zero (got {weights.tolist()})")
    search = search_for(instance)
    if normalise:
        weights = weights / ideal_point(instance)
    graph = search.graph
    dist, pred = _forward(graph, graph.aug_costs(weights))
    goal = graph.goal_nodes
    return _solution(search, _trace(graph, pred, int(goal[np.argmin(dist[goal])])))
