"""Exact solvers: the state graph, Dijkstra optima, exact fronts against brute force and against
the independent reference vectors, budgets and the command line."""

from __future__ import annotations

import itertools
import json

import numpy as np
import pytest
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from flyover.core.errors import InputError
from flyover.instances.constants import DEFAULT, air_density_ratio
from flyover.instances.matfile import save
from flyover.instances.model import Instance, unused_columns
from flyover.solvers.exact.dijkstra import optimum, reference_box, search_for, single_objective_optima
from flyover.solvers.exact.front import Front, nondominated_tolerant, read_front
from flyover.solvers.exact.graph import StateGraph
from flyover.solvers.exact.pareto import pareto_front
from flyover.solvers.exact.supported import supported_front
from flyover.solvers.objectives import OBJECTIVES, Objectives, violations
from flyover.solvers.paths import FlightPath, flatten
from tests.conftest import public_file, tiny_instance, vectors

PAIRS = [("length", "risk"), ("energy", "risk"), ("length", "energy")]
TRIPLE = ("length", "energy", "risk")


# -- brute force: every elementary path x every level choice ----------------------------------


def elementary_cell_paths(instance: Instance) -> list[list[int]]:
    """All start-goal cell sequences without a repeated cell (depth-first, no state graph)."""
    out, stack = [], [[instance.start_cell]]
    while stack:
        cells = stack.pop()
        if cells[-1] == instance.goal_cell:
            out.append(cells)
            continue
        for _, nxt in instance.neighbours(cells[-1]):
            if nxt not in cells:
                stack.append(cells + [nxt])
    return out


def brute_force_points(instance: Instance) -> np.ndarray:
    paths = []
    for cells in elementary_cell_paths(instance):
        choices = [instance.allowed_levels(c) for c in cells[1:]]
        for levels in itertools.product(*choices):
            paths.append(FlightPath(cells, [instance.start_level, *levels]))
    return Objectives(instance).evaluate_flat(*flatten(paths))


def assert_same_front(found: np.ndarray, expected: np.ndarray, rtol: float = 1e-6):
    assert found.shape == expected.shape, (found.shape, expected.shape)
    np.testing.assert_allclose(found, expected, rtol=rtol)


def check_solutions(instance: Instance, front: Front):
    """Every path feasible, its stored objectives those of the evaluator, no dominated point."""
    objectives = Objectives(instance)
    for solution in front.solutions:
        assert violations(instance, solution.path) == []
        np.testing.assert_allclose(solution.objectives, objectives.evaluate(solution.path), rtol=1e-12)
    points = front.points()
    assert len(nondominated_tolerant(points)) == len(points)
    assert np.all(np.diff(points[:, 0]) >= 0)


TINY = [(seed, rows, cols) for seed, (rows, cols) in enumerate([(3, 3), (3, 4), (4, 3), (3, 3), (3, 4)])]


@pytest.mark.parametrize("seed,rows,cols", TINY)
def test_fronts_equal_brute_force(seed, rows, cols):
    instance = tiny_instance(seed, rows, cols, levels=3, obstacle_share=0.5)
    points = brute_force_points(instance)
    for objs in PAIRS + [TRIPLE]:
        columns = [OBJECTIVES.index(o) for o in objs]
        expected = points[:, columns][nondominated_tolerant(points[:, columns])]
        for method in ("boba*", "boa*") if len(objs) == 2 else ("namoa*dr",):
            front = pareto_front(instance, objs, method=method)
            assert front.exact and front.method == method
            check_solutions(instance, front)
            assert_same_front(front.points(), expected)


def one_direction_front(instance, objs, backward: bool) -> np.ndarray:
    """The front of BOBA*'s forward or backward search alone (no bound from the other), with
    early solutions: the backward one runs over the reversed-move heading graph."""
    from flyover.solvers.exact import boba
    from flyover.solvers.exact.pareto import _solutions

    search = search_for(instance)
    columns = [OBJECTIVES.index(o) for o in objs]
    direction = boba.make_directions(search, columns, workers=1)[int(backward)]
    assert direction.run(10**9, np.inf) == 0
    solutions = _solutions(search, *direction.paths(), reverse=backward)
    for solution in solutions:
        assert violations(instance, solution.path) == []
    points = np.array([s.objectives[columns] for s in solutions])
    return points[nondominated_tolerant(points)]


@pytest.mark.parametrize("seed,rows,cols", TINY)
def test_each_boba_direction_alone_gives_the_brute_force_front(seed, rows, cols):
    instance = tiny_instance(seed, rows, cols, levels=3, obstacle_share=0.5)
    points = brute_force_points(instance)
    for objs in PAIRS:
        columns = [OBJECTIVES.index(o) for o in objs]
        expected = points[:, columns][nondominated_tolerant(points[:, columns])]
        for backward in (False, True):
            found = one_direction_front(instance, objs, backward)
            assert_same_front(found[np.lexsort(found.T[::-1])], expected)


@pytest.mark.parametrize("objs,eps", [(("length", "risk"), 0.0), (TRIPLE, 0.0), (TRIPLE, 0.05)])
def test_label_search_alone_is_the_search_of_the_front(objs, eps):
    """pareto.label_search (the benchmarks' entry point) runs the search pareto_front runs: the
    same labels popped and expanded, as many raw solutions, the search ended."""
    import time

    from flyover.solvers.exact import search_state
    from flyover.solvers.exact.pareto import label_search

    instance = tiny_instance(3, 4, 5, levels=3, obstacle_share=0.4)
    front = pareto_front(instance, objs, eps=eps, method="auto" if eps else ("boa*" if len(objs) == 2 else "namoa*dr"))
    search = search_for(instance)
    columns = [OBJECTIVES.index(o) for o in objs]
    heuristics = np.ascontiguousarray(search.heuristics(columns))
    state, complete = label_search(search, columns, heuristics, time.perf_counter(), eps_scale=1.0 + eps)
    assert complete and state.n_solutions == front.stats["raw_points"]
    assert int(state.counters[search_state.POPS]) == front.stats["labels_popped"]
    assert state.n_closed == front.stats["labels_expanded"]


def same_fronts(a: Front, b: Front):
    """Front for front: the same objective vectors, bit for bit."""
    assert np.array_equal(a.points(), b.points())


@pytest.mark.parametrize("objs", PAIRS)
def test_boba_equals_boa_on_t1(t1_instance, objs):
    boa = pareto_front(t1_instance, objs, method="boa*")
    boba = pareto_front(t1_instance, objs, method="boba*")
    assert boba.method == "boba*" and boba.exact and boa.exact
    check_solutions(t1_instance, boba)
    same_fronts(boba, boa)
    assert boba.stats["forward"]["points"] > 0 and boba.stats["backward"]["points"] > 0
    # the forward direction's heuristics are BOA*'s to the bit (the lexicographic Dijkstra's first column)
    from flyover.solvers.exact import sssp

    search, columns = search_for(t1_instance), [OBJECTIVES.index(o) for o in objs]
    graph = search.graph
    indptr, source, plain_edge = sssp.reverse_csr(graph.aug_indptr, graph.aug_target, graph.aug_edge)
    cost = np.ascontiguousarray(graph.costs[:, columns[0]])
    plain, _ = sssp.dijkstra(indptr, source, plain_edge, cost, graph.goal_nodes.astype(np.int64))
    assert np.array_equal(search.lex(columns[0], columns[1], False)[0][:, 0], plain)
    assert np.array_equal(search.to_goal(columns[0]), plain)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_boba_equals_boa_on_generated_instances(seed):
    from flyover.instances.generator import generate

    instance = generate(30, version=1, seed=seed)
    for objs in PAIRS:
        boa = pareto_front(instance, objs, method="boa*")
        boba = pareto_front(instance, objs, method="boba*")
        check_solutions(instance, boba)
        same_fronts(boba, boa)


def test_boba_does_not_depend_on_the_threads_or_the_rounds(t1_instance, monkeypatch):
    from flyover.solvers.exact import boba as B
    from flyover.solvers.exact.dijkstra import search_for

    search = search_for(t1_instance)
    runs = []
    for workers in (2, 1):
        forward, backward, complete = B.run_boba(search, [0, 2], 0.0, workers=workers)
        assert complete
        runs.append([d.state.sol_g[: d.state.n_solutions].copy() for d in (forward, backward)])
    assert all(np.array_equal(a, b) for a, b in zip(*runs))
    # other round sizes split the front elsewhere, the front is the same
    boa = pareto_front(t1_instance, ("length", "risk"), method="boa*")
    for round_pops in (1000, 1 << 20):
        monkeypatch.setattr(B, "ROUND", round_pops)
        same_fronts(pareto_front(t1_instance, ("length", "risk"), method="boba*"), boa)


def test_auto_takes_boba_on_large_graphs(t1_instance, monkeypatch):
    from flyover.solvers.exact import pareto

    assert pareto_front(t1_instance, ("length", "risk"), max_labels=10).method == "boa*"  # 3.0 M edges
    monkeypatch.setattr(pareto, "BOBA_EDGES", 1_000_000)
    assert pareto_front(t1_instance, ("length", "risk"), max_labels=10).method == "boba*"
    assert pareto_front(t1_instance, TRIPLE, max_labels=10).method == "namoa*dr"


def test_exact_methods_are_checked(t1_instance):
    with pytest.raises(InputError, match="two objectives"):
        pareto_front(t1_instance, TRIPLE, method="boba*")
    with pytest.raises(InputError, match="three objectives"):
        pareto_front(t1_instance, ("length", "risk"), method="namoa*dr")
    with pytest.raises(InputError, match="unknown exact method"):
        pareto_front(t1_instance, ("length", "risk"), method="bod")


def test_weighted_optima_equal_brute_force():
    instance = tiny_instance(7, 3, 4, levels=3, obstacle_share=0.5)
    points = brute_force_points(instance)
    for weights in [(1, 0, 0), (0, 1, 0), (0, 0, 1), (0.3, 0.001, 2.0)]:
        best = optimum(instance, weights, normalise=False)
        assert violations(instance, best.path) == []
        assert best.objectives @ weights == pytest.approx((points @ weights).min(), rel=1e-12)
    ideal, nadir = reference_box(instance)
    np.testing.assert_allclose(ideal, points.min(axis=0), rtol=1e-12)
    assert np.all(nadir >= ideal) and np.all(nadir <= points.max(axis=0))


# -- elementarity: a walk through the plain (cell, level) graph can beat every path ------------


def detour_instance() -> Instance:
    """4x2 cells, 4 levels. Start (3,1) 1-based, goal (3,2) entered at level 4 only. Climbing
    from level 1 to 4 crosses a risk band (levels 2-3) in the start cell and in the cell C =
    (2,2); the cell D = (1,2) north of C is safe. The walk start -> C -> D -> C -> goal climbs
    in D and pays no band, but enters C twice; every path crosses a band once."""
    rows, cols, levels = 4, 2, 4
    n = rows * cols
    cell = lambda r, c: r + rows * c  # noqa: E731
    risk = np.full((n, levels), 0.01)
    start, c_cell, goal = (2, 0), (1, 1), (2, 1)
    risk[cell(*start), 1:3] = 1.0
    risk[cell(*c_cell), 1:3] = 1.0
    for r, c in [(0, 0), (1, 0), (3, 0), (3, 1)]:
        risk[cell(r, c)] = 1.0
    obstacle, ceiling = np.zeros(n, int), np.full(n, levels - 1)
    obstacle[cell(*goal)] = levels - 1
    return Instance(
        name="detour",
        shape=(rows, cols),
        obstacle=obstacle,
        ceiling=ceiling,
        risk=risk,
        rho=air_density_ratio(DEFAULT.altitudes(levels)),
        start=start,
        goal=goal,
        start_level=0,
        unused=unused_columns((rows, cols), start, goal),
    )


def test_plain_graph_walk_repeats_a_cell_but_the_solvers_return_paths():
    instance = detour_instance()
    graph = StateGraph.build(instance)
    plain = csr_matrix((graph.costs[:-1, 2], graph.target, graph.indptr), shape=(graph.n_states,) * 2)
    dist, pred = dijkstra(plain, indices=graph.start_state, return_predecessors=True)
    goal = graph.goal_states[np.argmin(dist[graph.goal_states])]
    walk = [int(goal)]
    while walk[-1] != graph.start_state:
        walk.append(int(pred[walk[-1]]))
    walk_cells = graph.state_cell[walk[::-1]]
    assert dist[goal] == pytest.approx(0.04)
    assert len(set(walk_cells.tolist())) < len(walk_cells)  # the plain optimum is not a path

    true_best = brute_force_points(instance)[:, 2].min()
    assert true_best == pytest.approx(1.0)  # one band is crossed somewhere
    best = optimum(instance, (0, 0, 1), normalise=False)
    assert violations(instance, best.path) == []
    assert best.objectives[2] == pytest.approx(true_best, rel=1e-12)
    front = pareto_front(instance, ("length", "risk"))
    check_solutions(instance, front)
    assert front.points()[:, 1].min() == pytest.approx(true_best, rel=1e-12)
    for backward in (False, True):  # either BOBA* direction alone, the reversed-move graph too
        found = one_direction_front(instance, ("length", "risk"), backward)
        assert found[:, 1].min() == pytest.approx(true_best, rel=1e-12)


# -- the graph ---------------------------------------------------------------------------------


def _costs_are_the_step_costs(instance):
    """Every edge's costs, bit for bit, are Objectives.step_costs (the evaluator's step kernel) of
    the step it stands for; the graph looks them up in that kernel's tables."""
    graph = StateGraph.build(instance)
    source = np.repeat(np.arange(graph.n_states), np.diff(graph.indptr))
    cells, levels = graph.state_cell, graph.state_level
    expected = Objectives(instance).step_costs(cells[source], cells[graph.target], levels[source], levels[graph.target])
    np.testing.assert_array_equal(graph.costs[:-1], expected)
    assert not graph.costs[-1].any()
    return graph


def test_edge_costs_are_the_evaluators_on_a_public_file(t1):
    _costs_are_the_step_costs(t1)


@pytest.mark.parametrize("seed, levels", [(3, 4), (4, 2), (5, 7), (6, 12)])
def test_graph_edges_and_costs(seed, levels):
    instance = tiny_instance(seed, 4, 5, levels=levels)
    graph = _costs_are_the_step_costs(instance)
    source = np.repeat(np.arange(graph.n_states), np.diff(graph.indptr))
    cells, levels = graph.state_cell, graph.state_level
    assert not np.any(cells[graph.target] == instance.start_cell)
    assert not np.any(cells[source] == instance.goal_cell)
    allowed = (levels >= instance.obstacle[cells]) & (levels <= instance.ceiling[cells])
    assert np.all(allowed | (cells == instance.start_cell))
    node = np.repeat(np.arange(graph.n_nodes), np.diff(graph.aug_indptr))
    heading_from, heading_to = node % 3, graph.aug_target % 3
    move = graph.move[graph.aug_edge]
    np.testing.assert_array_equal(node // 3, source[graph.aug_edge])
    assert not np.any((heading_from == 1) & (move == 1)) and not np.any((heading_from == 2) & (move == 0))
    np.testing.assert_array_equal(heading_to, np.select([move == 0, move == 1], [1, 2], 0))


# -- the reference vectors (independent implementation) ---------------------------------------


@pytest.fixture(scope="module")
def t1_instance():
    from flyover.instances import load

    return load(public_file("TestCase1_1"))


def test_ideal_and_payoff_nadir_of_t1(t1_instance):
    ref = vectors("TestCase1_1")
    ideal, nadir = reference_box(t1_instance)
    np.testing.assert_allclose(ideal, ref["ideal"], rtol=1e-9)
    optima = single_objective_optima(t1_instance)
    for i, solution in enumerate(optima):
        assert solution.objectives[i] == pytest.approx(ref["ideal"][i], rel=1e-9)
        assert violations(t1_instance, solution.path) == []
    # the reference breaks ties among optimal paths differently: its payoff nadir must lie in
    # the range the tied optimal paths allow
    low, high = tied_ranges(t1_instance)
    assert np.all(low.max(axis=0) <= np.array(ref["payoff_nadir"]) * (1 + 1e-9))
    assert np.all(np.array(ref["payoff_nadir"]) <= high.max(axis=0) * (1 + 1e-9))
    assert np.all(low.max(axis=0) <= nadir * (1 + 1e-9)) and np.all(nadir <= high.max(axis=0) * (1 + 1e-9))


def tied_ranges(instance):
    """low[i, j], high[i, j]: least and greatest Z_j over the paths optimal for Z_i."""
    search = search_for(instance)
    graph = search.graph
    source = np.repeat(np.arange(graph.n_nodes), np.diff(graph.aug_indptr))
    costs = graph.aug_costs()
    low, high = np.zeros((3, 3)), np.zeros((3, 3))
    goal = graph.goal_nodes
    for i in range(3):
        dist = dijkstra(
            csr_matrix((costs[:, i], graph.aug_target, graph.aug_indptr), shape=(graph.n_nodes,) * 2),
            indices=graph.start_node,
        )
        best = dist[goal].min()
        tight = dist[source] + costs[:, i] + search.to_goal(i)[graph.aug_target] <= best * (1 + 1e-9)
        edges = np.flatnonzero(tight)
        edges = edges[np.argsort(dist[source[edges]], kind="stable")]
        ends = goal[dist[goal] <= best * (1 + 1e-9)]
        for j in range(3):
            lo, hi = np.full(graph.n_nodes, np.inf), np.full(graph.n_nodes, -np.inf)
            lo[graph.start_node] = hi[graph.start_node] = 0.0
            for e in edges:
                a, b = source[e], graph.aug_target[e]
                lo[b] = min(lo[b], lo[a] + costs[e, j])
                hi[b] = max(hi[b], hi[a] + costs[e, j])
            low[i, j], high[i, j] = lo[ends].min(), hi[ends].max()
    return low, high


@pytest.mark.parametrize("objs", [("length", "risk"), ("energy", "risk"), TRIPLE])
def test_t1_fronts_match_reference(t1_instance, objs):
    reference = np.array(vectors("TestCase1_1")["fronts"]["_".join(objs)])
    # the reference compares floating-point sums exactly, so it keeps points that differ from a
    # dominating one only in the last bits; the same tolerance filter removes them
    expected = reference[nondominated_tolerant(reference)]
    front = pareto_front(t1_instance, objs)
    assert front.exact
    check_solutions(t1_instance, front)
    assert_same_front(front.points(), expected)


def test_supported_points_lie_on_the_exact_front(t1_instance):
    exact = pareto_front(t1_instance, ("length", "risk")).points()
    supported = supported_front(t1_instance, ("length", "risk"), n_weights=6)
    assert supported.method == "supported" and "not complete" in supported.note
    check_solutions(t1_instance, supported)
    for point in supported.points():
        assert np.any(np.all(np.isclose(exact, point, rtol=1e-9), axis=1)), point
    assert len(supported.solutions) >= 3


def test_budget_gives_an_inexact_front_of_true_points(t1_instance):
    exact = pareto_front(t1_instance, ("energy", "risk")).points()
    partial = pareto_front(t1_instance, ("energy", "risk"), max_labels=2000)
    assert not partial.exact and "budget" in partial.note
    assert 0 < len(partial.solutions) < len(exact)
    for point in partial.points():
        assert np.any(np.all(np.isclose(exact, point, rtol=1e-9), axis=1))


def test_tiny_tri_objective_budget_and_json_round_trip():
    instance = tiny_instance(11, 4, 4, levels=4)
    front = pareto_front(instance, TRIPLE, max_labels=3)
    assert not front.exact
    full = pareto_front(instance, TRIPLE)
    again = Front.from_json(json.loads(json.dumps(full.to_json(instance))), instance)
    assert again.exact and again.method == "namoa*dr" and again.objectives == TRIPLE
    np.testing.assert_array_equal(again.points(), full.points())
    assert all(a.path == b.path for a, b in zip(again.solutions, full.solutions))


# -- the command -------------------------------------------------------------------------------


def run_cli(*argv):
    from flyover.cli import main

    return main(list(argv))


@pytest.fixture(scope="module")
def tiny_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("exact") / "tiny.mat"
    save(tiny_instance(5, 4, 4, levels=4), path)
    return path


def test_cli_writes_a_front(tiny_file, tmp_path):
    out = tmp_path / "front.json"
    assert (
        run_cli(
            "exact", "--instance", str(tiny_file), "--objectives", "length,energy,risk", "--out", str(out), "--quiet"
        )
        == 0
    )
    obj = json.loads(out.read_text())
    assert obj["exact"] is True and obj["method"] == "namoa*dr" and obj["objectives"] == list(TRIPLE)
    lengths = [s["length"] for s in obj["solutions"]]
    assert lengths == sorted(lengths) and set(obj["solutions"][0]) >= {"cells", "levels", "length", "energy", "risk"}
    out2 = tmp_path / "supported.json"
    assert (
        run_cli(
            "exact",
            "--instance",
            str(tiny_file),
            "--method",
            "supported",
            "--n-weights",
            "5",
            "--out",
            str(out2),
            "--quiet",
        )
        == 0
    )
    supported = json.loads(out2.read_text())
    assert supported["method"] == "supported" and supported["exact"] is False
    assert supported["stats"]["points_pareto_optimal"] is True
    assert read_front(out).exact and not read_front(out2).exact


def test_cli_search_names_the_exact_search(tiny_file, tmp_path):
    points = {}
    for search in ("boba*", "boa*"):
        out = tmp_path / "front.json"
        assert run_cli("exact", "--instance", str(tiny_file), "--search", search, "--out", str(out), "--quiet") == 0
        obj = json.loads(out.read_text())
        assert obj["exact"] is True and obj["method"] == search
        points[search] = [(s["length"], s["risk"]) for s in obj["solutions"]]
    assert points["boba*"] == points["boa*"]


def test_only_a_complete_method_reads_as_exact(tiny_file, tmp_path):
    """A supported or MILP file is never an exact front, even if it says so."""
    out = tmp_path / "supported.json"
    assert (
        run_cli(
            "exact",
            "--instance",
            str(tiny_file),
            "--objectives",
            "length,energy,risk",
            "--method",
            "supported",
            "--n-weights",
            "5",
            "--out",
            str(out),
            "--quiet",
        )
        == 0
    )
    forged = tmp_path / "forged.json"
    forged.write_text(json.dumps(json.loads(out.read_text()) | {"exact": True}))
    front = read_front(forged)
    assert front.method == "supported" and not front.exact and front.points.shape[1] == 3


def test_cli_milp_is_one_optimum_not_a_front(tiny_file, tmp_path, capfd):
    out = tmp_path / "milp.json"
    assert (
        run_cli(
            "exact",
            "--instance",
            str(tiny_file),
            "--objectives",
            "length,energy,risk",
            "--method",
            "milp",
            "--out",
            str(out),
            "--quiet",
        )
        == 0
    )
    assert capfd.readouterr().out == ""
    obj = json.loads(out.read_text())
    assert obj["exact"] is False and obj["stats"]["optimal"] is True and len(obj["solutions"]) == 1


def test_milp_quiet_prints_nothing_on_stdout_in_a_fresh_process(tiny_file, tmp_path):
    import subprocess
    import sys

    out = tmp_path / "milp.json"  # HiGHS prints its banner once per process: a new one would show it
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "flyover",
            "exact",
            "--instance",
            str(tiny_file),
            "--objectives",
            "length,risk",
            "--method",
            "milp",
            "--out",
            str(out),
            "--quiet",
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0 and done.stdout == "" and "HiGHS" not in done.stderr
    assert json.loads(out.read_text())["stats"]["optimal"] is True


@pytest.mark.parametrize(
    "content,message",
    [
        ("{", "not a JSON file"),
        ('{"instance": "x"}', '"solutions" list'),
        ('{"solutions": []}', '"instance"'),
        ('{"instance": "x", "objectives": ["noise"], "solutions": []}', '"objectives"'),
        ('{"instance": "x", "solutions": [{"length": 1}]}', "numeric length, energy and risk"),
    ],
)
def test_read_front_names_the_file_and_the_problem(tmp_path, content, message):
    bad = tmp_path / "bad.json"
    bad.write_text(content)
    with pytest.raises(InputError, match=message) as error:
        read_front(bad)
    assert str(bad) in str(error.value)
    with pytest.raises(InputError, match="no such file"):
        read_front(tmp_path / "missing.json")


@pytest.mark.parametrize(
    "argv,message",
    [
        (["--objectives", "length,noise"], "unknown objective 'noise'"),
        (["--objectives", "risk"], "a front needs at least 2 objectives"),
        (["--objectives", "risk,risk"], "objectives repeat"),
        (["--method", "milp", "--weights", "1,x"], "--weights must be numbers"),
        (["--method", "milp", "--objectives", "length,risk", "--weights", "1"], "--weights needs 2 numbers"),
        (["--time-limit", "nan"], "--time-limit must be a finite positive number of seconds, got nan"),
        (["--time-limit", "inf"], "--time-limit must be a finite positive number of seconds, got inf"),
        (["--time-limit", "0"], "--time-limit must be a finite positive number of seconds"),
        (["--weights", "1,1"], "--weights applies to --method milp only, not --method front"),
        (["--method", "supported", "--weights", "1,1"], "--weights applies to --method milp only"),
        (["--method", "approx", "--search", "boa*"], "--search applies to --method front only"),
        (["--objectives", "length,energy,risk", "--search", "boba*"], "boba* computes exact fronts of two"),
    ],
)
def test_cli_bad_arguments(tiny_file, tmp_path, capsys, argv, message):
    out = tmp_path / "front.json"
    assert run_cli("exact", "--instance", str(tiny_file), *argv, "--out", str(out), "--quiet") == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1 and not out.exists()


def test_cli_refuses_a_milp_too_large(tmp_path, capsys):
    big = tmp_path / "big.mat"
    save(tiny_instance(2, 10, 10, levels=6), big)
    out = tmp_path / "front.json"
    assert run_cli("exact", "--instance", str(big), "--method", "milp", "--out", str(out), "--quiet") == 2
    err = capsys.readouterr().err.strip()
    assert "tiny instances only" in err and len(err.splitlines()) == 1 and not out.exists()


def test_dijkstra_kernel_matches_scipy():
    from flyover.solvers.exact import sssp

    instance = tiny_instance(4, 5, 6, levels=4)
    graph = StateGraph.build(instance)
    rng = np.random.default_rng(0)
    for weights in [np.eye(3)[0], np.eye(3)[2], rng.random(3)]:
        plain_cost = graph.costs @ weights
        matrix = csr_matrix(
            (plain_cost[graph.aug_edge], graph.aug_target, graph.aug_indptr), shape=(graph.n_nodes,) * 2
        )
        expected = dijkstra(matrix, indices=graph.start_node)
        dist, pred = sssp.dijkstra(
            graph.aug_indptr, graph.aug_target, graph.aug_edge, plain_cost, np.array([graph.start_node])
        )
        np.testing.assert_allclose(dist, expected, rtol=1e-12)
        reached = np.flatnonzero(np.isfinite(dist) & (np.arange(graph.n_nodes) != graph.start_node))
        source = np.repeat(np.arange(graph.n_nodes), np.diff(graph.aug_indptr))
        for v in reached[:50]:  # the predecessor lies on an arc into v of matching cost
            arcs = np.flatnonzero((graph.aug_target == v) & (source == pred[v]))
            assert np.any(np.isclose(dist[pred[v]] + plain_cost[graph.aug_edge[arcs]], dist[v], rtol=1e-12))


def test_a_refused_input_leaves_no_output_folder(tmp_path, capsys):
    out = tmp_path / "newdir" / "deeper" / "x.json"
    assert run_cli("exact", "--instance", str(tmp_path / "missing.mat"), "--out", str(out), "--quiet") == 2
    err = capsys.readouterr().err.strip()
    assert "missing.mat" in err and len(err.splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


def test_an_output_below_a_file_or_a_read_only_folder_is_refused_before_any_work(tmp_path, capsys, monkeypatch):
    import os

    blocked = tmp_path / "a-file"
    blocked.write_text("")
    assert run_cli("exact", "--instance", str(tmp_path / "missing.mat"), "--out", str(blocked / "d" / "x.json")) == 2
    assert f"cannot create its folder: {blocked} is a file" in capsys.readouterr().err
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        if os.access(locked, os.W_OK):  # root writes anywhere: the check sees the folder as others do
            real_access = os.access
            monkeypatch.setattr(
                os,
                "access",
                lambda path, mode, **kw: (
                    False if os.path.samefile(path, locked) and mode & os.W_OK else real_access(path, mode, **kw)
                ),
            )
        assert run_cli("exact", "--instance", str(tmp_path / "missing.mat"), "--out", str(locked / "d" / "x.json")) == 2
        err = capsys.readouterr().err.strip()
        assert f"cannot create its folder: {locked} is not writable" in err and len(err.splitlines()) == 1
        assert list(locked.iterdir()) == []
    finally:
        locked.chmod(0o700)
