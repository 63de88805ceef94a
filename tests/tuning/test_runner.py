"""The target runner: indicators of a real NSGA-II run, recomputed independently with moocore;
the fixed reference without an exact front; the seen-front union (a report); SMAC3's costs."""

from __future__ import annotations

import json
import multiprocessing

import moocore
import numpy as np
import pytest

from flyover.core.errors import InputError
from flyover.core.io import write_json
from flyover.instances.generator import generate
from flyover.instances.matfile import save
from flyover.solvers.exact.dijkstra import reference_box
from flyover.solvers.exact.front import read_front
from flyover.solvers.exact.pareto import pareto_front
from flyover.solvers.objectives import OBJECTIVES
from flyover.tuning.reference import SeenFronts, supported_points, write_points
from flyover.tuning.runner import CRASH_COST, costs, instance_key, scored_run, split_key, target

CONFIG = {"algorithm": "nsga2", "pop_size": 20, "cr": 0.9, "mp": 1.0, "mu": None, "mode": "three"}


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    folder = tmp_path_factory.mktemp("runner")
    instance = generate(10, 1, seed=5, levels=6)
    path = save(instance, folder / f"{instance.name}.mat")
    front = pareto_front(instance, OBJECTIVES)
    assert front.exact
    front_file = write_json(folder / "tiny.front.json", front.to_json(instance))
    return instance, str(path), str(front_file), front.points(), folder


def _normalised(F, ideal, nadir):
    span = np.where(nadir - ideal > 0, nadir - ideal, 1.0)
    return (np.asarray(F) - ideal) / span


def test_indicators_against_the_exact_front(tiny):
    instance, path, front_file, exact, _ = tiny
    indicators, result = scored_run(CONFIG, path, 2**31, evaluations=400, exact_front=front_file)
    ideal, _ = reference_box(instance)
    nadir = exact.max(axis=0)  # exact box: the exact front's nadir
    F = np.unique(result.F, axis=0)
    F = F[moocore.is_nondominated(F)]
    ref = np.full(3, 1.1)
    hv = moocore.hypervolume(_normalised(F, ideal, nadir), ref=ref)
    hv_exact = moocore.hypervolume(_normalised(exact, ideal, nadir), ref=ref)
    assert indicators["hv"] == pytest.approx(hv, abs=1e-12)
    assert indicators["hv_ratio"] == pytest.approx(hv / hv_exact, abs=1e-12)
    assert 0.0 <= indicators["hv_ratio"] <= 1.0 + 1e-12
    assert indicators["igd_plus"] == pytest.approx(
        moocore.igd_plus(_normalised(F, ideal, nadir), _normalised(exact, ideal, nadir)), abs=1e-12
    )
    assert indicators["count"] == len(F) and indicators["reference"] == "exact"
    again = target(CONFIG, path, 2**31, evaluations=400, exact_front=front_file)  # what the tuner calls
    assert {k: v for k, v in again.items() if k != "seconds"} == {k: v for k, v in indicators.items() if k != "seconds"}


def test_fixed_reference_without_exact_front_and_the_union_as_report(tiny, tmp_path):
    instance, path, _, _, _ = tiny
    start = supported_points(instance)
    reference = str(write_points(tmp_path / "ref.json", instance.name, start))
    seen = str(tmp_path / "seen")
    SeenFronts(seen).merge(instance.name, start)
    first, run1 = scored_run(CONFIG, path, 2**31, evaluations=300, reference=reference, seen_fronts=seen)
    second, run2 = scored_run(
        dict(CONFIG, pop_size=30), path, 2**31 + 1, evaluations=300, reference=reference, seen_fronts=seen
    )
    everything = np.vstack([start, run1.F, run2.F])
    expected = np.unique(everything, axis=0)
    expected = expected[moocore.is_nondominated(expected)]
    union = SeenFronts(seen).points(instance.name)
    assert np.array_equal(np.unique(union, axis=0), expected)  # the report holds every run's points
    assert first["reference"] == second["reference"] == "fixed"
    ideal, payoff_nadir = reference_box(instance)
    fixed = np.unique(start, axis=0)
    fixed = fixed[moocore.is_nondominated(fixed)]
    F2 = np.unique(run2.F, axis=0)
    F2 = F2[moocore.is_nondominated(F2)]
    assert second["igd_plus"] == pytest.approx(
        moocore.igd_plus(_normalised(F2, ideal, payoff_nadir), _normalised(fixed, ideal, payoff_nadir)), abs=1e-12
    )
    assert second["hv_ratio"] == pytest.approx(second["hv"] / 1.1**3)


def test_costs_do_not_depend_on_which_runs_finished_before(tiny, tmp_path):
    instance, path, _, _, _ = tiny
    reference = str(write_points(tmp_path / "ref.json", instance.name, supported_points(instance)))
    seen = str(tmp_path / "seen")
    objectives = ("hv", "igd+", "count")
    before = costs(target(CONFIG, path, 2**31, evaluations=300, reference=reference, seen_fronts=seen), objectives)
    for seed, pop in ((2**31 + 1, 30), (2**31 + 2, 40)):  # other runs grow the seen-front union
        target(dict(CONFIG, pop_size=pop), path, seed, evaluations=300, reference=reference, seen_fronts=seen)
    after = costs(target(CONFIG, path, 2**31, evaluations=300, reference=reference, seen_fronts=seen), objectives)
    assert len(SeenFronts(seen).points(instance.name)) > 0
    assert after == before


def test_the_exact_front_reaches_the_solver_history(tiny):
    _, path, front_file, _, _ = tiny
    _, result = scored_run(CONFIG, path, 2**31, evaluations=400, exact_front=front_file)
    history = result.to_json(tiny[0])["history"]
    assert history and all(h["igd_plus"] is not None for h in history)


def test_evaluation_without_any_reference_leaves_igd_plus_out(tiny):
    _, path, _, _, _ = tiny
    indicators, _ = scored_run(CONFIG, path, 2**31, evaluations=300)
    assert indicators["igd_plus"] is None and indicators["reference"] == "none"
    with pytest.raises(InputError, match="no fixed reference"):
        costs(indicators, ("hv", "igd+", "count"))
    assert costs(indicators, ("hv",)) == {"1-hv": pytest.approx(1 - indicators["hv_ratio"])}


def test_setup_cache_reads_a_rewritten_file_again(tmp_path):
    import os

    from flyover.tuning.runner import instance_setup

    first, second = generate(10, 1, seed=5, levels=6), generate(10, 1, seed=6, levels=6)
    path = save(first, tmp_path / "x.mat")
    assert np.array_equal(instance_setup(str(path)).instance.risk, first.risk)
    save(second, tmp_path / "x.mat")
    os.utime(path, ns=(0, os.stat(path).st_mtime_ns + 10**9))  # a later write, even on a coarse clock
    assert np.array_equal(instance_setup(str(path)).instance.risk, second.risk)


def test_supported_points_are_not_dominated_by_the_exact_front(tiny):
    instance, _, _, exact, _ = tiny
    points = supported_points(instance)
    for p in points:  # each supported point is Pareto-optimal: no exact point strictly dominates it
        assert not np.any(np.all(exact <= p + 1e-9, axis=1) & np.any(exact < p - 1e-9, axis=1))


def _merge(args):
    folder, name, seed = args
    rng = np.random.default_rng(seed)
    F = rng.random((40, 3))
    for row in F:
        SeenFronts(folder).merge(name, row[None, :])
    return F


def test_parallel_merges_lose_no_point(tmp_path):
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        parts = pool.map(_merge, [(str(tmp_path), "x", s) for s in range(2)])
    everything = np.vstack(parts)
    expected = everything[moocore.is_nondominated(everything)]
    union = SeenFronts(tmp_path).points("x")
    assert np.array_equal(np.unique(union, axis=0), np.unique(expected, axis=0))


def test_costs_and_keys():
    indicators = {"hv": 0.5, "hv_ratio": 0.8, "igd_plus": 3.0, "count": 7}
    assert costs(indicators, ("hv", "igd+", "count")) == {"1-hv": pytest.approx(0.2), "igd+": 0.75, "-count": -7.0}
    assert costs(indicators, ("hv",)) == {"1-hv": pytest.approx(0.2)}
    worst = {"hv": 0.0, "hv_ratio": 0.0, "igd_plus": float("inf"), "count": 0}
    assert costs(worst, ("hv", "igd+", "count")) == CRASH_COST
    assert split_key(instance_key("/a/b::c/TestCase1_1.mat", 2**31 + 3)) == ("/a/b::c/TestCase1_1.mat", 2**31 + 3)


def test_bad_inputs(tiny, tmp_path):
    _, path, front_file, _, _ = tiny
    with pytest.raises(InputError, match="fixed reference-points file"):
        target(CONFIG, path, 2**31, evaluations=300)
    with pytest.raises(InputError, match="population size"):
        target(dict(CONFIG, pop_size=2), path, 2**31, evaluations=300, exact_front=front_file)
    with pytest.raises(InputError, match="not a run configuration"):
        target(dict(CONFIG, population=50), path, 2**31, evaluations=300, exact_front=front_file)
    not_exact = json.loads(open(front_file).read()) | {"exact": False}
    other = write_json(tmp_path / "not-exact.json", not_exact)
    with pytest.raises(InputError, match="not an exact"):
        target(CONFIG, path, 2**31, evaluations=300, exact_front=str(other))
    assert read_front(other).exact is False


@pytest.mark.parametrize("mode", ["three", "weighted"])
def test_a_known_box_is_used_as_is_and_gives_the_same_run(tiny, tmp_path, monkeypatch, mode):
    """A run given its instance's (ideal, payoff nadir) computes no single-objective optimum and
    returns the same front and indicators as one that computes them itself."""
    import flyover.solvers.exact.dijkstra as dijkstra

    instance, _, front_file, _, _ = tiny
    (tmp_path / "a").mkdir(), (tmp_path / "b").mkdir()
    path = str(save(instance, tmp_path / "a" / f"{instance.name}.mat"))  # files no process has set up yet
    config = dict(CONFIG, mode=mode)
    computed, computed_run = scored_run(config, path, 3, evaluations=200, exact_front=front_file)
    ideal, payoff_nadir = reference_box(instance)
    copy = str(save(instance, tmp_path / "b" / f"{instance.name}.mat"))
    monkeypatch.setattr(dijkstra, "reference_box", lambda _: pytest.fail("the box was computed again"))
    given, given_run = scored_run(
        config, copy, 3, evaluations=200, exact_front=front_file, known_payoff=(ideal.tolist(), payoff_nadir.tolist())
    )
    assert {k: v for k, v in given.items() if k != "seconds"} == {k: v for k, v in computed.items() if k != "seconds"}
    assert np.array_equal(given_run.F, computed_run.F)
    assert given_run.box.ideal.tolist() == computed_run.box.ideal.tolist()
