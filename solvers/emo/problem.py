"""The path-planning problem on pymoo: a population of chromosomes evaluated in one call.

Three-objective mode: F = (length, energy, risk). Weighted mode (the paper's Hajela-Lin
combination): F = (w len~ + (1 - w) energy~, risk~), with w the chromosome's own weight and
x~ = (x - ideal) / (payoff nadir - ideal) from the instance's exact box (SPEC §7). Either way
every chromosome keeps its three true objectives in ``Chromosome.objectives``.
"""

from __future__ import annotations

import numpy as np
from pymoo.core.problem import Problem

from flyover.solvers.emo.chromosome import chromosomes
from flyover.solvers.indicators import Box, weighted_sum
from flyover.solvers.objectives import Objectives
from flyover.solvers.paths import flatten

THREE, WEIGHTED = "three", "weighted"


def weighted_objectives(F3: np.ndarray, weights: np.ndarray, box: Box) -> np.ndarray:
    return weighted_sum(box.normalise(F3), weights)


class PathProblem(Problem):
    """Vectorised: ``_evaluate`` flattens every path of the population once and calls
    :meth:`Objectives.evaluate_flat` once."""

    def __init__(self, objectives: Objectives, mode: str = THREE, box: Box | None = None, **kwargs):
        if mode == WEIGHTED and box is None:
            raise ValueError("the weighted mode needs the instance's box to normalise length and energy")
        super().__init__(n_var=1, n_obj=3 if mode == THREE else 2, vtype=object, **kwargs)
        self.objectives, self.mode, self.box = objectives, mode, box
        self.n_evaluated = 0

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

    def __init__(self, objectives: Objectives, mode: str = THREE, box: Box | None = None):
        super().__init__(objectives, mode, box, elementwise=True)

    def _evaluate(self, x, out, *args, **kwargs):
        x = x[0] if isinstance(x, np.ndarray) else x
        out["F"] = self.finish([x], self.objectives.evaluate(x.path)[None, :])[0]
