"""Evolutionary runs: valid non-dominated paths, exact budgets, determinism, the command."""

from __future__ import annotations

import json

import numpy as np
import pytest

from flyover.cli import main
from flyover.solvers.emo.run import RunConfig, default_config, solve
from flyover.solvers.indicators import box_for, nondominated
from flyover.solvers.objectives import Objectives, violations
from tests.conftest import tiny_instance, vectors
from tests.solvers.test_indicators import payoff_nadir_bounds


@pytest.fixture(scope="module")
def t1_box(t1):
    return box_for(t1)


def test_the_box_is_the_exact_ideal_and_payoff_nadir(t1, t1_box):
    v = vectors("TestCase1_1")
    assert np.allclose(t1_box.ideal, v["ideal"], rtol=1e-9)
    # the reference file's own payoff nadir breaks ties among optimal paths differently: an upper bound
    assert np.all(t1_box.nadir <= np.array(v["payoff_nadir"]) * (1 + 1e-9))
    low, high = payoff_nadir_bounds(np.array(v["fronts"]["length_energy_risk"]), v["ideal"])
    assert np.all(t1_box.nadir >= low * (1 - 1e-9)) and np.all(t1_box.nadir <= high * (1 + 1e-9))


def test_default_nsga3_uses_91_reference_directions_for_92_individuals(t1):
    from flyover.solvers.emo.algorithms import build_algorithm, das_dennis_partitions

    config = default_config("nsga3")
    algorithm = build_algorithm(config, n_obj=3)
    assert config.pop_size == algorithm.pop_size == 92 and das_dennis_partitions(3, 92) == 12
    ref_dirs = algorithm.ref_dirs
    assert ref_dirs.shape == (91, 3) and np.allclose(ref_dirs.sum(axis=1), 1.0)
    assert np.allclose(ref_dirs * 12, np.round(ref_dirs * 12))
    assert len({tuple(np.round(d * 12).astype(int)) for d in ref_dirs}) == 91  # the 12-partition lattice


def test_nsga3_with_the_flyover_set_keeps_distinct_objective_vectors_first():
    """The flyover set's NSGA-III survival puts repeated objective vectors behind every distinct
    one (kept only to fill the population); the paper's NSGA-III keeps pymoo's survival."""
    from pymoo.algorithms.moo.nsga3 import ReferenceDirectionSurvival
    from pymoo.core.population import Population

    from flyover.solvers.emo.algorithms import DistinctReferenceDirectionSurvival, build_algorithm

    flyover = build_algorithm(default_config("nsga3", operators="flyover"), n_obj=3)
    paper = build_algorithm(default_config("nsga3"), n_obj=3)
    assert isinstance(flyover.survival, DistinctReferenceDirectionSurvival)
    assert type(paper.survival) is ReferenceDirectionSurvival
    rng = np.random.default_rng(0)
    distinct = rng.random((30, 3))
    distinct /= distinct.sum(axis=1, keepdims=True)  # one non-dominated front
    F = np.vstack([distinct, distinct[:10], distinct[:10]])
    survival = DistinctReferenceDirectionSurvival(flyover.ref_dirs)
    for n_survive, expected in [(20, 20), (30, 30), (45, 30)]:
        pop = Population.new(F=F[rng.permutation(len(F))])
        kept = survival._do(None, pop, n_survive, random_state=np.random.default_rng(1))
        assert len(kept) == n_survive
        assert len(np.unique(kept.get("F"), axis=0)) == expected


# -- runs -----------------------------------------------------------------------------------


def check_result(instance, result, evaluations):
    objectives = Objectives(instance)
    assert result.evaluations == evaluations
    assert result.paths and len(result.paths) == len(result.F)
    for path in result.paths:
        assert violations(instance, path) == []
    assert np.allclose(objectives.evaluate(result.paths), result.F, rtol=0, atol=0)
    assert nondominated(result.F).all()
    assert len({tuple(f) for f in result.F.tolist()}) == len(result.F)
    assert [h.evaluations for h in result.history] == sorted(h.evaluations for h in result.history)
    assert result.history[-1].evaluations == evaluations
    assert 15 <= len(result.checkpoints) <= 21
    assert result.checkpoints[-1].evaluations == evaluations
    assert np.array_equal(result.checkpoints[-1].points, result.F)
    assert result.counters.evaluations == evaluations and result.counters.generations == len(result.history)


@pytest.mark.parametrize("algorithm", ["nsga2", "nsga3", "spea2"])
@pytest.mark.parametrize("mode", ["three", "weighted"])
def test_every_algorithm_runs_on_testcase1_1(t1, t1_box, algorithm, mode):
    config = RunConfig(algorithm, 20, 0.9, 1.0, None, mode)
    reference = np.array(vectors("TestCase1_1")["fronts"]["length_energy_risk"])
    result = solve(t1, config, 300, seed=3, exact_box=t1_box, reference_front=reference)
    check_result(t1, result, 300)
    assert all(h.igd_plus is not None and h.igd_plus > 0 for h in result.history)


def test_same_seed_same_file_other_seed_other_file(t1, t1_box):
    config = RunConfig("nsga2", 12, 0.9, 1.0, None, "weighted")
    dump = lambda seed: json.dumps(solve(t1, config, 240, seed, exact_box=t1_box).to_json(t1, timing=False))  # noqa: E731
    assert dump(5) == dump(5)
    assert dump(5) != dump(6)


def test_elementwise_evaluation_gives_the_same_run(t1, t1_box):
    config = RunConfig("spea2", 10, 0.8, 1.0, None, "three")
    batch = solve(t1, config, 200, 9, exact_box=t1_box).to_json(t1, timing=False)
    assert solve(t1, config, 200, 9, exact_box=t1_box, elementwise=True).to_json(t1, timing=False) == batch


def test_default_configs_follow_the_paper():
    assert default_config("nsga2") == RunConfig("nsga2", 100, 0.9, 1.0, None, "three")
    assert default_config("nsga3").pop_size == 92 and default_config("nsga3").cr == 1.0
    assert default_config("spea2").cr == 0.8


@pytest.mark.parametrize(
    "change, message",
    [
        (dict(pop_size=3), "population size"),
        (dict(cr=1.5), "CR"),
        (dict(cr=-0.1), "CR"),
        (dict(algorithm="moead"), "unknown algorithm"),
        (dict(mu=2.0), "mu"),
        (dict(mode="four"), "mode"),
    ],
)
def test_bad_parameters_are_refused(change, message):
    from flyover.core.errors import InputError

    with pytest.raises(InputError, match=message):
        RunConfig(**dict(RunConfig().to_json(), **change)).validate()


def test_the_package_exports_the_names_others_import():
    import flyover.solvers.emo as emo
    from flyover.core.errors import InputError

    assert emo.ALGORITHMS == ("nsga2", "nsga3", "spea2", "smsemoa") and emo.MODES == ("three", "weighted")
    assert emo.MIN_POPULATION == 4
    assert RunConfig(pop_size=emo.MIN_POPULATION).validate().pop_size == 4
    for bad in (emo.MIN_POPULATION - 1, 4.0, True):
        with pytest.raises(InputError, match=f">= {emo.MIN_POPULATION}"):
            RunConfig(pop_size=bad).validate()


def test_runs_on_tiny_instances_validate():
    for seed in range(3):
        instance = tiny_instance(seed, rows=5, cols=6, levels=5)
        result = solve(instance, RunConfig("nsga2", 8, 0.9, 1.0, None, "three"), 80, seed, exact_box=box_for(instance))
        # the budget is exact: a 5x6 grid has far more distinct paths than duplicate elimination could run out of
        assert result.evaluations == result.counters.evaluations == 80
        for path in result.paths:
            assert violations(instance, path) == []


# -- the command ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--pop", "2"], "population size"),
        (["--cr", "1.2"], "CR"),
        (["--algorithm", "moead"], "unknown algorithm"),
        (["--evaluations", "0"], "evaluations"),
        (["--seed", "-1"], "--seed must be between 0 and 2**32 - 1"),
        (["--seed", str(2**32)], "--seed must be between 0 and 2**32 - 1"),
    ],
)
def test_command_refuses_bad_parameters_in_one_line(tmp_path, capsys, argv, message):
    args = {
        "--instance": str(tmp_path / "none.mat"),
        "--algorithm": "nsga2",
        "--evaluations": "100",
        "--seed": "1",
        "--out": str(tmp_path / "out.json"),
    }
    for flag, value in zip(argv[::2], argv[1::2]):
        args[flag] = value
    code = main(["solve"] + [item for pair in args.items() for item in pair])
    err = capsys.readouterr().err.strip()
    assert code == 2 and message in err and "\n" not in err
    assert not (tmp_path / "out.json").exists()


def test_command_writes_the_same_file_for_the_same_seed(tmp_path):
    from flyover.instances.matfile import save

    instance = tiny_instance(11, rows=6, cols=7, levels=5)
    save(instance, tmp_path / "tiny.mat")
    outs = []
    for k, extra in enumerate([[], [], ["--mode", "weighted", "--algorithm", "nsga3", "--pop", "8"]]):
        out = tmp_path / f"front{k}.json"
        argv = [
            "solve",
            "--instance",
            str(tmp_path / "tiny.mat"),
            "--algorithm",
            "spea2",
            "--evaluations",
            "120",
            "--seed",
            "4",
            "--pop",
            "10",
            "--no-timing",
            "--quiet",
            "--out",
            str(out),
        ] + extra
        assert main(argv) == 0
        outs.append(out)
    assert outs[0].read_bytes() == outs[1].read_bytes()
    front = json.loads(outs[0].read_text())
    for key in (
        "instance",
        "objectives",
        "exact",
        "method",
        "seconds",
        "solutions",
        "algorithm",
        "config",
        "seed",
        "evaluations",
        "history",
        "checkpoints",
        "counters",
    ):
        assert key in front
    assert front["exact"] is False and front["seconds"] is None and front["evaluations"] == 120
    assert front["config"] == {"algorithm": "spea2", "pop_size": 10, "cr": 0.8, "mp": 1.0, "mu": None, "mode": "three"}
    weighted = json.loads(outs[2].read_text())
    assert weighted["config"]["mode"] == "weighted" and weighted["config"]["algorithm"] == "nsga3"
    assert front["reference"] is None
    # an earlier run's front as the reference (documented: any front of the three objectives): IGD+
    # appears in the history, the file says the reference was not exact, the box keeps the payoff nadir
    out = tmp_path / "with_reference.json"
    assert (
        main(
            [
                "solve",
                "--instance",
                str(tmp_path / "tiny.mat"),
                "--algorithm",
                "nsga2",
                "--evaluations",
                "40",
                "--seed",
                "1",
                "--pop",
                "8",
                "--reference",
                str(outs[0]),
                "--quiet",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    run = json.loads(out.read_text())
    assert all(h["igd_plus"] is not None for h in run["history"])
    assert run["reference"] == {"file": str(outs[0]), "exact": False}
    assert run["box"] == box_for(instance).to_json()


@pytest.fixture(scope="module")
def tiny_with_exact_front(tmp_path_factory):
    from flyover.instances.matfile import save
    from flyover.solvers.exact.pareto import pareto_front
    from flyover.solvers.objectives import OBJECTIVES

    folder = tmp_path_factory.mktemp("exact")
    instance = tiny_instance(11, rows=6, cols=7, levels=5)
    save(instance, folder / "tiny11.mat")  # loaded as "tiny11", the name in the front file
    front = pareto_front(instance, OBJECTIVES)
    assert front.exact
    (folder / "exact.json").write_text(json.dumps(front.to_json(instance)))
    return instance, folder, front.points()


def test_an_exact_reference_gives_the_box_its_nadir(tiny_with_exact_front):
    instance, folder, exact = tiny_with_exact_front
    out = folder / "run.json"
    assert (
        main(
            [
                "solve",
                "--instance",
                str(folder / "tiny11.mat"),
                "--algorithm",
                "nsga2",
                "--evaluations",
                "40",
                "--seed",
                "1",
                "--pop",
                "8",
                "--reference",
                str(folder / "exact.json"),
                "--quiet",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    run = json.loads(out.read_text())
    assert run["reference"] == {"file": str(folder / "exact.json"), "exact": True}
    assert run["box"]["nadir"] == exact.max(axis=0).tolist()
    assert run["box"]["ideal"] == box_for(instance).ideal.tolist()


@pytest.mark.parametrize(
    "change, message",
    [
        (dict(instance="TestCase1_1"), "is the front of 'TestCase1_1', not of"),
        (dict(objectives=["length", "risk"]), "not of length, energy, risk"),
        (dict(objectives=None), '"objectives" must be a list'),
        (dict(solutions=[{"length": 1.0, "risk": 2.0}]), "numeric length, energy and risk"),
        (dict(solutions=[]), "no solutions"),
        (dict(solutions=None), "not a front file"),
    ],
)
def test_bad_reference_files_are_refused_in_one_line(tiny_with_exact_front, capsys, change, message):
    instance, folder, _ = tiny_with_exact_front
    bad = folder / "bad.json"
    bad.write_text(json.dumps(dict(json.loads((folder / "exact.json").read_text()), **change)))
    _assert_refused(folder, bad, capsys, message)


def _assert_refused(folder, reference, capsys, message):
    """solve with ``reference`` exits 2 with one line naming the file and ``message``, writing nothing."""
    out = folder / "refused.json"
    code = main(
        [
            "solve",
            "--instance",
            str(folder / "tiny11.mat"),
            "--algorithm",
            "nsga2",
            "--evaluations",
            "40",
            "--seed",
            "1",
            "--pop",
            "8",
            "--reference",
            str(reference),
            "--quiet",
            "--out",
            str(out),
        ]
    )
    err = capsys.readouterr().err.strip()
    assert code == 2 and message in err and str(reference) in err and "\n" not in err
    assert not out.exists()


@pytest.mark.parametrize(
    "length, message",
    [
        (float("nan"), "solution 0 has length nan: objective values must be finite"),
        (float("inf"), "solution 0 has length inf: objective values must be finite"),
        ("half", "below the least length of any path of the instance"),
    ],
)
def test_reference_points_no_path_reaches_are_refused(tiny_with_exact_front, capsys, length, message):
    instance, folder, exact = tiny_with_exact_front
    front = json.loads((folder / "exact.json").read_text())
    front["solutions"][0]["length"] = exact[:, 0].min() / 2 if length == "half" else length
    bad = folder / "unreachable.json"
    bad.write_text(json.dumps(front))
    _assert_refused(folder, bad, capsys, message)


def test_a_reference_nested_too_deeply_is_refused(tiny_with_exact_front, capsys):
    _, folder, _ = tiny_with_exact_front
    bad = folder / "deep.json"
    bad.write_text("[" * 100_000 + "]" * 100_000)
    _assert_refused(folder, bad, capsys, "not a JSON file (nested too deeply)")


def _numpy_step_costs(objectives, c_from, c_to, k_from, k_to):
    """The step costs as whole-array numpy expressions (the evaluator's former form)."""
    const, rows = objectives.constants, objectives.instance.shape[0]
    d_row = c_to % rows - c_from % rows
    d_col = c_to // rows - c_from // rows
    horizontal_sq = const.cell_m**2 * (d_row * d_row + d_col * d_col)
    climb = objectives.altitude[k_to] - objectives.altitude[k_from]
    out = np.empty((len(climb), 3))
    out[:, 0] = np.sqrt(horizontal_sq + climb * climb)
    out[:, 1] = objectives.power[k_from, k_to] * out[:, 0] / const.speed_mps + const.mass_kg * const.g * np.maximum(
        climb, 0.0
    )
    out[:, 2] = objectives.risk_span(c_from, k_from, k_to)
    return out


def _numpy_evaluate_flat(objectives, cells, levels, offsets):
    n_paths = len(offsets) - 1
    is_step = np.ones(len(cells), dtype=bool)
    is_step[offsets[1:] - 1] = False
    start = np.flatnonzero(is_step)
    costs = _numpy_step_costs(objectives, cells[start], cells[start + 1], levels[start], levels[start + 1])
    owner = np.repeat(np.arange(n_paths), np.diff(offsets) - 1)
    return np.stack([np.bincount(owner, weights=costs[:, i], minlength=n_paths) for i in range(3)], axis=1)


@pytest.mark.parametrize("name", ["t1", "tiny"])
def test_the_step_kernel_gives_the_numpy_formulas_bits(name, t1):
    """The numba kernels compute each step in the numpy expressions' order and add each path's
    steps in order, as np.bincount did: every objective is the same float, bit for bit."""
    from flyover.solvers.emo.chromosome import MoveTable
    from flyover.solvers.emo.operators import random_chromosome
    from flyover.solvers.paths import flatten

    instance = t1 if name == "t1" else tiny_instance(5, rows=7, cols=6, levels=9)
    table, rng = MoveTable.build(instance), np.random.default_rng(0)
    paths = [random_chromosome(table, rng).path for _ in range(60)]
    objectives = Objectives(instance)
    flat = flatten(paths)
    assert np.array_equal(objectives.evaluate_flat(*flat), _numpy_evaluate_flat(objectives, *flat))
    assert np.array_equal(np.array([objectives.evaluate(p) for p in paths]), objectives.evaluate_flat(*flat))
    # any steps at all (not only moves of a path), every pair of levels
    n, levels = 5000, instance.n_levels
    steps = [rng.integers(0, instance.n_cells, n), rng.integers(0, instance.n_cells, n)]
    steps += [rng.integers(0, levels, n), rng.integers(0, levels, n)]
    assert np.array_equal(objectives.step_costs(*steps), _numpy_step_costs(objectives, *steps))
    assert objectives.step_costs(*[np.zeros(0, np.int64)] * 4).shape == (0, 3)
    assert objectives.evaluate_flat(*flatten([])).shape == (0, 3)


def test_runs_on_one_instance_share_its_tables_and_give_the_same_result(t1):
    """The objectives and move table are built once per instance object in a process; a run with
    them shared is the run with them built afresh."""
    import flyover.solvers.emo.problem as problem_module
    from flyover.solvers.emo.problem import PathProblem

    first, second = PathProblem(t1), PathProblem(t1)
    assert first.objectives is second.objectives and first.table is second.table
    other = tiny_instance(3, rows=5, cols=6, levels=5)
    assert PathProblem(other).table is not first.table and PathProblem(other).table.instance is other
    config = default_config("nsga2")
    shared = solve(t1, config, 300, 4)
    problem_module._TABLES.clear()
    fresh = solve(t1, config, 300, 4)
    assert np.array_equal(shared.F, fresh.F) and shared.history == fresh.history
