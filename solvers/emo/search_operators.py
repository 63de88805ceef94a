"""The flyover operator set: operators that change cells towards the front (docs/emo.md).

- :class:`GuidedSampling` (``init: guided``): a random walk whose moves favour the goal's side
  (weight exp(-bias x steps-to-goal gained)) and never enter a dead end (a backward reachability
  mask over (cell, heading)), so every walk reaches the goal at the first attempt.
- :class:`SeededSampling` (``init: seeded``): a share of the population from weighted-sum optima of
  the state graph under random weight vectors (A* bounded by exact costs to the goal under the
  weight vectors of a grid on the simplex, one sweep of the acyclic graph), the rest guided.
- :class:`SearchMutation` (``mutation``: ``reroute``, ``altitude`` or both with a share): ``reroute``
  replaces a segment by the best sub-path between its end states under a random weight vector,
  searched in a window of the state graph; ``altitude`` gives the path's cells (at most 64 steps
  of them) their exact best level profile under a random weight vector.
- :class:`RelinkCrossover` (``crossover: relink``): the children exchange the parts between two
  cells both parents visit; levels travel with their cells.

The searches run on the heading-augmented state graph of solvers.exact (built for them by
search_graph.py: the same states and edges, costed by lookup), whose paths are exactly the elementary
paths; a sub-path that starts in the heading the path had and ends in a heading its next move
allows keeps the whole path elementary. Weight vectors are uniform on the simplex
over the objectives normalised by the problem's box. Counts go to ``problem.counters.extra``.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np
from pymoo.core.sampling import Sampling

from flyover.core.cache import PerObject
from flyover.solvers.emo.chromosome import Chromosome, as_X, draw_levels
from flyover.solvers.emo.kernels import (
    alive_mask,
    astar,
    dag_to_goal,
    level_profile,
    relink_usable,
    reroute_segment,
    shared_cells,
)
from flyover.solvers.emo.kernels import guided_walk as kernel_guided_walk
from flyover.solvers.emo.operators import LevelMutation, OffspringMutation, PairCrossover
from flyover.solvers.emo.search_graph import GRAPHS_KEPT, search_graph

NORTH, SOUTH = 0, 1  # move numbers in instances.model.MOVES


def weight_vector(problem, rng: np.random.Generator) -> np.ndarray:
    """Uniform on the simplex (normalised exponentials), scaled so that it weighs the
    box-normalised objectives."""
    share = rng.standard_exponential(3)
    return share / (share.sum() * domain(problem).span)


# -- the domain the operators read (built once per problem) ---------------------------------


class Domain:
    """Per-problem tables of the flyover operators: steps to the goal, the dead-end mask, the
    state of each (cell, level) and scratch arrays of the searches."""

    def __init__(self, problem):
        inst, table = problem.instance, problem.table
        self.instance, self.table = inst, table
        self.steps_to_goal, self.successors, self.alive = _GOAL_TABLES.get(inst, lambda i: _goal_tables(i, table))
        self.problem = problem
        self._dist = self._pred = None

    @cached_property
    def graph(self):
        """The instance's :class:`search_graph.SearchGraph` (solvers.exact's plain state graph,
        built without what only the exact solvers read)."""
        return search_graph(self.problem.instance, self.problem.objectives)

    @cached_property
    def span(self) -> np.ndarray:
        """Payoff nadir minus ideal (1 where they agree): the weight vectors' scale."""
        span = self.problem.box.nadir - self.problem.box.ideal
        return np.where(span > 0, span, 1.0)

    # the bounds' weight vectors: a triangular grid with this many steps per side on the simplex
    # of box-normalised weights (1: the three objectives alone)
    bound_grid = 3

    @cached_property
    def grid(self) -> tuple[np.ndarray, list]:
        """(points, triangles): the grid's points on the simplex (the three corners first) and
        its triangles as triples of point numbers."""
        r = self.bound_grid
        corners = [(r, 0, 0), (0, r, 0), (0, 0, r)]
        coords = corners + [
            (a, b, r - a - b) for a in range(r + 1) for b in range(r + 1 - a) if (a, b, r - a - b) not in corners
        ]
        number = {c: k for k, c in enumerate(coords)}
        triangles = []
        for a in range(r):
            for b in range(r - a):
                c = r - a - b
                triangles.append((number[(a + 1, b, c - 1)], number[(a, b + 1, c - 1)], number[(a, b, c)]))
                if c >= 2:
                    triangles.append(
                        (number[(a + 1, b, c - 1)], number[(a, b + 1, c - 1)], number[(a + 1, b + 1, c - 2)])
                    )
        return np.array(coords, dtype=np.float64) / r, triangles

    @cached_property
    def to_goal(self) -> np.ndarray:
        """(augmented nodes, grid points): each node's least cost to the goal under the weight
        vector g / span of each grid point g (:func:`kernels.dag_to_goal`, one sweep for all);
        computed once per process for the instance and span (a whole run of the flyover set costs
        a few times this sweep, and a worker runs many on one instance)."""
        by_span = _TO_GOAL.get(self.instance, lambda i: {})
        key = self.span.tobytes()
        if key not in by_span:
            if len(by_span) >= SPANS_KEPT:
                by_span.pop(next(iter(by_span)))
            by_span[key] = self._sweep_to_goal()
        return by_span[key]

    def _sweep_to_goal(self) -> np.ndarray:
        points, _ = self.grid
        graph, inst = self.graph, self.instance
        dist, _ = dag_to_goal(
            graph.climb,
            graph.risk,
            graph.state_level,
            np.ascontiguousarray(points / self.span),
            graph.cell_offset,
            graph.succ,
            inst.shape[0],
            inst.shape[1],
            inst.east,
            inst.goal_cell,
        )
        return dist

    def goal_bound(self, weights: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(table, columns, shares): sum_i shares[i] x table[v, columns[i]] is a consistent lower
        bound on node v's cost to the goal under ``weights``. The least cost to the goal is a
        minimum of linear functions of the weight vector, so concave: the bounds of the corners
        of the grid triangle that holds the weights, combined with the weights' barycentric
        coordinates in it (shrunk by 1e-12 against rounding), bound it, and each is consistent
        for its own weights."""
        points, triangles = self.grid
        sigma = weights * self.span
        total = sigma.sum()
        point = np.array([sigma[0] / total, sigma[1] / total, 1.0])
        best_tri, best_mu = None, None
        for tri in triangles:
            mu = np.linalg.solve(np.vstack([points[list(tri), 0], points[list(tri), 1], np.ones(3)]), point)
            if best_mu is None or mu.min() > best_mu.min():
                best_tri, best_mu = tri, mu
        assert best_mu is not None  # the grid has triangles
        shares = total * np.maximum(best_mu, 0.0) * (1.0 - 1e-12)
        return self.to_goal, np.array(best_tri, dtype=np.int64), np.ascontiguousarray(shares)

    def search_scratch(self):
        """dist (all inf between searches), pred and the indexed heap's arrays (key, pos (all -1
        between searches), heap, touched) over the augmented nodes."""
        if self._dist is None:
            n = self.graph.n_nodes
            self._dist = np.full(n, np.inf)
            self._pred = np.full(n, -1, dtype=np.int64)
            self._heap = (
                np.empty((n, 1)),
                np.full(n, -1, dtype=np.int64),
                np.empty(n, np.int64),
                np.empty(n, np.int64),
            )
        return self._dist, self._pred, self._heap

    def state_of(self, cells: np.ndarray, levels: np.ndarray) -> np.ndarray:
        graph = self.graph
        first = graph.cell_offset[cells]
        return first + levels - graph.state_level[first]


def domain(problem) -> Domain:
    return problem.search_domain


def _goal_tables(inst, table) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(steps to the goal per cell, successors per (cell, heading), the dead-end mask): pure
    functions of the instance, which the operators only read."""
    rows = inst.shape[0]
    cells = np.arange(inst.n_cells)
    d_row = np.abs(cells % rows - inst.goal_cell % rows)
    d_col = np.abs(cells // rows - inst.goal_cell // rows)
    steps_to_goal = d_col + np.maximum(0, d_row - d_col)
    successors = np.ascontiguousarray(table.successors, dtype=np.int64)
    return steps_to_goal, successors, alive_mask(successors, int(inst.goal_cell))


# Built once per process for the last instances used, as their search graphs are (search_graph.py):
# every run of a worker on one instance shares them; the bounds per box span too (a study gives an
# instance one box)
DOMAINS_KEPT = GRAPHS_KEPT
SPANS_KEPT = 2
_GOAL_TABLES: PerObject = PerObject(DOMAINS_KEPT)
_TO_GOAL: PerObject = PerObject(DOMAINS_KEPT)


def headings(instance, cells: np.ndarray) -> np.ndarray:
    """The heading of each cell of a path: 0 on entering a column (and at the start), 1 after a
    north move, 2 after a south move."""
    rows = instance.shape[0]
    out = np.zeros(len(cells), dtype=np.int64)
    same_column = cells[1:] // rows == cells[:-1] // rows
    d_row = cells[1:] % rows - cells[:-1] % rows
    out[1:] = np.where(same_column, np.where(d_row < 0, 1, 2), 0)
    return out


# -- initialisation -------------------------------------------------------------------------


def guided_walk(dom: Domain, bias: float, rng: np.random.Generator) -> np.ndarray:
    """The cells of a walk from start to goal whose move probabilities are proportional to
    exp(-bias x change in steps-to-goal), over the moves that keep the goal reachable: numba's
    :func:`kernels.guided_walk` with one uniform of ``rng`` per step, drawn as Generator.choice
    draws them (a bit generator that can ``advance`` is left exactly where one choice per step
    would have left it)."""
    inst = dom.instance
    weight_of = np.array([np.exp(-bias * np.int64(d)) for d in range(-4, 5)])
    bits = rng.bit_generator
    state = bits.state if hasattr(bits, "advance") else None
    uniforms = rng.random(inst.n_cells)  # a walk visits each cell at most once
    cells, used = kernel_guided_walk(
        dom.successors, dom.alive, dom.steps_to_goal, inst.start_cell, inst.goal_cell, weight_of, uniforms
    )
    if state is not None:  # as if only ``used`` doubles were drawn (advance drops the buffered
        bits.state = state  # 32-bit half, which drawing doubles keeps: it is put back)
        bits.advance(used)  # type: ignore[attr-defined]  # PCG64's (numpy's annotations name only BitGenerator)
        if "has_uint32" in state:
            bits.state = {**bits.state, "has_uint32": state["has_uint32"], "uinteger": state["uinteger"]}
    return cells


def guided_chromosome(problem, bias: float, rng: np.random.Generator) -> Chromosome:
    dom = domain(problem)
    if not dom.alive[problem.instance.start_cell, 0]:
        from flyover.solvers.emo.operators import WalkError

        raise WalkError(f"instance {problem.instance.name}: no path leads from start to goal")
    cells = guided_walk(dom, bias, rng)
    problem.counters.add("guided_walks")
    levels = np.full(len(cells), problem.instance.start_level, dtype=np.int64)
    levels = draw_levels(problem.table, cells, levels, np.arange(1, len(cells)), rng)
    return Chromosome(cells, levels, rng.random())


class GuidedSampling(Sampling):
    def __init__(self, bias: float = 1.0):
        super().__init__()
        self.bias = bias

    def _do(self, problem, n_samples, *args, random_state=None, **kwargs):
        return as_X([guided_chromosome(problem, self.bias, random_state) for _ in range(n_samples)])


def weighted_optimum(problem, weights: np.ndarray) -> Chromosome:
    """A least weighted path of the whole state graph: A* from the start with the bound of
    :meth:`Domain.goal_bound`, exact like a Dijkstra but settling only the nodes whose cost plus
    bound stays below the optimum."""
    dom = domain(problem)
    graph = dom.graph
    weights = np.ascontiguousarray(weights, dtype=np.float64)
    dist, pred, scratch = dom.search_scratch()
    nodes, relaxed = astar(
        *graph.weighted_search(weights),
        *dom.goal_bound(weights),
        graph.start_node,
        problem.instance.goal_cell,
        dist,
        pred,
        scratch,
    )
    problem.counters.add("relaxed_edges", relaxed)
    if len(nodes) == 0:
        from flyover.solvers.emo.operators import WalkError

        raise WalkError(f"instance {problem.instance.name}: no path leads from start to goal")
    cells, levels = graph.node_cells_levels(nodes)
    return Chromosome(cells, levels)


class SeededSampling(Sampling):
    """round(share x n) chromosomes from weighted-sum optima (distinct paths only; a repeated one
    is replaced by a guided walk), the rest guided walks. The first three weight vectors are the
    unit vectors, so the population starts with an optimum of each objective (up to ties)."""

    def __init__(self, share: float = 0.2, bias: float = 1.0):
        super().__init__()
        self.share, self.bias = share, bias

    def _do(self, problem, n_samples, *args, random_state=None, **kwargs):
        rng, out, seen = random_state, [], set()
        corners = np.eye(3) / domain(problem).span  # each objective's own optimum first
        for k in range(int(round(self.share * n_samples))):
            x = weighted_optimum(problem, corners[k] if k < 3 else weight_vector(problem, rng))
            x.weight = float(rng.random())
            if x.cells.tobytes() + x.levels.tobytes() not in seen:
                seen.add(x.cells.tobytes() + x.levels.tobytes())
                problem.counters.add("seeded_paths")
                out.append(x)
        while len(out) < n_samples:
            out.append(guided_chromosome(problem, self.bias, rng))
        return as_X(out)


# -- mutation -------------------------------------------------------------------------------


def reroute(problem, x: Chromosome, i: int, j: int, weights: np.ndarray, margin: int) -> Chromosome:
    """x with cells i..j replaced by the least weighted sub-path between the states (cells[i],
    levels[i]) and (cells[j], levels[j]) whose states lie within ``margin`` rows and ``margin``
    levels of the segment's rows and levels, between its end columns; x itself when the best
    sub-path is the segment (which always lies in the window)."""
    dom = domain(problem)
    dist, pred, scratch = dom.search_scratch()
    cells, levels, found, relaxed = reroute_segment(
        *dom.graph.weighted_search(weights), x.cells, x.levels, i, j, margin, dist, pred, scratch
    )
    problem.counters.add("relaxed_edges", relaxed)
    problem.counters.add("reroutes")
    if not found:  # cannot happen: the segment itself lies in the window
        raise RuntimeError("the windowed search lost the path's own segment")
    if len(cells) == 0:
        return x
    problem.counters.add("reroutes_changed")
    return Chromosome(cells, levels, x.weight)


def best_levels(problem, cells: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """The least weighted level row of a fixed cell row (the start keeps the start level)."""
    first = domain(problem).state_of(cells[:1], np.array([problem.instance.start_level]))[0]
    return _level_row(problem, cells, weights, first, -1)


def best_stretch_levels(problem, x: Chromosome, i: int, j: int, weights: np.ndarray) -> np.ndarray:
    """x's level row with the levels of cells i+1..j-1 replaced by their least weighted choice
    given the levels of cells i and j (j the goal: its level is free too)."""
    dom = domain(problem)
    first = dom.state_of(x.cells[i : i + 1], x.levels[i : i + 1])[0]
    last = -1 if j == len(x.cells) - 1 else dom.state_of(x.cells[j : j + 1], x.levels[j : j + 1])[0]
    levels = x.levels.copy()
    levels[i : j + 1] = _level_row(problem, x.cells[i : j + 1], weights, first, last)
    return levels


def _level_row(problem, cells, weights, first: int, last: int) -> np.ndarray:
    dom = domain(problem)
    graph = dom.graph
    states, relaxed = level_profile(*graph.costing, weights, graph.cell_offset, graph.succ, cells, first, last)
    problem.counters.add("relaxed_edges", relaxed)
    if len(states) == 0:  # cannot happen: the path's own levels are a profile
        raise RuntimeError("the altitude programme found no level profile")
    return graph.state_level[states].astype(np.int64)


# The altitude mutation re-optimises at most this many steps of a path (a uniformly placed
# stretch of a longer path; a shorter path whole): its cost grows with the steps, and on a
# 250 x 250 grid a path has about 480.
ALTITUDE_STEPS = 64

REROUTE, ALTITUDE, LEVELS = "reroute", "altitude", "levels"
KINDS = (REROUTE, ALTITUDE, LEVELS)


class SearchMutation(OffspringMutation):
    """With probability MP an offspring is mutated by one of ``kinds``: the first with probability
    ``share`` when there are two, else the only one. ``reroute`` takes a segment of 2..``segment``
    steps at a uniform position and a window of ``window`` rows either side; ``levels`` is the
    paper's level mutation with rate mu."""

    def __init__(
        self,
        mp: float = 1.0,
        kinds=(REROUTE, ALTITUDE),
        share: float = 0.5,
        segment: int = 12,
        window: int = 3,
        mu: float | None = None,
    ):
        super().__init__(mp)
        unknown = [k for k in kinds if k not in KINDS]
        if unknown or not 1 <= len(kinds) <= 2:
            raise ValueError(f"mutation kinds must be one or two of {', '.join(KINDS)}, got {kinds}")
        self.kinds, self.share, self.segment, self.window = tuple(kinds), share, segment, window
        self.levels = LevelMutation(1.0, mu)

    def mutate(self, problem, x: Chromosome, rng: np.random.Generator) -> Chromosome:
        kind = self.kinds[0] if len(self.kinds) == 1 or rng.random() < self.share else self.kinds[1]
        problem.counters.add(f"mutated_{kind}")
        if kind == LEVELS:
            return self.levels.mutate(problem, x, rng)
        weights = weight_vector(problem, rng)
        if kind == ALTITUDE:
            steps = len(x.cells) - 1
            if steps <= ALTITUDE_STEPS:
                levels = best_levels(problem, x.cells, weights)
            else:
                i = int(rng.integers(0, steps - ALTITUDE_STEPS + 1))
                levels = best_stretch_levels(problem, x, i, i + ALTITUDE_STEPS, weights)
            return x if np.array_equal(levels, x.levels) else x.with_levels(levels)
        steps = len(x.cells) - 1
        length = min(int(rng.integers(2, max(self.segment, 2) + 1)), steps)
        i = int(rng.integers(0, steps - length + 1))
        return reroute(problem, x, i, i + length, weights, self.window)


# -- crossover ------------------------------------------------------------------------------


def relink_pair(a: Chromosome, b: Chromosome, rng: np.random.Generator, tries: int = 8):
    """Two children exchanging the parts between two cells p, q visited by both parents in the
    same order: a[..p) + b[p..q) + a[q..] and b[..p) + a[p..q) + b[q..]; None when no pair of
    shared cells gives two elementary children within ``tries`` draws."""
    in_a, in_b = shared_cells(a.cells, b.cells)
    if len(in_a) < 3:  # start and goal only: the exchange would swap the parents
        return None
    for _ in range(tries):
        p, q = np.sort(rng.choice(len(in_a), size=2, replace=False))
        if not relink_usable(a.cells, a.levels, b.cells, b.levels, in_a, in_b, p, q):
            continue
        pa, qa, pb, qb = in_a[p], in_a[q], in_b[p], in_b[q]
        first = (
            np.concatenate([a.cells[:pa], b.cells[pb:qb], a.cells[qa:]]),
            np.concatenate([a.levels[:pa], b.levels[pb:qb], a.levels[qa:]]),
        )
        second = (
            np.concatenate([b.cells[:pb], a.cells[pa:qa], b.cells[qb:]]),
            np.concatenate([b.levels[:pb], a.levels[pa:qa], b.levels[qb:]]),
        )
        return Chromosome(*first, a.weight), Chromosome(*second, b.weight)
    return None


class RelinkCrossover(PairCrossover):
    """Path relinking with probability CR per mating; a mating without two usable shared cells
    keeps the parents (counted as ``relink_failed``)."""

    def __init__(self, cr: float = 0.9):
        super().__init__(cr)

    def cross(self, problem, a: Chromosome, b: Chromosome, rng: np.random.Generator) -> tuple[Chromosome, Chromosome]:
        children = relink_pair(a, b, rng)
        problem.counters.add("relinks" if children is not None else "relink_failed")
        return children if children is not None else (a, b)
