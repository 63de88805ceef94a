"""Study-box and exact-box scoring against hand-computed hypervolumes."""

import numpy as np
import pytest

from flyover.reports.scoring import convergence, exact_box, front_2d, hv_percent, igd_plus_to, study_box, study_hv
from flyover.solvers.emo.checkpoint import Checkpoint

IDEAL = np.array([0.0, 0.0, 0.0])


def test_study_box_spans_ideal_to_the_worst_of_everything_compared():
    box = study_box(IDEAL, [[[1, 2, 3]], [[4, 1, 1], [2, 2, 2]]])
    assert box.nadir.tolist() == [4, 2, 3]


def test_study_hv_is_the_two_objective_hv_of_combined_and_risk():
    box = study_box(IDEAL, [[[2, 2, 2]]])
    # (1, 1, 0.5) normalises to (0.5, 0.5, 0.25): combined 0.5, risk 0.25 -> (1.1-0.5)*(1.1-0.25)
    assert study_hv([[1, 1, 0.5]], box) == pytest.approx(0.6 * 0.85)
    assert study_hv(np.zeros((0, 3)), box) == 0.0
    # a point outside the box adds nothing
    assert study_hv([[1, 1, 0.5], [5, 5, 0]], box) == pytest.approx(0.6 * 0.85)


def test_front_2d_keeps_the_nondominated_points():
    box = study_box(IDEAL, [[[2, 2, 2]]])
    points = front_2d([[1, 1, 1], [2, 2, 2], [0, 0, 2]], box)
    assert sorted(map(tuple, np.round(points, 6))) == [(0.0, 1.0), (0.5, 0.5)]


def test_convergence_is_the_last_checkpoint_reached():
    box = study_box(IDEAL, [[[2, 2, 2]]])
    checkpoints = [Checkpoint(100, np.array([[2.0, 2, 2]])), Checkpoint(300, np.array([[1.0, 1, 0.5]]))]
    curve = convergence(checkpoints, box, [0, 100, 200, 300, 400])
    assert curve == pytest.approx([0, 0.1 * 0.1, 0.1 * 0.1, 0.6 * 0.85, 0.6 * 0.85])


def test_exact_box_percent_is_100_for_the_reference_itself_and_less_for_a_subset():
    reference = np.array([[0, 0, 2], [1, 1, 1], [2, 2, 0]], float)
    box = exact_box(IDEAL, [9, 9, 9], reference, exact=True)
    assert box.nadir.tolist() == [2, 2, 2]
    assert hv_percent(reference, reference, box) == pytest.approx(100)
    assert 0 < hv_percent(reference[:2], reference, box) < 100
    assert igd_plus_to(reference, reference, box) == pytest.approx(0)
    assert exact_box(IDEAL, [9, 9, 9], reference, exact=False).nadir.tolist() == [9, 9, 9]
