"""The paper's evolutionary solvers: the two-row chromosome, its operators, and pymoo's NSGA-II,
NSGA-III and SPEA-II run with them (see docs/emo.md)."""

from solvers.emo.run import RunConfig, RunResult, default_config, solve

__all__ = ["RunConfig", "RunResult", "default_config", "solve"]
