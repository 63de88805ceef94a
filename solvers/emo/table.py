"""The algorithm table: every evolutionary algorithm of the study, in one place.

An entry names the algorithm (as params.yaml, the command line and the file names spell it), its
pymoo class, SPEC §6's default configuration (which is also the default of its configuration
space, whose ranges come from params.yaml's ``tuning.ranges``) and its label in the report's
tables and figures. The command line, the tuning space, the study's params check and the report
read it here; the module imports nothing heavy, so reading it costs nothing. Adding an algorithm
is one entry here (and, when its pymoo class needs more than the operators and the population,
a function giving those arguments, named by the entry's ``arguments``), plus its variants' plot
columns in dvc.yaml should ``dvc plots show`` draw it (docs/architecture.md).
"""

from __future__ import annotations

import importlib
import numbers
from dataclasses import dataclass

from flyover.core.errors import InputError

THREE, WEIGHTED = "three", "weighted"
MODES = (THREE, WEIGHTED)  # three objectives, or (weighted length/energy, risk)
MIN_POPULATION = 4  # the least population the operators and survivals are run with


def check_evaluations(evaluations, population: int) -> None:
    """The budget rule of every run: a positive whole number of evaluations that covers the
    initial population."""
    if isinstance(evaluations, bool) or not isinstance(evaluations, numbers.Integral) or evaluations < 1:
        raise InputError(f"the number of evaluations must be a positive whole number, got {evaluations}")
    if evaluations < population:
        raise InputError(f"{evaluations} evaluations do not cover the initial population of {population}")


@dataclass(frozen=True)
class Algorithm:
    name: str
    pymoo_class: str  # "module:Class", imported only when an algorithm is built
    label: str  # the report's name for it
    pop_size: int  # SPEC §6 defaults
    cr: float
    # a default run's CPU relative to NSGA-II's (the study's plan; flyover.pipeline.plan measures it)
    cost_factor: float
    mp: float = 1.0
    mu: float | None = None  # None: 1 / (number of cells of the path)
    # "module:function" of (RunConfig, number of objectives) -> the class's further arguments
    arguments: str | None = None

    @property
    def defaults(self) -> dict:
        """The default run parameters, as :class:`flyover.solvers.emo.run.RunConfig` names them."""
        return {"pop_size": self.pop_size, "cr": self.cr, "mp": self.mp, "mu": self.mu}

    def pymoo_type(self) -> type:
        return _imported(self.pymoo_class)

    def extra_arguments(self, config, n_obj: int) -> dict:
        """What the pymoo class takes besides the operators and the population, for ``config``."""
        return {} if self.arguments is None else _imported(self.arguments)(config, n_obj)


def _imported(where: str):
    module, _, name = where.partition(":")
    return getattr(importlib.import_module(module), name)


_HOOKS = "flyover.solvers.emo.algorithms"
# cost factors: a default run's CPU against NSGA-II's (20,000 evaluations at 50x50, load 10-12;
# benchmarks/bench_study_run.py --sizes 50 --algorithm A --runs 3): NSGA-III 2.63 s and SPEA-II
# 3.01 s against NSGA-II's 2.30 s; SPEA-II's tuning trials, with larger populations (its survival's
# distances grow with them), 7.1 s on average (24 T1 trials, the journal's cpu_time); SMS-EMOA:
# SMS_EMOA_FACTOR_NOTE
TABLE: dict[str, Algorithm] = {
    entry.name: entry
    for entry in (
        Algorithm("nsga2", "pymoo.algorithms.moo.nsga2:NSGA2", "NSGA-II", pop_size=100, cr=0.9, cost_factor=1.0),
        Algorithm(
            "nsga3",
            "pymoo.algorithms.moo.nsga3:NSGA3",
            "NSGA-III",
            pop_size=92,
            cr=1.0,
            cost_factor=1.0,
            arguments=f"{_HOOKS}:nsga3_arguments",
        ),
        Algorithm(
            "spea2",
            "pymoo.algorithms.moo.spea2:SPEA2",
            "SPEA-II",
            pop_size=100,
            cr=0.8,
            cost_factor=1.8,
            arguments=f"{_HOOKS}:spea2_arguments",
        ),
        # not the paper's: NSGA-II's defaults, and the survival of the least hypervolume contribution
        Algorithm(
            "smsemoa",
            "pymoo.algorithms.moo.sms:SMSEMOA",
            "SMS-EMOA",
            pop_size=100,
            cr=0.9,
            cost_factor=1.2,
            arguments=f"{_HOOKS}:smsemoa_arguments",
        ),
    )
}
ALGORITHMS = tuple(TABLE)
PAPER_ALGORITHMS = ("spea2", "nsga2", "nsga3")  # the paper's three, the study's default
LABELS = {name: entry.label for name, entry in TABLE.items()}


def spelled_out() -> str:
    """The table's algorithms as a sentence names them ("NSGA-II, NSGA-III, SPEA-II or SMS-EMOA")."""
    labels = list(LABELS.values())
    return labels[0] if len(labels) == 1 else f"{', '.join(labels[:-1])} or {labels[-1]}"


def algorithm(name) -> Algorithm:
    """The entry of ``name``; a one-line InputError naming the known ones otherwise (the one
    check of an algorithm's name: the command line, the params check, the tuning space and a
    run's configuration call it)."""
    if not isinstance(name, str) or name not in TABLE:
        raise InputError(f"unknown algorithm {name!r} (choose from {', '.join(TABLE)})")
    return TABLE[name]


def check_mode(mode) -> str:
    """``mode`` when it is one of MODES; a one-line InputError otherwise (the one check of it)."""
    if not isinstance(mode, str) or mode not in MODES:
        raise InputError(f"unknown mode {mode!r} (choose from {', '.join(MODES)})")
    return mode
