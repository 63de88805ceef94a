"""The path-planning problem on pymoo: a population of chromosomes evaluated in one call.

Three-objective mode: F = (length, energy, risk). Weighted mode (the paper's Hajela-Lin
combination): F = (w len~ + (1 - w) energy~, risk~), with w the chromosome's own weight and
x~ = (x - ideal) / (payoff nadir - ideal) from the instance's exact box (SPEC §7). Either way
every chromosome keeps its three true objectives in ``Chromosome.objectives``.

The problem owns what the operators read from it in ``_do`` (as pymoo's operators read
``problem.xl``): the move table, the state graph and the flyover operators' tables (built on first
use), the normalisation box and the :class:`Counters`. ``pymoo.optimize.minimize`` deep-copies the
algorithm but not the problem, so the counters of a run are ``problem.counters`` (also
``res.problem.counters``).
"""

from __future__ import annotations

from functools import cached_property

import numpy as np
from pymoo.core.problem import Problem

from flyover.core.cache import PerObject
from flyover.instances.model import Instance
from flyover.solvers.emo.chromosome import MoveTable, chromosomes
from flyover.solvers.emo.counters import Counters
from flyover.solvers.emo.table import MODES, THREE, WEIGHTED, check_mode
from flyover.solvers.indicators import Box, box_for, weighted_sum
from flyover.solvers.objectives import Objectives
from flyover.solvers.paths import flatten

__all__ = ["MODES", "THREE", "WEIGHTED", "ElementwisePathProblem", "PathProblem", "weighted_objectives"]


TABLES_KEPT = 8  # instances whose tables a process keeps (a tuning trains on 4 at a time)
_TABLES: PerObject[Instance, tuple[Objectives, MoveTable]] = PerObject(TABLES_KEPT)


def instance_tables(instance: Instance) -> tuple[Objectives, MoveTable]:
    """The instance's :class:`Objectives` (with its risk table) and :class:`MoveTable`, built once
    per process for the last ``TABLES_KEPT`` instance objects: every run of a worker on the same
    instance shares them (both are pure functions of the instance; the move table's scratch is
    left all False after every use). On a 250x250 grid they cost about a sixth of a paper run."""
    return _TABLES.get(instance, lambda i: (Objectives(i), MoveTable.build(i)))


def weighted_objectives(F3: np.ndarray, weights: np.ndarray, box: Box) -> np.ndarray:
    return weighted_sum(box.normalise(F3), weights)


class PathProblem(Problem):
    """``PathProblem(instance, mode="three"|"weighted", box=None)``. ``box`` normalises the weighted
    mode and the weight vectors of the searching operators; default ``box_for(instance)`` (ideal
    and payoff nadir, computed on first use). Vectorised: ``_evaluate`` flattens every path of the
    population once and calls :meth:`Objectives.evaluate_flat` once."""

    def __init__(self, instance: Instance, mode: str = THREE, box: Box | None = None, **kwargs):
        check_mode(mode)
        super().__init__(n_var=1, n_obj=3 if mode == THREE else 2, vtype=object, **kwargs)
        self.instance, self.mode, self._box = instance, mode, box
        self.objectives, self.table = instance_tables(instance)
        self.counters = Counters()
        self.n_evaluated = 0

    @property
    def box(self) -> Box:
        if self._box is None:
            self._box = box_for(self.instance)
        return self._box

    @cached_property
    def search_domain(self):
        """The flyover operators' per-problem tables (the state graph of search_graph.py, cached
        per process; steps to goal, dead-end mask, bounds, scratch)."""
        from flyover.solvers.emo.search_operators import Domain

        return Domain(self)

    def objective_vectors(self, xs) -> np.ndarray:
        return self.objectives.evaluate_flat(*flatten([x.path for x in xs]))

    def finish(self, xs, F3: np.ndarray) -> np.ndarray:
        for x, f in zip(xs, F3):
            x.objectives = f
        self.n_evaluated += len(xs)
        if self.mode == THREE:
            return F3
        return weighted_objectives(F3, np.array([x.weight for x in xs]), self.box)

    def _evaluate(self, X, out, *args, **kwargs):
        xs = chromosomes(X)
        out["F"] = self.finish(xs, self.objective_vectors(xs))


class ElementwisePathProblem(PathProblem):
    """The same problem through pymoo's element-wise path (one evaluator call per individual);
    only for measuring what the vectorised evaluation saves."""

    def __init__(self, instance: Instance, mode: str = THREE, box: Box | None = None):
        super().__init__(instance, mode, box, elementwise=True)

    def _evaluate(self, X, out, *args, **kwargs):
        x = X[0] if isinstance(X, np.ndarray) else X
        out["F"] = self.finish([x], self.objectives.evaluate(x.path)[None, :])[0]
