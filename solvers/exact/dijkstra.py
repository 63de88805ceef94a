"""Single-objective and weighted-sum optima by Dijkstra (numba kernels in sssp.py) on the
heading-augmented state graph, whose paths are exactly SPEC §2's elementary paths.

Ties: many paths share an optimal value (levels can change where the risk maximum does not, and
sums of the same steps in another order agree). ``single_objective_optima`` returns, per
objective, the lexicographic optimum: least in that objective, then least in the next ones in
the order length, energy, risk (each stage keeps only the edges on optimal paths of the stages
before, up to a relative tolerance). The payoff nadir of SPEC §7 is taken over those paths.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from flyover.core.cache import PerObject
from flyover.core.errors import InputError
from flyover.instances.model import Instance
from flyover.solvers.exact import sssp
from flyover.solvers.exact.front import Solution
from flyover.solvers.exact.graph import StateGraph, reversed_headings
from flyover.solvers.objectives import Objectives, violations
from flyover.solvers.paths import FlightPath

TIE_RTOL = 1e-9  # edges within this relative slack of an optimal value count as optimal


# -- one graph (and its distances) per instance -------------------------------------------------


@dataclass(eq=False)
class Search:
    """A state graph with the single-objective distances to the goal (the A* heuristics)."""

    graph: StateGraph
    objectives: Objectives
    _to_goal: dict = field(default_factory=dict)
    _from_start: dict = field(default_factory=dict)
    lex_results: dict = field(default_factory=dict)

    def to_goal(self, objective: int) -> np.ndarray:
        """Least cost in one objective from every augmented node to the goal (inf if none)."""
        if objective not in self._to_goal:
            plain_edge, indptr, indices = self.reverse_graph
            cost = np.ascontiguousarray(self.graph.costs[:, objective])
            self._to_goal[objective], _ = sssp.dijkstra(
                indptr, indices, plain_edge, cost, self.graph.goal_nodes.astype(np.int64)
            )
        return self._to_goal[objective]

    def from_start(self, objective: int) -> np.ndarray:
        """Least cost in one objective from the start to every augmented node (inf if none):
        the heuristics of BOBA*'s backward search."""
        if objective not in self._from_start:
            graph = self.graph
            cost = np.ascontiguousarray(graph.costs[:, objective])
            sources = np.array([graph.start_node], dtype=np.int64)
            self._from_start[objective], _ = sssp.dijkstra(
                graph.aug_indptr, graph.aug_target, graph.aug_edge, cost, sources
            )
        return self._from_start[objective]

    def from_start_heuristics(self, columns) -> np.ndarray:
        return np.stack([self.from_start(c) for c in columns], axis=1)

    @cached_property
    def backward_graph(self):
        """The reversed-move heading graph (graph.reversed_headings: indptr, target, plain
        edge), for BOBA*'s backward search."""
        graph = self.graph
        return reversed_headings(graph.indptr, graph.target, graph.move)

    @cached_property
    def backward_transpose(self):
        """The transpose of :attr:`backward_graph` (plain edge, indptr, source)."""
        indptr, source, plain_edge = sssp.reverse_csr(*self.backward_graph)
        return plain_edge, indptr, source

    def drop_transposes(self):
        """Free the transposed graphs once the heuristics that need them are cached (the
        distances to the goal are kept; a later call that needs a transpose rebuilds it)."""
        for (first, _, backward), (dist, _) in self.lex_results.items():
            if not backward and first not in self._to_goal:
                self._to_goal[first] = np.ascontiguousarray(dist[:, 0])  # bit for bit Dijkstra's
        self.__dict__.pop("reverse_graph", None)
        self.__dict__.pop("backward_transpose", None)

    def lex(self, first: int, second: int, backward: bool) -> tuple[np.ndarray, np.ndarray]:
        """Lexicographic least costs (objective ``first``, then ``second``) to the goal
        (``backward`` False: over the transposed graph from the goal nodes; pred is then the
        next node towards the goal) or, ``backward`` True, to the start in the reversed-move
        graph (over its transpose from the start's nodes; pred the next node towards the
        start): BOBA*'s heuristics and completion paths. Cached."""
        key = (first, second, backward)
        if key not in self.lex_results:
            graph = self.graph
            cost = np.ascontiguousarray(graph.costs[:, [first, second]])
            if backward:
                plain_edge, indptr, indices = self.backward_transpose
                sources = graph.start_node + np.arange(3, dtype=np.int64)
                self.lex_results[key] = sssp.lex_dijkstra(indptr, indices, plain_edge, cost, sources)
            else:
                plain_edge, indptr, indices = self.reverse_graph
                sources = graph.goal_nodes.astype(np.int64)
                self.lex_results[key] = sssp.lex_dijkstra(indptr, indices, plain_edge, cost, sources)
        return self.lex_results[key]

    @cached_property
    def reverse_graph(self):
        """The transposed augmented graph's CSR structure (plain edge of each reversed edge,
        indptr, indices), built once."""
        graph = self.graph
        indptr, source, plain_edge = sssp.reverse_csr(graph.aug_indptr, graph.aug_target, graph.aug_edge)
        return plain_edge, indptr, source

    def heuristics(self, columns) -> np.ndarray:
        return np.stack([self.to_goal(c) for c in columns], axis=1)


_CACHE: PerObject[Instance, Search] = PerObject(2)


def search_for(instance: Instance) -> Search:
    """The cached Search of an instance (the last two instances are kept)."""
    return _CACHE.get(instance, _search)


def _search(instance: Instance) -> Search:
    objectives = Objectives(instance)
    return Search(StateGraph.build(instance, objectives), objectives)


# -- Dijkstra on the augmented graph ------------------------------------------------------------


def forward_distances(graph: StateGraph, plain_cost: np.ndarray):
    """(dist, pred) from the start; plain_cost[k] is the cost of plain edge k."""
    return sssp.dijkstra(
        graph.aug_indptr,
        graph.aug_target,
        graph.aug_edge,
        np.ascontiguousarray(plain_cost, dtype=np.float64),
        np.array([graph.start_node]),
    )


def trace_path(graph: StateGraph, predecessors: np.ndarray, node: int, names=None) -> FlightPath:
    """The path to ``node`` by the predecessor tree; ``names`` maps tree nodes to graph nodes."""
    start = graph.start_node if names is None else int(np.searchsorted(names, graph.start_node))
    nodes = [node]
    while nodes[-1] != start:
        nodes.append(int(predecessors[nodes[-1]]))
        if nodes[-1] < 0:
            raise RuntimeError("broken predecessor chain")
    nodes = nodes[::-1] if names is None else names[nodes[::-1]]
    cells, levels = graph.node_cells_levels(nodes)
    return FlightPath(cells, levels)


def solution_of(search: Search, path: FlightPath) -> Solution:
    problems = violations(search.graph.instance, path)
    if problems:  # the graph admits only feasible paths: this would be a bug in the build
        raise RuntimeError(f"Dijkstra returned an infeasible path: {problems[0]}")
    return Solution(path, search.objectives.evaluate(path))


def _bound(best: float) -> float:
    return best + TIE_RTOL * abs(best) + 1e-300


@dataclass(frozen=True)
class _Subgraph:
    """The arcs on optimal paths of the stages so far: arc i goes from tail[i] to head[i]
    (compact node numbers; names[j] is the augmented node of compact node j) over plain edge
    plain[i]."""

    names: np.ndarray
    tail: np.ndarray
    head: np.ndarray
    plain: np.ndarray

    @classmethod
    def of_arcs(cls, graph: StateGraph, tail_nodes, arcs):
        head_nodes = graph.aug_target[arcs]
        names = np.unique(np.concatenate([tail_nodes, head_nodes, [graph.start_node]]))
        return cls(
            names,
            np.searchsorted(names, tail_nodes),
            np.searchsorted(names, head_nodes),
            graph.aug_edge[arcs].astype(np.int64),
        )

    def restricted(self, keep: np.ndarray) -> _Subgraph:
        return _Subgraph(self.names, self.tail[keep], self.head[keep], self.plain[keep])

    def dijkstra(self, cost: np.ndarray, sources, reverse: bool = False):
        tail, head = (self.head, self.tail) if reverse else (self.tail, self.head)
        order = np.argsort(tail, kind="stable")
        indptr = np.zeros(len(self.names) + 1, dtype=np.int64)
        np.cumsum(np.bincount(tail, minlength=len(self.names)), out=indptr[1:])
        return sssp.dijkstra(indptr, head[order], order, cost, np.asarray(sources, dtype=np.int64))


def lexicographic_optimum(instance: Instance, order, search: Search | None = None) -> Solution:
    """The path least in objective order[0], then order[1], ... (columns of (length, energy, risk)).

    Stage 0 is a Dijkstra on the whole graph; its optimal arcs (dist_from[u] + w + dist_to[v]
    within TIE_RTOL of the optimum) form a small subgraph, on which the later stages run."""
    search = search or search_for(instance)
    graph = search.graph
    goal = graph.goal_nodes
    cost = np.ascontiguousarray(graph.costs[:, order[0]])
    dist, pred = forward_distances(graph, cost)
    best_node = int(goal[np.argmin(dist[goal])])
    if len(order) == 1:
        return solution_of(search, trace_path(graph, pred, best_node))
    bound = _bound(dist[best_node])
    tails, arcs = sssp.tight_edges(
        graph.aug_indptr,
        graph.aug_target,
        graph.aug_edge,
        cost,
        dist,
        search.to_goal(order[0]),
        bound,
        bound + 1e-6 * abs(bound),
    )
    sub = _Subgraph.of_arcs(graph, tails, arcs)
    start = int(np.searchsorted(sub.names, graph.start_node))
    sub_goal = np.flatnonzero(np.isin(sub.names, goal))  # in the order of graph.goal_nodes
    for stage, column in enumerate(order[1:], start=1):
        weights = graph.costs[sub.plain, column]
        dist, pred = sub.dijkstra(weights, [start])
        best_node = int(sub_goal[np.argmin(dist[sub_goal])])
        if stage == len(order) - 1:
            break
        to_goal, _ = sub.dijkstra(weights, sub_goal, reverse=True)
        sub = sub.restricted(dist[sub.tail] + weights + to_goal[sub.head] <= _bound(dist[best_node]))
    return solution_of(search, trace_path(graph, pred, best_node, sub.names))


# -- the public functions ----------------------------------------------------------------------


def single_objective_optima(instance: Instance) -> list[Solution]:
    """Per objective (length, energy, risk), its lexicographic optimum (see the module doc)."""
    search = search_for(instance)
    return [lexicographic_optimum(instance, [i] + [j for j in range(3) if j != i], search) for i in range(3)]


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
    dist, pred = forward_distances(graph, graph.costs @ weights)
    goal = graph.goal_nodes
    return solution_of(search, trace_path(graph, pred, int(goal[np.argmin(dist[goal])])))
