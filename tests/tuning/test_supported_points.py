"""One supported-points generator: the tuner's fixed reference is the exact solvers' sweep."""

import numpy as np
import pytest

from flyover.solvers.exact.pareto import pareto_front
from flyover.solvers.exact.supported import supported_front
from flyover.solvers.objectives import OBJECTIVES
from flyover.tuning.reference import SUPPORTED_WEIGHTS, supported_points
from tests.conftest import tiny_instance


@pytest.mark.parametrize("seed", [3, 11])
def test_tuning_reference_points_are_the_supported_sweep_and_lie_on_the_exact_front(seed):
    instance = tiny_instance(seed, rows=5, cols=5, levels=4)
    points = supported_points(instance)
    sweep = supported_front(instance, OBJECTIVES, SUPPORTED_WEIGHTS).points()
    assert np.array_equal(points, sweep)
    exact = pareto_front(instance, OBJECTIVES).points()
    assert len(points) >= 1
    assert np.allclose(points.min(axis=0), exact.min(axis=0), rtol=1e-12, atol=0.0)  # the sweep's corners: the ideal
    for p in points:  # a supported point is Pareto-optimal: it is one of the exact front's vectors
        close = np.all(np.isclose(exact, p, rtol=1e-9, atol=0.0), axis=1)
        assert close.any(), p
