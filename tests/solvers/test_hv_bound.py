"""The HV upper bound from weighted-sum optima: vol(U) against a closed form and a Monte Carlo
estimate, and the exact front's HV inside [HV(supported points), vol(U)] and inside the interval
of a (1 + eps)-approximate front, on tiny random instances and TestCase1_1 (exact fronts known)."""

from __future__ import annotations

import numpy as np
import pytest

from flyover.reports.scoring import exact_box, hv_true_factor
from flyover.solvers.exact.dijkstra import reference_box
from flyover.solvers.exact.pareto import pareto_front
from flyover.solvers.exact.supported import supported_front
from flyover.solvers.indicators import REFERENCE_POINT, Box, hypervolume, hypervolume_upper_bound
from flyover.solvers.objectives import OBJECTIVES
from tests.conftest import tiny_instance, vectors

CUBE = REFERENCE_POINT**3
UNIT = Box([0.0, 0.0, 0.0], [1.0, 1.0, 1.0])  # normalised = objective units


def test_one_plane_cuts_the_corner_simplex_off_the_cube():
    # y1 + y2 + y3 >= t, t <= 1.1: the cube without the simplex t^3 / 6 at the origin
    for t in (0.3, 0.9, 1.1):
        assert hypervolume_upper_bound([[1.0, 1.0, 1.0, t]], UNIT) == pytest.approx(CUBE - t**3 / 6, rel=1e-12)
    # scaling w and c alike is the same half-space
    assert hypervolume_upper_bound([[2.0, 2.0, 2.0, 1.8]], UNIT) == pytest.approx(CUBE - 0.9**3 / 6, rel=1e-12)


def test_cuts_in_objective_units_match_a_monte_carlo_volume():
    box = Box([10.0, 100.0, 1.0], [20.0, 300.0, 3.0])
    rows = [[0.05, 0.001, 0.1, 1.0], [0.02, 0.004, 0.3, 1.5], [0.1, 0.0, 0.0, 1.4]]  # w in objective units
    y = np.random.default_rng(0).uniform(0.0, REFERENCE_POINT, (400_000, 3))
    x = box.ideal + y * box.scale
    inside = np.all(x @ np.array(rows)[:, :3].T >= np.array(rows)[:, 3], axis=1)
    estimate = CUBE * inside.mean()
    assert 0.2 * CUBE < estimate < 0.9 * CUBE  # the cuts matter
    assert hypervolume_upper_bound(rows, box) == pytest.approx(estimate, abs=5e-3)


def test_an_empty_or_flat_polytope_has_no_volume_and_no_cut_leaves_the_cube():
    assert hypervolume_upper_bound([[1.0, 1.0, 1.0, 3.4]], UNIT) == 0.0  # beyond the far corner (3.3)
    assert hypervolume_upper_bound([[1.0, 1.0, 1.0, 3.3]], UNIT) == 0.0  # only the corner itself
    assert hypervolume_upper_bound([[0.0, 0.0, 0.0, 1.0]], UNIT) == 0.0  # 0 >= 1
    assert hypervolume_upper_bound(np.zeros((0, 4)), UNIT) == pytest.approx(CUBE, rel=1e-12)


def bounds(instance, exact_F, n_weights=10, eps=0.2):
    """(HV of the exact front, of the supported points, vol(U), of the (1 + eps)-approximate front,
    its rho) in the study's box for a non-exact reference (ideal to the payoff-table nadir)."""
    supported = supported_front(instance, OBJECTIVES, n_weights)
    optima = supported.stats["weighted_optima"]
    approx = pareto_front(instance, OBJECTIVES, eps=eps)
    assert approx.eps == eps
    ideal, payoff_nadir = reference_box(instance)
    box = exact_box(ideal, payoff_nadir, approx.points(), exact=False)
    return {
        "P": hypervolume(exact_F, box),
        "S": hypervolume(supported.points(), box),
        "U": hypervolume_upper_bound(optima, box),
        "rho_S": hv_true_factor(supported.points(), None, box, optima),
        "A": hypervolume(approx.points(), box),
        "rho_A": hv_true_factor(approx.points(), eps, box, optima),
        "rho_A_eps": hv_true_factor(approx.points(), eps, box),
        "optima": optima,
        "box": box,
    }


def assert_inside(b):
    tol = 1 + 1e-9
    assert b["S"] <= b["P"] * tol and b["P"] <= b["U"] * tol
    assert b["rho_S"] == pytest.approx(b["S"] / b["U"], rel=1e-12)
    assert b["A"] <= b["P"] * tol and b["P"] <= b["A"] / b["rho_A"] * tol
    assert b["rho_A"] >= b["rho_A_eps"]  # the tighter of the two upper bounds


@pytest.mark.parametrize("seed", [1, 2, 3, 5, 8])
def test_the_exact_front_hv_lies_within_the_bounds_on_tiny_instances(seed):
    instance = tiny_instance(seed, 5, 5, levels=4)
    exact = pareto_front(instance, OBJECTIVES)
    assert exact.exact
    P = exact.points()
    b = bounds(instance, P)
    assert_inside(b)
    # each recorded c is the weighted sum's minimum over the exact front (which holds it), shrunk a little
    for *w, c in b["optima"]:
        best = float((P @ np.array(w)).min())
        assert best * (1 - 1e-8) <= c <= best


def test_the_exact_front_hv_lies_within_the_bounds_on_testcase1_1(t1):
    P = np.array(vectors("TestCase1_1")["fronts"]["length_energy_risk"], dtype=float)
    b = bounds(t1, P)
    assert_inside(b)
    # measured (docs/exact.md): the bound is tight to a few per cent and tighter than the eps one
    assert b["S"] / b["P"] == pytest.approx(0.8818, abs=1e-3) and b["U"] / b["P"] == pytest.approx(1.0399, abs=1e-3)
    assert b["rho_A_eps"] == pytest.approx(0.5547, abs=1e-3) and b["rho_A"] == pytest.approx(0.7356, abs=1e-3)


def test_a_planted_bug_in_the_optima_breaks_the_check(t1):
    """c a little above the true minimum (5 % of the optimum's value) cuts into the region the exact
    front dominates: vol(U) falls below HV(P), so the check above would fail."""
    P = np.array(vectors("TestCase1_1")["fronts"]["length_energy_risk"], dtype=float)
    optima = supported_front(t1, OBJECTIVES, 10).stats["weighted_optima"]
    box = Box(*reference_box(t1))
    too_large = [[*w, c * 1.05] for *w, c in optima]
    assert hypervolume_upper_bound(optima, box) >= hypervolume(P, box)
    assert hypervolume_upper_bound(too_large, box) < hypervolume(P, box)
