"""Indicators: moocore's HV checked against pymoo's HV, IGD+ by its definition, the box."""

from __future__ import annotations

import numpy as np
import pytest
from pymoo.indicators.hv import HV
from pymoo.indicators.igd_plus import IGDPlus

from flyover.solvers.indicators import (
    REFERENCE_POINT,
    Box,
    as_points,
    box_for,
    combined_space,
    hypervolume,
    hypervolume_normalised,
    igd_plus,
    igd_plus_normalised,
    nondominated,
)
from tests.conftest import vectors


@pytest.fixture
def box():
    return Box([10.0, 100.0, 1.0], [20.0, 300.0, 3.0])


def test_normalise_maps_ideal_to_zero_and_nadir_to_one(box):
    assert np.allclose(
        box.normalise([[10.0, 100.0, 1.0], [20.0, 300.0, 3.0], [15.0, 150.0, 2.5]]),
        [[0, 0, 0], [1, 1, 1], [0.5, 0.25, 0.75]],
    )
    flat = Box([1.0, 2.0, 3.0], [1.0, 5.0, 3.0])  # a zero range does not divide by zero
    assert np.allclose(flat.normalise([[2.0, 5.0, 4.0]]), [[1.0, 1.0, 1.0]])


def test_as_points_accepts_n_by_d_or_empty_only():
    assert as_points([[1, 2, 3], [4, 5, 6]], 3).shape == (2, 3)
    assert as_points([], 3).shape == (0, 3) and as_points(np.zeros((0, 3)), 3).shape == (0, 3)
    for wrong in (np.zeros((3, 2)), np.zeros(6), np.zeros((2, 3, 1)), [1.0, 2.0, 3.0], 5.0):
        with pytest.raises(ValueError, match="shape"):
            as_points(wrong, 3)


def test_every_entry_point_refuses_the_wrong_number_of_columns(box):
    pair = np.array([[0.1, 0.2], [0.3, 0.4], [0.5, 0.6]])  # (3, 2): would reshape into two 3-D points
    calls = [
        lambda: box.normalise(pair),
        lambda: hypervolume(pair, box),
        lambda: igd_plus(pair, pair, box),
        lambda: igd_plus(np.zeros((2, 3)), pair, box),
        lambda: combined_space(pair),
        lambda: hypervolume_normalised(pair.ravel()),
        lambda: igd_plus_normalised(pair, np.zeros((2, 3))),
        lambda: nondominated(pair.ravel()),
    ]
    for call in calls:
        with pytest.raises(ValueError, match="shape"):
            call()
    assert hypervolume_normalised(pair) > 0  # in the normalised space any (n, d) is a point set
    assert nondominated(pair).tolist() == [True, False, False]


@pytest.mark.parametrize("seed", range(5))
def test_hypervolume_agrees_with_pymoo(box, seed):
    rng = np.random.default_rng(seed)
    F = box.ideal + rng.random((40, 3)) * 1.3 * (box.nadir - box.ideal)  # some points outside the box
    expected = HV(ref_point=np.full(3, REFERENCE_POINT))(box.normalise(F))
    assert hypervolume(F, box) == pytest.approx(expected, rel=1e-12)


def test_hypervolume_of_one_point_and_of_points_outside(box):
    assert hypervolume([[15.0, 200.0, 2.0]], box) == pytest.approx(0.6**3)
    assert hypervolume([[25.0, 200.0, 2.0]], box) == 0.0  # beyond 1.1 in length
    assert hypervolume(np.zeros((0, 3)), box) == 0.0


@pytest.mark.parametrize("seed", range(3))
def test_igd_plus_agrees_with_pymoo_and_its_definition(box, seed):
    rng = np.random.default_rng(seed)
    F = box.ideal + rng.random((15, 3)) * (box.nadir - box.ideal)
    R = box.ideal + rng.random((25, 3)) * (box.nadir - box.ideal)
    Fn, Rn = box.normalise(F), box.normalise(R)
    by_hand = np.mean([np.min(np.linalg.norm(np.maximum(Fn - r, 0.0), axis=1)) for r in Rn])
    assert igd_plus(F, R, box) == pytest.approx(by_hand, rel=1e-12)
    assert igd_plus(F, R, box) == pytest.approx(IGDPlus(Rn)(Fn), rel=1e-12)
    assert igd_plus(R, R, box) == 0.0


def test_combined_space_and_nondominated():
    Fn = np.array([[0.2, 0.4, 0.5], [0.2, 0.4, 0.5], [0.1, 0.1, 0.9], [0.3, 0.5, 0.6]])
    assert np.allclose(combined_space(Fn), [[0.3, 0.5], [0.3, 0.5], [0.1, 0.9], [0.4, 0.6]])
    assert nondominated(Fn).tolist() == [True, False, True, False]


def test_exact_front_hypervolume_in_the_exact_box(t1):
    v = vectors("TestCase1_1")
    front = np.array(v["fronts"]["length_energy_risk"])
    box = box_for(t1, front)
    assert np.allclose(box.ideal, v["ideal"], rtol=1e-9)
    assert np.allclose(box.nadir, front.max(axis=0))
    by_hand = (front - np.array(v["ideal"])) / (front.max(axis=0) - np.array(v["ideal"]))
    hv = hypervolume(front, box)
    assert hv == pytest.approx(HV(ref_point=np.full(3, REFERENCE_POINT))(by_hand), rel=1e-9)
    assert igd_plus(front, front, box) == 0.0
    assert hypervolume(front[:10], box) < hv


def payoff_nadir_bounds(front: np.ndarray, ideal) -> tuple[np.ndarray, np.ndarray]:
    """Where the payoff-table nadir must lie when each single-objective optimum is Pareto-optimal
    (ties broken lexicographically): row j of the table is one of the front's points at ideal_j."""
    rows = [front[np.isclose(front[:, j], ideal[j], rtol=1e-9)] for j in range(3)]
    return np.max([r.min(axis=0) for r in rows], axis=0), np.max([r.max(axis=0) for r in rows], axis=0)


def test_the_payoff_box_against_the_independent_exact_front(t1):
    v = vectors("TestCase1_1")
    front = np.array(v["fronts"]["length_energy_risk"])
    payoff = box_for(t1)
    assert np.allclose(payoff.ideal, v["ideal"], rtol=1e-9)
    low, high = payoff_nadir_bounds(front, v["ideal"])
    assert np.allclose(low, high, rtol=1e-12)  # on TestCase1_1 the bounds meet: the nadir is known exactly
    assert np.allclose(payoff.nadir, low, rtol=1e-9)


def test_reference_fronts_must_hold_three_objectives():
    from flyover.solvers.indicators import reference_points

    with pytest.raises(ValueError):
        reference_points(np.zeros((6, 2)))  # a length-risk pair front would silently reshape
    with pytest.raises(ValueError):
        reference_points(np.zeros((0, 3)))
    assert reference_points([[1.0, 2.0, 3.0]]).shape == (1, 3)


def test_weighted_objectives_combine_normalised_length_and_energy(box):
    from flyover.solvers.emo.problem import weighted_objectives

    F3 = np.array([[15.0, 300.0, 2.0], [20.0, 100.0, 3.0]])
    out = weighted_objectives(F3, np.array([0.25, 1.0]), box)
    assert np.allclose(out, [[0.25 * 0.5 + 0.75 * 1.0, 0.5], [1.0, 1.0]])
    halves = weighted_objectives(F3, np.full(2, 0.5), box)
    assert np.array_equal(halves, combined_space(box.normalise(F3)))  # one formula for both
