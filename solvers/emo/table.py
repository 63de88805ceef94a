"""The algorithm table: every evolutionary algorithm of the study, in one place.

An entry names the algorithm (as params.yaml, the command line and the file names spell it), its
pymoo class, SPEC §6's default configuration (which is also the default of its configuration
space, whose ranges come from params.yaml's ``tuning.ranges``) and its label in the report's
tables and figures. The command line, the tuning space, the study's params check and the report
read it here; the module imports nothing heavy, so reading it costs nothing. Adding an algorithm
is one entry here plus its variants' plot columns in dvc.yaml (``reports.variants``; and, when its
pymoo class needs more than the paper's operators, those arguments in
:func:`flyover.solvers.emo.algorithms.build_algorithm`).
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
    mp: float = 1.0
    mu: float | None = None  # None: 1 / (number of cells of the path)

    @property
    def defaults(self) -> dict:
        """The default run parameters, as :class:`flyover.solvers.emo.run.RunConfig` names them."""
        return {"pop_size": self.pop_size, "cr": self.cr, "mp": self.mp, "mu": self.mu}

    def pymoo_type(self) -> type:
        module, _, name = self.pymoo_class.partition(":")
        return getattr(importlib.import_module(module), name)


TABLE: dict[str, Algorithm] = {
    entry.name: entry
    for entry in (
        Algorithm("nsga2", "pymoo.algorithms.moo.nsga2:NSGA2", "NSGA-II", pop_size=100, cr=0.9),
        Algorithm("nsga3", "pymoo.algorithms.moo.nsga3:NSGA3", "NSGA-III", pop_size=92, cr=1.0),
        Algorithm("spea2", "pymoo.algorithms.moo.spea2:SPEA2", "SPEA-II", pop_size=100, cr=0.8),
    )
}
ALGORITHMS = tuple(TABLE)
LABELS = {name: entry.label for name, entry in TABLE.items()}


def algorithm(name: str) -> Algorithm:
    """The entry of ``name``; a one-line InputError naming the known ones otherwise."""
    if name not in TABLE:
        raise InputError(f"unknown algorithm {name!r} (choose from {', '.join(ALGORITHMS)})")
    return TABLE[name]
