"""Supported points: a sweep of weighted sums, each solved exactly by Dijkstra.

The cheap alternative where the complete front costs too much. Each weight vector is strictly
positive on the chosen objectives (objectives scaled by the ideal-to-payoff-nadir range), so its
optimum is Pareto-optimal; the two (or three) lexicographic optima close the ends. The set is
NOT the complete front: points in the non-convex parts of the front are missed, so the front is
written ``"exact": false`` and its stats say ``"points_pareto_optimal": true``.

The sweep also bounds the front from below: its stats keep every weighted optimum as
``"weighted_optima"``, rows ``[w_length, w_energy, w_risk, c]`` (w in objective units, 0 for an
objective outside the front's set; c the optimum's w.f, shrunk by ``OPTIMUM_SLACK``). Every
feasible path has w.f >= c, so the region the true front dominates lies in the intersection of
these half-spaces (:func:`flyover.solvers.indicators.hypervolume_upper_bound`).
"""

from __future__ import annotations

import itertools
import time

import numpy as np
from pymoo.util.ref_dirs import get_reference_directions
from tqdm import tqdm

from flyover.solvers.exact.dijkstra import (
    forward_distances,
    lexicographic_optimum,
    reference_box,
    search_for,
    solution_of,
    trace_path,
)
from flyover.solvers.exact.front import Front, sort_and_filter
from flyover.solvers.exact.pareto import parse_objectives
from flyover.solvers.objectives import OBJECTIVES

NOTE = "supported points only (weighted-sum optima): every point is Pareto-optimal, but the front is not complete"
MIN_WEIGHT = 1e-4  # share given to an objective a lattice direction leaves at 0
# c is shrunk by this share: the graph's sums and w.f of the traced path may round differently, and
# a c above the true minimum would cut off part of the front.
OPTIMUM_SLACK = 1e-9


def weight_vectors(n_objectives: int, n_weights: int) -> np.ndarray:
    """About n_weights directions on the simplex (Das-Dennis lattice), none with a zero entry."""
    if n_objectives == 2:
        t = (np.arange(n_weights) + 0.5) / n_weights
        return np.stack([t, 1 - t], axis=1)
    partitions = 1
    while len(get_reference_directions("das-dennis", n_objectives, n_partitions=partitions + 1)) <= n_weights:
        partitions += 1
    directions = get_reference_directions("das-dennis", n_objectives, n_partitions=partitions)
    directions = np.maximum(directions, MIN_WEIGHT)
    return directions / directions.sum(axis=1, keepdims=True)


def supported_front(instance, objectives=("length", "risk"), n_weights: int = 50, progress: bool = False) -> Front:
    objectives = parse_objectives(objectives)
    began = time.perf_counter()
    search = search_for(instance)
    graph = search.graph
    columns = [OBJECTIVES.index(o) for o in objectives]
    ideal, nadir = reference_box(instance)
    scale = np.maximum(nadir - ideal, 1e-12 * np.maximum(np.abs(ideal), 1.0))
    solutions = [
        lexicographic_optimum(instance, list(order) + [c for c in range(3) if c not in order], search)
        for order in itertools.permutations(columns)
    ]
    goal = graph.goal_nodes
    optima = []
    for direction in tqdm(
        weight_vectors(len(columns), n_weights), desc="weighted sums", disable=not progress, leave=False
    ):
        weights = np.zeros(3)
        weights[columns] = direction / scale[columns]
        dist, pred = forward_distances(graph, graph.costs @ weights)
        optimum = solution_of(search, trace_path(graph, pred, int(goal[np.argmin(dist[goal])])))
        solutions.append(optimum)
        optima.append(_half_space(weights, optimum))
    solutions = sort_and_filter(solutions, objectives)
    return Front(
        instance.name,
        objectives,
        False,
        "supported",
        time.perf_counter() - began,
        solutions,
        NOTE,
        {"weights": int(n_weights), "points_pareto_optimal": True, "weighted_optima": optima},
    )


def _half_space(weights: np.ndarray, optimum) -> list[float]:
    """[w_length, w_energy, w_risk, c]: every feasible path f has w.f >= c."""
    value = float(weights @ np.asarray(optimum.objectives, dtype=float))
    return [*map(float, weights), value - OPTIMUM_SLACK * abs(value)]
