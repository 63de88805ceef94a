"""The HV sandwich of a (1 + eps)-approximate front: the apex search's lower-bound set (every
Pareto-optimal point no less than one of its rows), the grid bound of its intersection with the
weighted-sum polytope, and HV(front ∪ feasible points) <= HV(exact) <= the least upper bound,
against brute force on tiny instances and the exact NAMOA*dr front of TestCase1_1."""

from __future__ import annotations

import numpy as np
import pytest

from flyover.reports.scoring import hv_true_factor
from flyover.solvers.exact.dijkstra import reference_box
from flyover.solvers.exact.front import Front, read_front, with_points
from flyover.solvers.exact.pareto import pareto_front
from flyover.solvers.exact.supported import supported_front
from flyover.solvers.indicators import (
    REFERENCE_POINT,
    Box,
    hypervolume,
    hypervolume_bounds,
    hypervolume_grid_bound,
    hypervolume_upper_bound,
)
from flyover.solvers.objectives import OBJECTIVES
from tests.conftest import tiny_instance
from tests.solvers.test_exact import TINY, TRIPLE, check_solutions
from tests.solvers.test_exact_approx import covered, exact_points

SLACK = 1e-9
UNIT = Box([0.0, 0.0, 0.0], [1.0, 1.0, 1.0])


def below_each(exact: np.ndarray, lower: np.ndarray) -> np.ndarray:
    """For each exact point z, whether a row l of ``lower`` has l <= z (to SLACK)."""
    return np.array([np.any(np.all(lower <= z * (1 + SLACK), axis=1)) for z in exact], dtype=bool)


def box_of(instance) -> Box:
    return Box(*reference_box(instance))


def sandwich(instance, exact: np.ndarray, eps: float, n_weights: int = 6) -> dict:
    approx = pareto_front(instance, TRIPLE, eps=eps)
    sweep = supported_front(instance, OBJECTIVES, n_weights)
    box = box_of(instance)
    lower, upper = hypervolume_bounds(
        approx.points(), box, eps, approx.lower, sweep.stats["weighted_optima"], feasible=[sweep.points()]
    )
    return {"approx": approx, "box": box, "lower": lower, "upper": upper, "P": hypervolume(exact, box)}


@pytest.mark.parametrize("seed,rows,cols", TINY)
def test_lower_set_is_below_every_pareto_optimal_point(seed, rows, cols):
    instance = tiny_instance(seed, rows, cols, levels=3, obstacle_share=0.5)
    exact = exact_points(instance, TRIPLE)
    for eps in (0.01, 0.1, 0.5):
        s = sandwich(instance, exact, eps)
        approx = s["approx"]
        check_solutions(instance, approx)
        assert approx.lower is not None and len(approx.lower) > 0
        assert np.all(below_each(exact, approx.lower)), "a Pareto-optimal point lies below no row"
        assert np.all(covered(exact, approx.points(), eps))
        assert s["lower"] <= s["P"] * (1 + SLACK) and s["P"] <= s["upper"] * (1 + SLACK)


@pytest.mark.parametrize("seed,rows,cols", TINY[:2])
def test_a_lower_set_raised_by_the_slack_it_was_allowed_is_caught(seed, rows, cols):
    """The planted bug: rows recorded as (1 + eps) f (the goal test's scaled f) instead of f. On
    these instances the check above then fails, so it would catch such a kernel."""
    instance = tiny_instance(seed, rows, cols, levels=3, obstacle_share=0.5)
    exact = exact_points(instance, TRIPLE)
    approx = pareto_front(instance, TRIPLE, eps=0.5)
    assert not np.all(below_each(exact, approx.lower * 1.5))


@pytest.fixture(scope="module")
def t1():
    from flyover.instances import load
    from tests.conftest import public_file

    instance = load(public_file("TestCase1_1"))
    exact = pareto_front(instance, TRIPLE)
    assert exact.exact
    return instance, exact.points()


@pytest.mark.parametrize("eps", [0.005, 0.05])
def test_sandwich_on_t1(t1, eps):
    instance, exact = t1
    s = sandwich(instance, exact, eps, n_weights=10)
    approx, box = s["approx"], s["box"]
    assert np.all(below_each(exact, approx.lower))
    assert s["lower"] <= s["P"] * (1 + SLACK) <= s["upper"] * (1 + 2 * SLACK)
    # the search's own bound is no looser than the worst case its eps allows
    assert hypervolume(approx.lower, box) <= hypervolume(approx.points() / (1 + eps), box) * (1 + 1e-6)
    rho = hv_true_factor(approx.points(), eps, box, None, approx.lower)
    assert hv_true_factor(approx.points(), eps, box) <= rho <= hypervolume(approx.points(), box) / s["P"] * (1 + SLACK)


def test_the_lower_set_goes_through_the_front_file(t1, tmp_path):
    import json

    instance, _ = t1
    approx = pareto_front(instance, TRIPLE, eps=0.05)
    sweep = supported_front(instance, OBJECTIVES, 3)
    merged = with_points(approx, sweep)
    assert merged.eps == 0.05 and merged.lower is approx.lower and not merged.exact
    assert len(merged.solutions) >= len(approx.solutions)
    assert hypervolume(merged.points(), box_of(instance)) >= hypervolume(approx.points(), box_of(instance))
    file = tmp_path / "front.json"
    file.write_text(json.dumps(merged.to_json(instance)))
    back = read_front(file)
    assert np.array_equal(back.lower, approx.lower) and back.eps == 0.05
    assert np.array_equal(Front.from_json(json.loads(file.read_text()), instance).lower, approx.lower)
    exact = pareto_front(instance, TRIPLE)
    assert exact.lower is None and with_points(exact, sweep) is exact


# -- the grid bound of D(L) ∩ U ---------------------------------------------------------------------


def test_grid_bound_is_above_the_volumes_it_intersects_and_close_to_them():
    rng = np.random.default_rng(3)
    L = rng.uniform(0.0, 1.0, (300, 3))
    L = L[np.abs(L.sum(axis=1) - 1.2) < 0.4]
    exact = hypervolume(L, UNIT)
    grid = hypervolume_grid_bound(L, None, UNIT, cells=512)
    assert exact <= grid <= exact * 1.01
    rows = [[1.0, 1.0, 1.0, 1.1], [1.0, 0.2, 0.5, 0.44]]
    polytope = hypervolume_upper_bound(rows, UNIT)
    both = hypervolume_grid_bound(L, rows, UNIT, cells=512)
    assert both <= min(grid, polytope * 1.01)
    assert both < 0.98 * min(exact, polytope)  # each cuts the other here
    # a Monte Carlo volume of the intersection lies below the bound
    y = rng.uniform(0.0, REFERENCE_POINT, (300_000, 3))
    in_d = np.zeros(len(y), dtype=bool)
    for chunk in range(0, len(y), 20_000):
        part = y[chunk : chunk + 20_000]
        in_d[chunk : chunk + 20_000] = np.any(np.all(part[:, None, :] >= L[None], axis=2), axis=1)
    in_u = np.all(y @ np.array(rows)[:, :3].T >= np.array(rows)[:, 3], axis=1)
    estimate = REFERENCE_POINT**3 * np.mean(in_d & in_u)
    assert estimate <= both * 1.01 and both <= estimate * 1.03


def test_grid_bound_of_one_box_and_one_plane_matches_closed_forms():
    # D({(0.1, 0.1, 0.1)}) up to 1.1 is a cube of side 1; y1 + y2 + y3 >= 0.6 cuts the simplex
    # 0.6^3 / 6 off the box; the grid adds at most about one column's width on each face
    one = [[0.1, 0.1, 0.1]]
    assert hypervolume_grid_bound(one, None, UNIT, cells=1100) == pytest.approx(1.0, rel=3e-3)
    assert hypervolume_grid_bound(one, None, UNIT, cells=1100) >= 1.0
    assert hypervolume_grid_bound(None, [[1.0, 1.0, 1.0, 0.6]], UNIT, cells=1100) == pytest.approx(
        REFERENCE_POINT**3 - 0.6**3 / 6, rel=5e-3
    )
    assert hypervolume_grid_bound(one, [[1.0, 1.0, 1.0, 3.4]], UNIT) == 0.0
