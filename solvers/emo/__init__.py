"""The paper's evolutionary solvers: the two-row chromosome, its operators, and pymoo's NSGA-II,
NSGA-III and SPEA-II run with them (see docs/emo.md).

``ALGORITHMS``, ``MODES`` and ``MIN_POPULATION`` are the one list of algorithm names, of modes and
the least population size: other modules import them from here."""

from flyover.solvers.emo.algorithms import ALGORITHMS
from flyover.solvers.emo.run import MIN_POPULATION, MODES, RunConfig, RunResult, default_config, solve

__all__ = ["ALGORITHMS", "MIN_POPULATION", "MODES", "RunConfig", "RunResult", "default_config", "solve"]
