"""The paper's MILP agrees with the state graph on random tiny instances."""

from __future__ import annotations

import numpy as np
import pytest

from flyover.core.errors import InputError
from flyover.solvers.exact.dijkstra import optimum
from flyover.solvers.exact.milp import model_size, solve_milp
from flyover.solvers.exact.pareto import pareto_front
from flyover.solvers.objectives import violations
from tests.conftest import tiny_instance

WEIGHTS = [(1.0, 0.0, 0.0), (0.0, 0.0, 1.0), (0.05, 0.001, 1.0)]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_milp_optimum_equals_dijkstra(seed):
    instance = tiny_instance(seed, 4, 4, levels=3)
    for weights in WEIGHTS:
        result = solve_milp(instance, weights, time_limit=30)
        assert result.status == "Optimal"
        assert violations(instance, result.solution.path) == []
        graph = optimum(instance, weights, normalise=False)
        assert result.value == pytest.approx(graph.objectives @ weights, rel=1e-9)
        assert result.solution.objectives @ weights == pytest.approx(result.value, rel=1e-9)


def test_epsilon_constraint_optima_lie_on_the_exact_front():
    instance = tiny_instance(4, 4, 4, levels=3)
    front = pareto_front(instance, ("length", "risk")).points()
    for bound in np.quantile(front[:, 1], [0.2, 0.6]):
        result = solve_milp(instance, (1.0, 0.0, 0.0), epsilon={"risk": bound}, time_limit=30)
        assert result.status == "Optimal"
        length, risk = result.solution.objectives[[0, 2]]
        assert risk <= bound * (1 + 1e-9)
        # the least length under the risk bound is the length of a front point
        assert length == pytest.approx(front[front[:, 1] <= bound * (1 + 1e-9), 0].min(), rel=1e-9)


def test_model_grows_and_large_instances_are_refused():
    sizes = [model_size(tiny_instance(0, n, n, levels=4)) for n in (3, 4, 5)]
    assert all(a.variables < b.variables for a, b in zip(sizes, sizes[1:]))
    with pytest.raises(InputError, match="tiny instances only"):
        solve_milp(tiny_instance(0, 12, 12, levels=8))
