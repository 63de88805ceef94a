"""The flyover operator set: feasibility by hypothesis, the altitude programme and reroute against
brute force and the exact Dijkstra, determinism, and the pymoo recipe of docs/emo.md."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from flyover.solvers.emo.chromosome import Chromosome, as_X
from flyover.solvers.emo.problem import PathProblem
from flyover.solvers.emo.search_operators import (
    GuidedSampling,
    RelinkCrossover,
    SearchMutation,
    SeededSampling,
    best_levels,
    guided_chromosome,
    reroute,
    weight_vector,
    weighted_optimum,
)
from flyover.solvers.exact.dijkstra import optimum
from flyover.solvers.objectives import violations
from tests.conftest import tiny_instance

instances = st.builds(
    lambda seed, rows, cols, levels, share: tiny_instance(seed, rows, cols, levels, share),
    st.integers(0, 10_000),
    st.integers(2, 7),
    st.integers(2, 7),
    st.integers(2, 6),
    st.sampled_from([0.0, 0.3, 0.7]),
)
SETTINGS = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def weighted_value(problem, x: Chromosome, weights) -> float:
    return float(problem.objectives.evaluate(x.path) @ weights)


def valid(problem, xs):
    for x in xs:
        assert violations(problem.instance, x.path) == []
        assert len(np.unique(x.cells)) == len(x.cells)


# -- every operator gives feasible, elementary paths ---------------------------------------


@SETTINGS
@given(instances, st.integers(0, 2**32 - 1), st.floats(0.0, 8.0))
def test_guided_and_seeded_initialisation_validate(instance, seed, bias):
    problem, rng = PathProblem(instance), np.random.default_rng(seed)
    guided = GuidedSampling(bias)._do(problem, 6, random_state=rng)
    seeded = SeededSampling(0.5, bias)._do(problem, 6, random_state=rng)
    valid(problem, [x[0] for x in guided] + [x[0] for x in seeded])
    counts = problem.counters.extra
    assert counts["guided_walks"] == 6 + 6 - counts["seeded_paths"]  # no walk was ever retried
    assert 1 <= counts["seeded_paths"] <= 3


@SETTINGS
@given(
    instances,
    st.integers(0, 2**32 - 1),
    st.sampled_from(["reroute", "altitude", "levels"]),
    st.sampled_from(["reroute", "altitude", None]),
    st.integers(2, 6),
    st.integers(0, 3),
    st.sampled_from(["three", "weighted"]),
)
def test_mutations_validate(instance, seed, first, second, segment, window, mode):
    problem, rng = PathProblem(instance, mode=mode), np.random.default_rng(seed)
    parents = [guided_chromosome(problem, 1.0, rng) for _ in range(6)]
    before = [(x.cells.copy(), x.levels.copy()) for x in parents]
    kinds = (first,) if second in (None, first) else (first, second)
    out = SearchMutation(1.0, kinds, 0.5, segment, window)._do(problem, as_X(parents), random_state=rng)
    valid(problem, out[:, 0])
    for parent, (cells, levels) in zip(parents, before):  # parents untouched
        assert np.array_equal(parent.cells, cells) and np.array_equal(parent.levels, levels)
    assert sum(problem.counters.extra.get(f"mutated_{k}", 0) for k in kinds) == 6


@SETTINGS
@given(instances, st.integers(0, 2**32 - 1), st.floats(0.0, 1.0))
def test_relink_children_validate(instance, seed, cr):
    problem, rng = PathProblem(instance), np.random.default_rng(seed)
    parents = [guided_chromosome(problem, 0.5, rng) for _ in range(8)]
    X = np.empty((2, 4, 1), dtype=object)
    for k in range(4):
        X[0, k, 0], X[1, k, 0] = parents[2 * k], parents[2 * k + 1]
    out = RelinkCrossover(cr)._do(problem, X, random_state=rng)
    valid(problem, out.reshape(-1))
    for k in range(4):  # each child's cells come from its parents, start to goal
        for child in out[:, k, 0]:
            assert child.cells[0] == instance.start_cell and child.cells[-1] == instance.goal_cell
            assert set(child.cells) <= set(X[0, k, 0].cells) | set(X[1, k, 0].cells)


def test_relink_exchanges_the_part_between_two_shared_cells():
    from flyover.solvers.emo.search_operators import relink_pair
    from tests.solvers.test_emo_operators import cells_of, open_grid

    instance = open_grid(rows=5, cols=4)
    a = Chromosome(cells_of(instance, [(2, 0), (2, 1), (2, 2), (2, 3)]), np.array([0, 1, 1, 1]), 0.1)
    b = Chromosome(cells_of(instance, [(2, 0), (1, 1), (2, 2), (2, 3)]), np.array([0, 2, 2, 2]), 0.9)
    # shared cells at (a, b) positions: start (0, 0), (2, 2) at (2, 2), goal (3, 3)
    expected = {}
    for pa, qa in [(0, 2), (0, 3), (2, 3)]:
        first = (
            np.r_[a.cells[:pa], b.cells[pa:qa], a.cells[qa:]],
            np.r_[a.levels[:pa], b.levels[pa:qa], a.levels[qa:]],
        )
        second = (
            np.r_[b.cells[:pa], a.cells[pa:qa], b.cells[qa:]],
            np.r_[b.levels[:pa], a.levels[pa:qa], b.levels[qa:]],
        )
        expected[(pa, qa)] = tuple(tuple(map(tuple, child)) for child in (first, second))
    seen = set()
    for seed in range(40):
        first, second = relink_pair(a, b, np.random.default_rng(seed))
        got = tuple(tuple(map(tuple, (child.cells, child.levels))) for child in (first, second))
        assert got in expected.values() and (first.weight, second.weight) == (0.1, 0.9)
        seen.add(got)
    assert len(seen) == 3
    c = Chromosome(cells_of(instance, [(2, 0), (3, 1), (3, 2), (2, 3)]), np.zeros(4, np.int64))
    assert relink_pair(a, c, np.random.default_rng(0)) is None  # only start and goal are shared


# -- the altitude programme is exact ---------------------------------------------------------


@pytest.mark.parametrize("seed", range(8))
def test_altitude_programme_equals_brute_force(seed):
    instance = tiny_instance(seed, rows=3, cols=4, levels=4, obstacle_share=0.3)
    problem, rng = PathProblem(instance), np.random.default_rng(seed)
    x = guided_chromosome(problem, 1.0, rng)
    weights = weight_vector(problem, rng)
    levels = best_levels(problem, x.cells, weights)
    choices = [range(instance.obstacle[c], instance.ceiling[c] + 1) for c in x.cells[1:]]
    brute = min(
        weighted_value(problem, x.with_levels(np.array([instance.start_level, *combo])), weights)
        for combo in itertools.product(*choices)
    )
    assert levels[0] == instance.start_level
    assert weighted_value(problem, x.with_levels(levels), weights) == pytest.approx(brute, rel=1e-12)


@pytest.mark.parametrize("seed", range(8))
def test_altitude_programme_on_a_stretch_equals_brute_force(seed):
    """The levels of cells i+1..j-1 re-optimised with those of i and j kept (j the goal: free)."""
    from flyover.solvers.emo.search_operators import best_stretch_levels

    instance = tiny_instance(seed, rows=4, cols=6, levels=4, obstacle_share=0.3)
    problem, rng = PathProblem(instance), np.random.default_rng(seed)
    x = guided_chromosome(problem, 0.5, rng)
    weights = weight_vector(problem, rng)
    n = len(x.cells)
    for i, j in {(0, n - 1), (1, min(n - 1, 4)), (max(0, n - 4), n - 1), (n // 3, max(n // 3 + 1, n // 2))}:
        levels = best_stretch_levels(problem, x, i, j, weights)
        inner = range(i + 1, j + 1 if j == n - 1 else j)
        choices = [range(instance.obstacle[x.cells[t]], instance.ceiling[x.cells[t]] + 1) for t in inner]
        brute = np.inf
        for combo in itertools.product(*choices):
            row = x.levels.copy()
            row[list(inner)] = combo
            brute = min(brute, weighted_value(problem, x.with_levels(row), weights))
        assert np.array_equal(levels[: i + 1], x.levels[: i + 1])
        kept = j if j < n - 1 else n  # from cell j on (the goal's level is free)
        assert np.array_equal(levels[kept:], x.levels[kept:])
        assert violations(instance, x.with_levels(levels).path) == []
        assert weighted_value(problem, x.with_levels(levels), weights) == pytest.approx(brute, rel=1e-12)


def choice_walk(dom, bias, rng):
    """The guided walk's rule with numpy's Generator.choice, step by step."""
    inst, succ = dom.instance, dom.successors
    here, heading, cells = inst.start_cell, 0, [inst.start_cell]
    while here != inst.goal_cell:
        options, weights = [], []
        for move in range(succ.shape[1]):
            nxt = succ[here, move]
            if nxt < 0 or (heading == 1 and move == 1) or (heading == 2 and move == 0):
                continue
            to = 1 if move == 0 else (2 if move == 1 else 0)
            if dom.alive[nxt, to]:
                options.append((nxt, to))
                weights.append(np.exp(-bias * (dom.steps_to_goal[nxt] - dom.steps_to_goal[here])))
        weights = np.array(weights)
        here, heading = options[int(rng.choice(len(options), p=weights / weights.sum()))]
        cells.append(here)
    return np.array(cells)


@pytest.mark.parametrize("seed", range(6))
def test_guided_walk_draws_as_generator_choice_would(seed):
    """The numba walk takes the moves Generator.choice would take and leaves the generator where
    those draws leave it (a buffered 32-bit half included)."""
    from flyover.solvers.emo.search_operators import domain, guided_walk

    instance = tiny_instance(seed, rows=4 + seed, cols=5 + seed, levels=3, obstacle_share=0.3)
    dom = domain(PathProblem(instance))
    if not dom.alive[instance.start_cell, 0]:
        pytest.skip("no path from start to goal")
    for bias in (0.0, 1.0, 3.5):
        first, second = np.random.default_rng(seed), np.random.default_rng(seed)
        first.integers(0, 7), second.integers(0, 7)  # a 32-bit half waits in the buffer
        for _ in range(5):
            assert np.array_equal(guided_walk(dom, bias, first), choice_walk(dom, bias, second))
        assert first.integers(0, 7, size=4).tolist() == second.integers(0, 7, size=4).tolist()
        assert first.random() == second.random()


# -- the operators' graph is solvers.exact's --------------------------------------------------


def _plain_edges_by_move(graph):
    """solvers.exact's plain edges read the lean graph's way: for each state (c, a), for each move
    m in order, every state of succ[c, m] (ascending level). Returns (sources, targets)."""
    sources, targets = [], []
    for s in range(graph.n_states):
        for d in graph.succ[graph.state_cell[s]]:
            if d >= 0:
                states = np.arange(graph.cell_offset[d], graph.cell_offset[d + 1])
                sources.append(np.full(len(states), s))
                targets.append(states)
    return np.concatenate(sources), np.concatenate(targets)


@pytest.mark.parametrize("seed", range(6))
def test_search_graph_equals_the_exact_solvers_graph(seed):
    """Same states and moves, the same edges in the same order, every edge's looked-up costs bit
    for bit solvers.exact's (the evaluator's step costs), and the sweep's costs to the goal of
    every augmented node equal to solvers.exact's Dijkstra on the transposed augmented graph."""
    from flyover.solvers.emo.kernels import dag_to_goal, edge_costs
    from flyover.solvers.emo.search_graph import build
    from flyover.solvers.exact import sssp
    from flyover.solvers.exact.graph import StateGraph

    instance = tiny_instance(seed, rows=3 + seed, cols=4 + seed % 3, levels=2 + seed % 4, obstacle_share=0.3)
    objectives = PathProblem(instance).objectives
    exact, lean = StateGraph.build(instance, objectives), build(instance, objectives)
    for name in ["state_cell", "state_level", "cell_offset", "goal_states"]:
        a, b = getattr(exact, name), getattr(lean, name)
        assert a.dtype == b.dtype and np.array_equal(a, b), name
    assert (exact.start_state, exact.n_nodes) == (lean.start_state, lean.n_nodes)
    sources, targets = _plain_edges_by_move(lean)
    assert np.array_equal(sources, np.repeat(np.arange(exact.n_states), np.diff(exact.indptr)))
    assert np.array_equal(targets, exact.target)
    looked_up = np.empty((len(sources), 3))
    climb, risk, state_level, rows = lean.costing
    edge_costs(climb, risk, lean.state_cell, state_level, rows, sources, targets, looked_up)
    assert np.array_equal(looked_up, exact.costs[:-1])
    indptr, source, edge = sssp.reverse_csr(exact.aug_indptr, exact.aug_target, exact.aug_edge)
    weights_rows = np.vstack([np.eye(3), np.random.default_rng(seed).random((2, 3))])
    table, _ = dag_to_goal(
        lean.climb,
        lean.risk,
        lean.state_level,
        weights_rows,
        lean.cell_offset,
        lean.succ,
        *instance.shape,
        instance.east,
        instance.goal_cell,
    )
    for k, weights in enumerate(weights_rows):
        expected, _ = sssp.dijkstra(
            indptr, source, edge, np.ascontiguousarray(exact.costs @ weights), exact.goal_nodes.astype(np.int64)
        )
        got = table[:, k]
        assert np.array_equal(np.isfinite(got), np.isfinite(expected))
        finite = np.isfinite(expected)
        assert got[finite] == pytest.approx(expected[finite], rel=1e-12, abs=1e-300)


# -- the seeds are weighted-sum optima --------------------------------------------------------


@pytest.mark.parametrize("seed", range(8))
def test_seeded_a_star_finds_the_weighted_optimum(seed):
    """A* with the grid's combined bound gives a path as good as solvers.exact's Dijkstra, for
    the unit weight vectors (the seeds' corners) and random ones, on grids of 1-4 steps; the
    bound never exceeds any node's cost to the goal (solvers.exact's Dijkstra backwards)."""
    from flyover.solvers.emo.search_operators import domain
    from flyover.solvers.exact import sssp
    from flyover.solvers.exact.graph import StateGraph

    instance = tiny_instance(seed, rows=6, cols=7, levels=5, obstacle_share=0.3)
    problem, rng = PathProblem(instance), np.random.default_rng(seed)
    dom = domain(problem)
    dom.bound_grid = 1 + seed % 4
    exact = StateGraph.build(instance, problem.objectives)
    indptr, source, edge = sssp.reverse_csr(exact.aug_indptr, exact.aug_target, exact.aug_edge)
    for weights in [*(np.eye(3) / dom.span), *(weight_vector(problem, rng) for _ in range(4))]:
        x = weighted_optimum(problem, weights)
        assert violations(instance, x.path) == []
        expected = float(optimum(instance, weights, normalise=False).objectives @ weights)
        assert weighted_value(problem, x, weights) == pytest.approx(expected, rel=1e-12)
        table, columns, shares = dom.goal_bound(weights)
        cost, _ = sssp.dijkstra(indptr, source, edge, exact.costs @ weights, exact.goal_nodes.astype(np.int64))
        finite = np.isfinite(cost)
        assert np.all(np.isinf(table[~finite][:, columns])) and np.all(np.isfinite(table[finite]))
        bound = table[finite][:, columns] @ shares
        assert np.all(bound <= cost[finite] * (1 + 1e-12) + 1e-300)


# -- reroute finds the known best sub-path ---------------------------------------------------


@pytest.mark.parametrize("seed", range(6))
def test_reroute_of_the_whole_path_in_a_whole_window_is_the_weighted_optimum(seed):
    """Start and goal are the end states and the window holds the grid: the best sub-path is the
    weighted-sum optimum of the instance (solvers.exact's Dijkstra)."""
    instance = tiny_instance(seed, rows=5, cols=5, levels=4)
    problem, rng = PathProblem(instance), np.random.default_rng(seed)
    x = guided_chromosome(problem, 0.0, rng)
    weights = weight_vector(problem, rng)
    goal_level = optimum(instance, weights, normalise=False).path.levels[-1]
    x = x.with_levels(np.concatenate([x.levels[:-1], [goal_level]]))  # the optimum's end state
    if violations(instance, x.path):
        pytest.skip("the optimum's goal level is not allowed here")
    best = reroute(problem, x, 0, len(x.cells) - 1, weights, margin=100)
    expected = float(optimum(instance, weights, normalise=False).objectives @ weights)
    assert violations(instance, best.path) == []
    assert weighted_value(problem, best, weights) == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("seed", range(6))
def test_reroute_keeps_an_optimal_segment_and_improves_any_other(seed):
    instance = tiny_instance(seed, rows=5, cols=6, levels=4)
    problem, rng = PathProblem(instance), np.random.default_rng(seed)
    weights = weight_vector(problem, rng)
    opt = optimum(instance, weights, normalise=False).path
    x = Chromosome(np.asarray(opt.cells), np.asarray(opt.levels))
    if len(x.cells) > 3:  # a segment of an optimal path is an optimal sub-path: value unchanged
        kept = reroute(problem, x, 1, len(x.cells) - 2, weights, margin=100)
        assert weighted_value(problem, kept, weights) == pytest.approx(weighted_value(problem, x, weights), rel=1e-12)
    y = guided_chromosome(problem, 0.5, rng)
    for i, j in [(0, len(y.cells) - 1), (0, len(y.cells) // 2), (len(y.cells) // 3, len(y.cells) - 1)]:
        if j - i >= 2:
            z = reroute(problem, y, i, j, weights, margin=1)
            assert violations(instance, z.path) == []
            assert weighted_value(problem, z, weights) <= weighted_value(problem, y, weights) * (1 + 1e-12)
            assert np.array_equal(z.cells[: i + 1], y.cells[: i + 1]) and z.cells[-1] == y.cells[-1]


# -- runs ---------------------------------------------------------------------------------------


def test_same_seed_same_front_with_the_flyover_set():
    from flyover.solvers.emo.run import default_config, solve

    instance = tiny_instance(11, rows=8, cols=9, levels=5)
    config = default_config("nsga2", operators="flyover")
    first, second = (solve(instance, config, 600, 3).to_json(instance, timing=False) for _ in range(2))
    assert first == second
    assert first["config"]["operators"] == "flyover" and first["config"]["mutation"] == "reroute+altitude"
    assert first["counters"]["relaxed_edges"] > 0
    other = solve(instance, config, 600, 4).to_json(instance, timing=False)
    assert other["history"] != first["history"] or other["solutions"] != first["solutions"]


def test_the_documented_pymoo_recipe_runs_and_counts(t1):
    """docs/emo.md's three lines: the counters are the problem's, which minimize does not copy."""
    from pymoo.optimize import minimize

    from flyover.solvers.emo import PathProblem as Exported
    from flyover.solvers.emo import paper_algorithm

    problem = Exported(t1)
    res = minimize(problem, paper_algorithm("nsga2", operators="flyover", pop_size=20), ("n_eval", 200), seed=1)
    assert res.problem is problem and problem.n_evaluated == 200
    assert problem.counters.extra["relaxed_edges"] > 0 and problem.counters.extra["seeded_paths"] >= 1
    for x in res.X[:, 0]:
        assert violations(t1, x.path) == []
    assert np.allclose(res.F, np.array([x.objectives for x in res.X[:, 0]]))
    paper = PathProblem(t1)
    minimize(paper, paper_algorithm("spea2", pop_size=20), ("n_eval", 100), seed=1)
    assert paper.counters.walks == 20 + paper.counters.dead_end_walks and paper.counters.mutated_offspring > 0


# -- the command line --------------------------------------------------------------------------


@pytest.fixture(scope="module")
def small_file(tmp_path_factory):
    from flyover.instances.generator import generate
    from flyover.instances.matfile import save

    return str(save(generate(12, 1, 3, levels=6), tmp_path_factory.mktemp("ops") / "small.mat"))


def solve_args(small_file, out, *extra):
    return [
        "solve",
        "--instance",
        small_file,
        "--algorithm",
        "spea2",
        "--evaluations",
        "300",
        "--seed",
        "2",
        "--pop",
        "20",
        "--quiet",
        "--out",
        str(out),
        *extra,
    ]


def test_solve_records_every_component_and_the_run_cost(small_file, tmp_path):
    import json

    from flyover.cli import main

    out = tmp_path / "front.json"
    assert main(
        solve_args(
            small_file,
            out,
            "--operators",
            "flyover",
            "--mutation",
            "reroute",
            "--segment",
            "5",
            "--init",
            "guided",
            "--bias",
            "2",
        )
    ) in (0, None)
    front = json.loads(out.read_text())
    assert front["config"] == {
        "algorithm": "spea2",
        "pop_size": 20,
        "cr": 0.8,
        "mp": 1.0,
        "mu": None,
        "mode": "three",
        "operators": "flyover",
        "init": "guided",
        "mutation": "reroute",
        "crossover": "relink",
        "bias": 2.0,
        "segment": 5,
        "window": 2,
    }
    assert front["cpu_seconds"] > 0 and front["counters"]["relaxed_edges"] > 0
    assert len(front["history_cpu_seconds"]) == len(front["history"])
    assert front["history_cpu_seconds"] == sorted(front["history_cpu_seconds"])
    from flyover.solvers.emo.run import RunConfig

    assert RunConfig(**front["config"]).to_json() == front["config"]  # the record reruns the same run


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--operators", "magic"], "unknown operator set 'magic'"),
        (["--mutation", "teleport"], "unknown mutation 'teleport'"),
        (["--segment", "5"], "segment applies only to mutation reroute"),
        (["--operators", "flyover", "--seed-share", "2"], "seed_share must be a number in [0.0, 1.0], got 2.0"),
    ],
)
def test_solve_refuses_bad_components_in_one_line(small_file, tmp_path, capsys, extra, message):
    from flyover.cli import main

    out = tmp_path / "front.json"
    assert main(solve_args(small_file, out, *extra)) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and "\n" not in err and not out.exists()
