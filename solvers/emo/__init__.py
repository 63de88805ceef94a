"""The evolutionary solvers: the paper's two-row chromosome and operators, the flyover operator
set, and pymoo's NSGA-II, NSGA-III and SPEA-II run with them (see docs/emo.md).

As a pymoo API::

    from pymoo.optimize import minimize
    from flyover.solvers.emo import PathProblem, paper_algorithm
    problem = PathProblem(instance)                      # mode="three" or "weighted"
    res = minimize(problem, paper_algorithm("nsga2", operators="flyover"), ("n_eval", 20000), seed=1)
    problem.counters                                     # the same object as res.problem.counters

``ALGORITHMS``, ``MODES`` and ``MIN_POPULATION`` are the one list of algorithm names, of modes and
the least population size: other modules import them from here (the names and modes come from
the algorithm table, :mod:`flyover.solvers.emo.table`). The names below load on first use, so
that reading the table does not import pymoo."""

from importlib import import_module

_EXPORTS = {
    "ALGORITHMS": "flyover.solvers.emo.table",
    "MODES": "flyover.solvers.emo.table",
    "TABLE": "flyover.solvers.emo.table",
    "MIN_POPULATION": "flyover.solvers.emo.table",
    "RunConfig": "flyover.solvers.emo.config",
    "RunResult": "flyover.solvers.emo.run",
    "default_config": "flyover.solvers.emo.config",
    "solve": "flyover.solvers.emo.run",
    "PathProblem": "flyover.solvers.emo.problem",
    "Counters": "flyover.solvers.emo.counters",
    "OPERATOR_SETS": "flyover.solvers.emo.components",
    "paper_algorithm": "flyover.solvers.emo.algorithms",
    "ChromosomeDuplicates": "flyover.solvers.emo.operators",
    "LevelMutation": "flyover.solvers.emo.operators",
    "RandomWalkSampling": "flyover.solvers.emo.operators",
    "ShiftCrossover": "flyover.solvers.emo.operators",
    "GuidedSampling": "flyover.solvers.emo.search_operators",
    "SeededSampling": "flyover.solvers.emo.search_operators",
    "SearchMutation": "flyover.solvers.emo.search_operators",
    "RelinkCrossover": "flyover.solvers.emo.search_operators",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name):
    if name in _EXPORTS:
        return getattr(import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted([*globals(), *_EXPORTS])
