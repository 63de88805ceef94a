"""Exact Pareto fronts by label setting on the heading-augmented state graph: BOA* for a pair of
objectives, NAMOA*dr for all three. Heuristics are the exact single-objective distances to the
goal (reverse Dijkstra), which are consistent.

Exactness: every path of the augmented graph is an elementary path of SPEC §2 and every
elementary path is one of its paths (see graph.py), so the label-setting front over it is the
front over SPEC §2's paths. The search compares floating-point sums exactly; the final front is
then filtered with the relative tolerance ``front.FRONT_RTOL`` so that sums of the same steps in
another order do not leave near-duplicate or near-dominated points (docs/exact.md).

Approximation (``eps`` > 0): NAMOA*dr over apex-path pairs (apex.py, after A*pex, Zhang et al.
2022; two objectives run it with a zero third), which returns feasible paths such that every
Pareto-optimal point is (1 + ε)-dominated by one of them. Hence, for any reference point,
HV(returned) <= HV(exact front) <= HV(returned / (1 + ε)). TestCase2_1 tri-objective, ε = 0.01:
0.65 M labels popped against 4.25 M for the exact front. A tri-objective front also carries the
search's lower-bound set (``Front.lower``): the f of every pair the goal test dropped and the apex
of every pair popped at the goal, filtered to its non-dominated rows. Every Pareto-optimal point
is no less than one of them (the pair covering its path at the moment it was dropped or reached
the goal stands for it), so HV(exact front) <= HV(lower set): the slack the search used, not the
1 + ε it was allowed.

Budget: past ``time_limit`` seconds or ``max_labels`` labels taken from the open list the search
stops and the front is returned with ``exact = False``. The points found until then are still
Pareto-optimal (they are found in lexicographic order and none is dominated later), and the
open labels bound what is missing (``open_bound``): every Pareto-optimal point not found is no
less than the f of an open label.
"""

from __future__ import annotations

import time

import numpy as np
from tqdm import tqdm

from flyover.core.errors import InputError
from flyover.instances.model import Instance
from flyover.solvers.exact import search_state as L
from flyover.solvers.exact.apex import WIDTH
from flyover.solvers.exact.boa import boa_star
from flyover.solvers.exact.boba import prepare as boba_prepare
from flyover.solvers.exact.boba import run_boba
from flyover.solvers.exact.dijkstra import Search, search_for
from flyover.solvers.exact.front import Front, Solution, sort_and_filter
from flyover.solvers.exact.graph import level_offsets
from flyover.solvers.exact.namoa import namoa_apex, namoa_dr
from flyover.solvers.objectives import OBJECTIVES, violations
from flyover.solvers.paths import FlightPath

CHUNK = 1 << 18  # labels per kernel call between budget checks
EXACT_METHODS = ("auto", "boba*", "boa*", "namoa*dr")
# "auto" takes BOBA* for two objectives from this many search edges on (docs/exact.md, "BOBA*":
# on TestCase1_1, 3.0 M edges, its extra preparation outweighs the halved search; on
# TestCase2_1, 12.5 M, it pops fewer labels than BOA* and on two threads)
BOBA_EDGES = 5_000_000


def parse_objectives(objectives, least: int = 2) -> tuple[str, ...]:
    """A tuple of distinct objective names; InputError otherwise."""
    if isinstance(objectives, str):
        objectives = [o.strip() for o in objectives.split(",") if o.strip()]
    objectives = tuple(objectives)
    unknown = [o for o in objectives if o not in OBJECTIVES]
    if unknown:
        raise InputError(f"unknown objective {unknown[0]!r} (choose from {', '.join(OBJECTIVES)})")
    if len(set(objectives)) != len(objectives):
        raise InputError(f"objectives repeat: {','.join(objectives)}")
    if len(objectives) < least:
        raise InputError(f"a front needs at least {least} objectives, got {len(objectives)}")
    return objectives


def pareto_front(
    instance: Instance,
    objectives=("length", "risk"),
    time_limit: float | None = None,
    max_labels: int | None = None,
    progress: bool = False,
    eps: float = 0.0,
    method: str = "auto",
) -> Front:
    """The exact front (``eps`` = 0) or a (1 + eps)-approximate one (``eps`` > 0: see the module
    docstring for the guarantee); past the budget, the points proved Pareto-optimal so far and
    the open bound (``stats["open_bound"]``). ``method`` (exact fronts): "boba*" (bidirectional)
    or "boa*" for two objectives, "namoa*dr" for three; "auto" (default): BOBA* for two
    objectives from ``BOBA_EDGES`` search edges on, else BOA*, and NAMOA*dr for three."""
    objectives = parse_objectives(objectives)
    if not (np.isfinite(eps) and eps >= 0):
        raise InputError(f"eps must be a finite number >= 0, got {eps}")
    if method not in EXACT_METHODS:
        raise InputError(f"unknown exact method {method!r} (choose from {', '.join(EXACT_METHODS)})")
    if method in ("boa*", "boba*") and (len(objectives) != 2 or eps > 0):
        raise InputError(f"{method} computes exact fronts of two objectives")
    if method == "namoa*dr" and (len(objectives) != 3 or eps > 0):
        raise InputError("namoa*dr computes exact fronts of three objectives")
    began = time.perf_counter()
    search = search_for(instance)
    if method == "auto":
        method = "boba*" if len(objectives) == 2 and eps == 0 and search.graph.n_aug_edges >= BOBA_EDGES else "default"
    columns = [OBJECTIVES.index(o) for o in objectives]
    if method == "boba*":
        return _boba_front(instance, search, objectives, columns, began, time_limit, max_labels, progress)
    heuristics = np.ascontiguousarray(search.heuristics(columns))
    prepared = time.perf_counter()
    state, complete = label_search(search, columns, heuristics, began, time_limit, max_labels, progress, 1.0 + eps)
    labels = state.sol_label[: state.n_solutions]
    solutions = _solutions(search, *L.trace(state.lnode, state.lparent, labels))
    raw = len(solutions)
    solutions = sort_and_filter(solutions, objectives)
    seconds = time.perf_counter() - began
    graph = search.graph
    stats: dict = {
        "states": graph.n_states,
        "edges": graph.n_edges,
        "search_edges": graph.n_aug_edges,
        "prepare_seconds": round(prepared - began, 4),
        "search_seconds": round(seconds - (prepared - began), 4),
        "labels_popped": int(state.counters[L.POPS]),
        "labels_expanded": state.n_closed,
        "labels_generated": int(state.counters[L.PUSHES]) + 1,
        "raw_points": raw,
        "points_pareto_optimal": eps == 0,
    }
    search_name = "namoa*dr-apex" if eps > 0 else ("boa*" if len(columns) == 2 else "namoa*dr")
    if eps > 0:
        stats["search"] = search_name
    method = "approx" if eps > 0 else search_name
    if complete:
        note = (
            ""
            if eps == 0
            else (
                f"(1+{eps:g})-approximate front: every Pareto-optimal point is "
                f"(1+{eps:g})-dominated by a point of this file"
            )
        )
        front = Front(
            instance.name, objectives, eps == 0, method, seconds, solutions, note, stats, eps=eps if eps > 0 else None
        )
        if eps > 0 and len(columns) == 3:  # what bounds the front's HV from above (indicators.hypervolume_bounds)
            front.lower = state.lower_set()
        return front
    stats["open_bound"] = open_bound(state, heuristics, objectives)
    covered = "missing" if eps == 0 else "not (1+eps)-dominated by a point here"
    proved = "Pareto-optimal" if stats["points_pareto_optimal"] else "feasible"
    note = (
        f"budget reached after {stats['labels_popped']} labels: every point is {proved}; every "
        f"Pareto-optimal point {covered} has {objectives[0]} >= open_bound.least_f[0] "
        f"= {stats['open_bound']['least_f'][0]:.10g} and no objective below open_bound.least_f"
    )
    return Front(instance.name, objectives, False, method, seconds, solutions, note, stats)


def _boba_front(instance, search, objectives, columns, began, time_limit, max_labels, progress) -> Front:
    """BOBA* (boba.py): the forward search's solutions, then the backward one's."""
    graph_built, cpu0 = time.perf_counter(), time.process_time()  # (search_for: the graph, or the cache)
    search.backward_graph  # noqa: B018 (the reversed-move graph, cached)
    reversed_built, cpu1 = time.perf_counter(), time.process_time()
    boba_prepare(search, columns)  # the four lexicographic Dijkstras, on two threads (cached)
    prepared, cpu2 = time.perf_counter(), time.process_time()
    bar = tqdm(desc=f"{instance.name} front", unit=" labels", disable=not progress, leave=False, mininterval=0.5)
    try:
        forward, backward, complete = run_boba(search, columns, began, time_limit, max_labels, bar=bar)
    finally:
        bar.close()
    solutions = _solutions(search, *forward.paths()) + _solutions(search, *backward.paths(), reverse=True)  # type: ignore[misc]
    raw = len(solutions)
    solutions = sort_and_filter(solutions, objectives)
    seconds = time.perf_counter() - began
    graph = search.graph
    f, b = forward.state, backward.state
    stats = {
        "states": graph.n_states,
        "edges": graph.n_edges,
        "search_edges": graph.n_aug_edges,
        "prepare_seconds": round(prepared - began, 4),
        "prepare": {
            "graph_seconds": round(graph_built - began, 4),
            "backward_graph_seconds": round(reversed_built - graph_built, 4),
            "heuristics_seconds": round(prepared - reversed_built, 4),
            "backward_graph_cpu_seconds": round(cpu1 - cpu0, 4),
            "heuristics_cpu_seconds": round(cpu2 - cpu1, 4),
        },
        "search_seconds": round(seconds - (prepared - began), 4),
        "labels_popped": int(f.counters[L.POPS] + b.counters[L.POPS]),
        "labels_expanded": f.n_closed + b.n_closed,
        "labels_generated": int(f.counters[L.PUSHES] + b.counters[L.PUSHES]) + 2,
        "raw_points": raw,
        "points_pareto_optimal": True,
        "forward": _direction_stats(forward),
        "backward": _direction_stats(backward),
    }
    if complete:
        return Front(instance.name, objectives, True, "boba*", seconds, solutions, "", stats)
    # each direction's open labels bound the missing points (boba.py): take the larger bound
    ahead = open_bound(f, forward.h, objectives)
    behind = open_bound(b, backward.h, objectives[::-1])
    least = np.maximum(ahead["least_f"], behind["least_f"][::-1]).tolist()
    stats["open_bound"] = {"open_labels": ahead["open_labels"] + behind["open_labels"], "least_f": least}
    note = (
        f"budget reached after {stats['labels_popped']} labels: every point is Pareto-optimal; every "
        f"Pareto-optimal point missing has no objective below open_bound.least_f "
        f"= {least}"
    )
    return Front(instance.name, objectives, False, "boba*", seconds, solutions, note, stats)


def _direction_stats(d) -> dict:
    s = d.state
    return {
        "labels_popped": int(s.counters[L.POPS]),
        "labels_expanded": s.n_closed,
        "points": s.n_solutions,
        "cpu_seconds": round(d.cpu, 3),
    }


def open_bound(state: L.SearchState, heuristics: np.ndarray, objectives) -> dict:
    """What the open labels left by a cut-off search bound: ``least_f``, per objective, the least
    f = g + h over the open labels (the first entry is the heap's top key). Every Pareto-optimal
    point the search has not found is no less than f of some open label, so it has no
    objective below ``least_f``; the front is complete below ``least_f[0]`` in the first."""
    size = int(state.counters[L.HEAP_SIZE])
    nodes = state.heap[:size]
    counts = state.osize[nodes]
    if counts.sum() == 0:
        return {"open_labels": 0, "least_f": [float("inf")] * len(objectives)}
    owner = np.repeat(nodes, counts)
    rank = np.arange(len(owner)) - np.repeat(np.cumsum(counts) - counts, counts)
    f = state.opool[state.ostart[owner] + rank, : len(objectives)] + heuristics[owner]
    return {"open_labels": int(len(owner)), "least_f": f.min(axis=0).tolist()}


def label_search(
    search: Search,
    columns,
    heuristics: np.ndarray,
    began: float,
    time_limit: float | None = None,
    max_labels: int | None = None,
    progress: bool = False,
    eps_scale: float = 1.0,
) -> tuple[L.SearchState, bool]:
    """The label search of :func:`pareto_front` without the front: BOA* over two cost
    ``columns``, NAMOA*dr over three, the apex-path search when ``eps_scale`` (1 + eps) > 1, with
    ``heuristics`` the columns' distances to the goal (``search.heuristics(columns)``). Runs in
    kernel calls of ``CHUNK`` labels, growing the state's arrays between them, until the search
    ends, ``time_limit`` seconds have passed since ``began`` (a ``time.perf_counter()`` value) or
    ``max_labels`` labels are popped. Returns (the search state, whether the search ended)."""
    graph = search.graph
    # all three columns in order: the graph's own array (a copy is 0.7 GB on a 250x250 grid)
    costs = graph.costs if list(columns) == [0, 1, 2] else np.ascontiguousarray(graph.costs[:, columns])
    is_goal = np.zeros(graph.n_nodes, dtype=bool)
    is_goal[graph.goal_nodes] = True
    max_degree = int(np.diff(graph.aug_indptr).max())
    apex = eps_scale > 1
    if apex and len(columns) == 2:  # a zero third objective: the tri-objective apex search is bi-objective
        costs = np.ascontiguousarray(np.column_stack([costs, np.zeros(len(costs))]))
        heuristics = np.ascontiguousarray(np.column_stack([heuristics, np.zeros(len(heuristics))]))
    state = L.SearchState(
        graph.n_nodes,
        heuristics.shape[1],
        graph.start_node,
        heuristics[graph.start_node],
        max_degree=max_degree,
        open_columns=WIDTH if apex else None,
        parents=np.int32 if heuristics.shape[1] == 3 else np.int64,
    )
    if state.dims == 2:
        state.keys[0] = heuristics[graph.start_node]  # BOA*'s heap keeps the keys in heap order
    offsets = level_offsets(graph.indptr, graph.state_cell, costs) if state.dims == 3 else None
    bar = tqdm(
        desc=f"{search.graph.instance.name} front", unit=" labels", disable=not progress, leave=False, mininterval=0.5
    )
    complete = True
    try:
        while True:
            if time_limit is not None and time.perf_counter() - began > time_limit:
                complete = False
                break
            limit = state.counters[L.POPS] + CHUNK
            if max_labels is not None:
                limit = min(limit, int(max_labels))
            status = _kernel_call(graph, costs, heuristics, is_goal, max_degree, limit, eps_scale, state, offsets)
            state.check_lower()
            bar.update(int(state.counters[L.POPS]) - bar.n)
            bar.set_postfix(points=state.n_solutions, open_nodes=int(state.counters[L.HEAP_SIZE]), refresh=False)
            if status == L.DONE:
                break
            if status != L.BUDGET:
                state.grow(status, graph.instance.name)
                continue
            if max_labels is not None and state.counters[L.POPS] >= max_labels:
                complete = False
                break
    finally:
        bar.close()
    return state, complete


def _kernel_call(graph, costs, heuristics, is_goal, max_degree, limit, eps_scale, s: L.SearchState, offsets) -> int:
    head = (graph.aug_indptr, graph.aug_target, graph.aug_edge, costs, heuristics, is_goal, max_degree, limit)
    if s.dims == 2:
        return boa_star(
            *head,
            *s.boa_arrays(),
            True,
            np.inf,
            False,
            np.zeros((1, 2)),
            np.zeros(1, dtype=np.int64),
        )
    apex = s.opool.shape[1] == WIDTH
    return (namoa_apex if apex else namoa_dr)(
        *head,
        float(eps_scale),
        s.counters,
        s.heap,
        s.npos,
        s.keys,
        s.lnode,
        s.lparent,
        s.sol_label,
        s.sol_g,
        s.fstart,
        s.fsize,
        s.fcap,
        s.fmeta,
        s.pool,
        s.pg1,
        s.recent,
        s.opool,
        s.opar,
        s.ostart,
        s.osize,
        s.ocap,
        np.zeros(WIDTH if apex else 0),
        s.lower,
        offsets,
    )


def _solutions(search: Search, nodes, offsets, reverse: bool = False) -> list[Solution]:
    """The solutions along the given node sequences (flat, with offsets); ``reverse``: each
    runs from a goal node to the start (BOBA*'s backward search)."""
    count = len(offsets) - 1
    if reverse:
        nodes = np.concatenate([nodes[offsets[i] : offsets[i + 1]][::-1] for i in range(count)] or [nodes])
    cells, levels = search.graph.node_cells_levels(nodes)
    values = search.objectives.evaluate_flat(cells, levels, offsets) if count else np.zeros((0, 3))
    out = []
    for i in range(count):
        path = FlightPath(cells[offsets[i] : offsets[i + 1]], levels[offsets[i] : offsets[i + 1]])
        problems = violations(search.graph.instance, path)
        if problems:  # cannot happen for paths of the augmented graph; never return one
            raise RuntimeError(f"label setting produced an infeasible path: {problems[0]}")
        out.append(Solution(path, values[i]))
    return out
