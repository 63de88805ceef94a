"""The evolutionary solvers: the paper's two-row chromosome and operators, the flyover operator
set, and pymoo's NSGA-II, NSGA-III and SPEA-II run with them (see docs/emo.md).

As a pymoo API::

    from pymoo.optimize import minimize
    from flyover.solvers.emo import PathProblem, paper_algorithm
    problem = PathProblem(instance)                      # mode="three" or "weighted"
    res = minimize(problem, paper_algorithm("nsga2", operators="flyover"), ("n_eval", 20000), seed=1)
    problem.counters                                     # the same object as res.problem.counters

``ALGORITHMS``, ``MODES`` and ``MIN_POPULATION`` are the one list of algorithm names, of modes and
the least population size: other modules import them from here."""

from flyover.solvers.emo.algorithms import ALGORITHMS
from flyover.solvers.emo.components import OPERATOR_SETS, paper_algorithm
from flyover.solvers.emo.counters import Counters
from flyover.solvers.emo.operators import ChromosomeDuplicates, LevelMutation, RandomWalkSampling, ShiftCrossover
from flyover.solvers.emo.problem import PathProblem
from flyover.solvers.emo.run import MIN_POPULATION, MODES, RunConfig, RunResult, default_config, solve
from flyover.solvers.emo.search_operators import (GuidedSampling, RelinkCrossover, SearchMutation,
                                                  SeededSampling)

__all__ = ["ALGORITHMS", "MIN_POPULATION", "MODES", "OPERATOR_SETS", "ChromosomeDuplicates", "Counters",
           "GuidedSampling", "LevelMutation", "PathProblem", "RandomWalkSampling", "RelinkCrossover", "RunConfig",
           "RunResult", "SearchMutation", "SeededSampling", "ShiftCrossover", "default_config", "paper_algorithm",
           "solve"]
