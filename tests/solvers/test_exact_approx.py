"""The (1+ε)-approximate fronts and the anytime output of cut-off searches, against brute force
on tiny instances and against the exact BOA* / NAMOA*dr fronts on TestCase1_1."""

from __future__ import annotations

import json

import numpy as np
import pytest

from flyover.solvers.exact.front import Front, nondominated_tolerant, read_front
from flyover.solvers.exact.pareto import pareto_front
from flyover.solvers.indicators import Box, hypervolume
from flyover.solvers.objectives import OBJECTIVES
from tests.conftest import tiny_instance
from tests.solvers.test_exact import PAIRS, TINY, TRIPLE, brute_force_points, check_solutions, run_cli

SLACK = 1e-9  # relative: sums of the same steps in another order differ in the last bits


def on_front(points: np.ndarray, exact: np.ndarray) -> np.ndarray:
    """For each point, whether it equals (to SLACK) a point of ``exact``."""
    return np.array([np.any(np.all(np.abs(exact - p) <= SLACK * np.abs(p), axis=1)) for p in points], dtype=bool)


def covered(exact: np.ndarray, approx: np.ndarray, eps: float) -> np.ndarray:
    """For each exact point z, whether a point a of ``approx`` has a <= (1 + eps) z."""
    return np.array([np.any(np.all(approx <= (1 + eps) * z * (1 + SLACK), axis=1)) for z in exact], dtype=bool)


def assert_eps_front(front: Front, exact: np.ndarray, eps: float):
    """The guarantee and the HV sandwich (the points are feasible paths: check_solutions)."""
    assert not front.exact and front.eps == eps and front.method == "approx"
    assert not front.stats["points_pareto_optimal"] and front.stats["search"] == "namoa*dr-apex"
    found = front.points()
    assert np.all(covered(exact, found, eps)), "a Pareto-optimal point is not (1+eps)-dominated"
    if len(exact) > 1:
        three = [np.column_stack([F, np.zeros(len(F))]) if F.shape[1] == 2 else F for F in (exact, found)]
        box = Box(three[0].min(axis=0), np.maximum(three[0].max(axis=0), three[0].min(axis=0) + 1))
        assert hypervolume(three[1], box) <= hypervolume(three[0], box) * (1 + SLACK)
        assert hypervolume(three[0], box) <= hypervolume(three[1] / (1 + eps), box) * (1 + SLACK)


def exact_points(instance, objs) -> np.ndarray:
    points = brute_force_points(instance)[:, [OBJECTIVES.index(o) for o in objs]]
    return points[nondominated_tolerant(points)]


@pytest.mark.parametrize("seed,rows,cols", TINY)
def test_eps_fronts_keep_the_guarantee_against_brute_force(seed, rows, cols):
    instance = tiny_instance(seed, rows, cols, levels=3, obstacle_share=0.5)
    for objs in PAIRS + [TRIPLE]:
        exact = exact_points(instance, objs)
        for eps in (0.01, 0.1, 0.5):
            front = pareto_front(instance, objs, eps=eps)
            check_solutions(instance, front)
            assert_eps_front(front, exact, eps)


@pytest.fixture(scope="module")
def t1_fronts():
    from flyover.instances import load
    from tests.conftest import public_file

    instance = load(public_file("TestCase1_1"))
    return instance, {objs: pareto_front(instance, objs) for objs in (("length", "risk"), ("energy", "risk"), TRIPLE)}


@pytest.mark.parametrize("objs", [("length", "risk"), ("energy", "risk"), TRIPLE])
def test_eps_fronts_keep_the_guarantee_on_t1(t1_fronts, objs):
    instance, fronts = t1_fronts
    exact = fronts[objs].points()
    popped = []
    for eps in (0.002, 0.02, 0.1):
        front = pareto_front(instance, objs, eps=eps)
        check_solutions(instance, front)
        assert_eps_front(front, exact, eps)
        assert len(front.solutions) < len(exact)
        popped.append(front.stats["labels_popped"])
    assert popped == sorted(popped, reverse=True) and popped[0] < fronts[objs].stats["labels_popped"]


@pytest.mark.parametrize("objs,method", [(("length", "risk"), "boa*"), (("length", "risk"), "boba*"), (TRIPLE, "auto")])
@pytest.mark.parametrize("budget", [500, 5_000, 30_000])
def test_a_cut_off_search_returns_proved_points_and_a_true_open_bound(t1_fronts, objs, method, budget):
    instance, fronts = t1_fronts
    exact = fronts[objs].points()
    partial = pareto_front(instance, objs, max_labels=budget, method=method)
    assert not partial.exact and partial.eps is None and partial.stats["points_pareto_optimal"]
    found = partial.points()
    assert np.all(on_front(found, exact)), "a point of a cut-off search is not on the exact front"
    bound = np.array(partial.stats["open_bound"]["least_f"])
    missing = exact[~on_front(exact, found)]
    assert len(missing) > 0
    assert np.all(missing >= bound * (1 - SLACK)), "a missing point lies below the open bound"
    # the front is complete below the bound in the first objective, and the bound is not trivial
    if method != "boba*":  # (the backward search finds points from the other end)
        assert np.all(found[:, 0] <= bound[0] * (1 + SLACK))
    assert partial.stats["labels_popped"] <= budget
    assert np.any(exact[:, 0] >= bound[0]) and bound[0] > exact[:, 0].min()


def test_a_cut_off_eps_search_has_no_eps_guarantee():
    instance = tiny_instance(3, 4, 4, levels=4)
    front = pareto_front(instance, TRIPLE, max_labels=3, eps=0.1)
    assert not front.exact and front.eps is None and "open_bound" in front.stats


def test_eps_must_be_finite_and_not_negative():
    from flyover.core.errors import InputError

    for eps in (-0.1, float("nan"), float("inf")):
        with pytest.raises(InputError, match="eps"):
            pareto_front(tiny_instance(1, 3, 3), ("length", "risk"), eps=eps)


# -- the command ------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def tiny_file(tmp_path_factory):
    from flyover.instances.matfile import save

    path = tmp_path_factory.mktemp("approx") / "tiny.mat"
    save(tiny_instance(2, 4, 4, levels=4), path)
    return path


def test_cli_approx_writes_the_guarantee(tiny_file, tmp_path):
    out = tmp_path / "approx.json"
    assert (
        run_cli(
            "exact",
            "--instance",
            str(tiny_file),
            "--objectives",
            "length,energy,risk",
            "--method",
            "approx",
            "--eps",
            "0.05",
            "--out",
            str(out),
            "--quiet",
        )
        == 0
    )
    obj = json.loads(out.read_text())
    assert obj["exact"] is False and obj["eps"] == 0.05 and obj["method"] == "approx"
    read = read_front(out)
    assert not read.exact and read.eps == 0.05
    exact_out = tmp_path / "exact.json"
    assert (
        run_cli(
            "exact",
            "--instance",
            str(tiny_file),
            "--objectives",
            "length,energy,risk",
            "--out",
            str(exact_out),
            "--quiet",
        )
        == 0
    )
    exact = read_front(exact_out)
    assert exact.exact and exact.eps is None
    assert np.all(covered(exact.points, read.points, 0.05))


@pytest.mark.parametrize(
    "argv,message",
    [
        (["--method", "front", "--eps", "0.1"], "--eps applies to --method approx only"),
        (["--method", "approx", "--eps", "0"], "--eps must be a finite positive number"),
        (["--method", "approx", "--eps", "nan"], "--eps must be a finite positive number"),
    ],
)
def test_cli_refuses_a_bad_eps(tiny_file, tmp_path, capsys, argv, message):
    out = tmp_path / "never.json"
    assert run_cli("exact", "--instance", str(tiny_file), *argv, "--out", str(out)) == 2
    assert message in capsys.readouterr().err and not out.exists()


def test_read_front_refuses_a_bad_eps(tmp_path):
    from flyover.core.errors import InputError

    file = tmp_path / "f.json"
    file.write_text(json.dumps({"instance": "x", "exact": False, "eps": -1, "solutions": []}))
    with pytest.raises(InputError, match='"eps" must be a positive number'):
        read_front(file)


def test_cli_says_where_a_cut_off_front_is_complete(tiny_file, tmp_path, capsys):
    out = tmp_path / "cut.json"
    assert run_cli("exact", "--instance", str(tiny_file), "--max-labels", "5", "--out", str(out), "--quiet") == 0
    obj = json.loads(out.read_text())
    bound = obj["stats"]["open_bound"]["least_f"][0]
    assert obj["exact"] is False and f"nothing missing below length = {bound:.6g}" in capsys.readouterr().err


@pytest.mark.parametrize("eps", [0.01, 0.1])
def test_the_lower_bound_set_never_overflows_its_array(monkeypatch, eps):
    """A pop records one row for the popped pair, one per label the goal test drops among the
    node's next open labels, and one per child the goal test drops: the drops after the pop once
    took the room the pre-pop check keeps for the children, and the children's rows were written
    past the array (a heap corruption that aborted the T5-1 search after 26 min). With the array
    at its least (the kernel's pre-pop room: a growth every few pops), the search ends (with a
    1-row start the growth used to loop forever), ``SearchState.check_lower`` sees no overflow,
    and the front and the lower-bound set are those of a roomy array. (This tiny instance does
    not reach the drops-then-children case itself; that one was shown on T5-1 under
    NUMBA_BOUNDSCHECK=1: an IndexError after 312 s of CPU before the fix, none past it after.)"""
    from flyover.solvers.exact import search_state
    from flyover.solvers.exact.pareto import pareto_front
    from flyover.solvers.objectives import OBJECTIVES
    from tests.conftest import tiny_instance

    instance = tiny_instance(7, rows=9, cols=9, levels=6)
    roomy = pareto_front(instance, OBJECTIVES, eps=eps)
    monkeypatch.setattr(search_state, "LOWER_ROWS", 1)
    tight = pareto_front(instance, OBJECTIVES, eps=eps)  # SearchState.check_lower raises on an overflow
    assert np.array_equal(tight.points(), roomy.points())
    assert np.array_equal(tight.lower, roomy.lower)
