"""Supported points: a sweep of weighted sums, each solved exactly by Dijkstra.

The cheap alternative where the complete front costs too much. Each weight vector is strictly
positive on the chosen objectives (objectives scaled by the ideal-to-payoff-nadir range), so its
optimum is Pareto-optimal; the two (or three) lexicographic optima close the ends. The set is
NOT the complete front: points in the non-convex parts of the front are missed, so the front is
written ``"exact": false`` and its stats say ``"points_pareto_optimal": true``.
"""

from __future__ import annotations

import itertools
import time

import numpy as np
from pymoo.util.ref_dirs import get_reference_directions
from tqdm import tqdm

from flyover.solvers.exact.dijkstra import _forward, _solution, _trace, lexicographic_optimum, reference_box, search_for
from flyover.solvers.exact.front import Front, sort_and_filter
from flyover.solvers.exact.pareto import parse_objectives
from flyover.solvers.objectives import OBJECTIVES

NOTE = "supported points only (weighted-sum optima): every point is Pareto-optimal, but the front is not complete"
MIN_WEIGHT = 1e-4  # share given to an objective a lattice direction leaves at 0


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
    for direction in tqdm(
        weight_vectors(len(columns), n_weights), desc="weighted sums", disable=not progress, leave=False
    ):
        weights = np.zeros(3)
        weights[columns] = direction / scale[columns]
        dist, pred = _forward(graph, graph.costs @ weights)
        solutions.append(_solution(search, _trace(graph, pred, int(goal[np.argmin(dist[goal])]))))
    solutions = sort_and_filter(solutions, objectives)
    return Front(
        instance.name,
        objectives,
        False,
        "supported",
        time.perf_counter() - began,
        solutions,
        NOTE,
        {"weights": int(n_weights), "points_pareto_optimal": True},
    )
