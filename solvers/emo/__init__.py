"""The paper's evolutionary solvers: the two-row chromosome, its operators, and pymoo's NSGA-II,
NSGA-III and SPEA-II run with them (see docs/emo.md).

``ALGORITHMS``, ``MODES`` and ``MIN_POPULATION`` are the one list of algorithm names, of modes and
the least population size: other modules import them from here (the names and modes come from
the algorithm table, :mod:`flyover.solvers.emo.table`). The names below load on first use, so
that reading the table does not import pymoo."""

from importlib import import_module

_EXPORTS = {
    "ALGORITHMS": "flyover.solvers.emo.table", "MODES": "flyover.solvers.emo.table",
    "TABLE": "flyover.solvers.emo.table",
    "MIN_POPULATION": "flyover.solvers.emo.run", "RunConfig": "flyover.solvers.emo.run",
    "RunResult": "flyover.solvers.emo.run", "default_config": "flyover.solvers.emo.run",
    "solve": "flyover.solvers.emo.run",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name):
    if name in _EXPORTS:
        return getattr(import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted([*globals(), *_EXPORTS])
