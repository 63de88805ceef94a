"""pymoo's NSGA-II, NSGA-III and SPEA-II wired with an operator set (solvers.emo.components).

Which algorithms there are, and their pymoo classes, is :mod:`flyover.solvers.emo.table`'s."""

from __future__ import annotations

from math import comb

import numpy as np
from pymoo.algorithms.moo.nsga3 import ReferenceDirectionSurvival
from pymoo.algorithms.moo.spea2 import SPEA2Survival
from pymoo.core.population import Population
from pymoo.util.ref_dirs import get_reference_directions

from flyover.solvers.emo.operators import ChromosomeDuplicates
from flyover.solvers.emo.table import ALGORITHMS, algorithm

__all__ = ["ALGORITHMS", "build_algorithm", "das_dennis_partitions", "reference_directions"]


def das_dennis_partitions(n_obj: int, pop_size: int) -> int:
    """The most partitions whose Das-Dennis directions number fewer than the population
    (3 objectives, population 92 -> 12 partitions, 91 directions as in SPEC §6)."""
    p = 1
    while comb(p + 1 + n_obj - 1, n_obj - 1) < pop_size:
        p += 1
    return p


def reference_directions(n_obj: int, pop_size: int):
    return get_reference_directions("das-dennis", n_obj, n_partitions=das_dennis_partitions(n_obj, pop_size))


def build_algorithm(config, n_obj: int):
    """The pymoo algorithm of ``config`` (a :class:`solvers.emo.run.RunConfig`); its operators
    read the domain from the problem it is set up with."""
    from flyover.solvers.emo.components import build_operators

    chosen, values = config.components()
    sampling, crossover, mutation = build_operators(chosen, values, config.cr, config.mp, config.mu)
    operators = dict(
        pop_size=config.pop_size,
        sampling=sampling,
        crossover=crossover,
        mutation=mutation,
        eliminate_duplicates=ChromosomeDuplicates(),
    )
    return algorithm(config.algorithm).pymoo_type()(**_extra_arguments(config, n_obj), **operators)


def _extra_arguments(config, n_obj: int) -> dict:
    """What an algorithm's pymoo class needs besides the operators (NSGA-III with the flyover set:
    :class:`DistinctReferenceDirectionSurvival`)."""
    from flyover.solvers.emo.components import FLYOVER

    if config.algorithm == "nsga3":
        ref_dirs = reference_directions(n_obj, config.pop_size)
        if config.operators == FLYOVER:
            return {"ref_dirs": ref_dirs, "survival": DistinctReferenceDirectionSurvival(ref_dirs)}
        return {"ref_dirs": ref_dirs}
    if config.algorithm == "spea2":
        # a fresh survival: pymoo's default instance keeps its normalisation between runs
        return {"survival": SPEA2Survival(normalize=True)}
    return {}


class DistinctReferenceDirectionSurvival(ReferenceDirectionSurvival):
    """NSGA-III's survival over distinct objective vectors: the individuals whose objective
    vector an earlier one already has wait behind all others (kept only when the distinct ones
    are too few). pymoo's niching draws a niche's further members at random, so without this
    the flyover set's NSGA-III population (whose searches often reach one path with different
    weight genes) held about 30 copies among 92 on TestCase1_1; NSGA-II's crowding distance
    already puts such copies last."""

    def _do(self, problem, pop, n_survive, D=None, random_state=None, **kwargs):
        _, first = np.unique(pop.get("F"), axis=0, return_index=True)
        if len(first) == len(pop):
            return super()._do(problem, pop, n_survive, D=D, random_state=random_state, **kwargs)
        first = np.sort(first)
        copies = np.setdiff1d(np.arange(len(pop)), first)
        survivors = super()._do(
            problem, pop[first], min(n_survive, len(first)), D=D, random_state=random_state, **kwargs
        )
        if len(survivors) >= n_survive:
            return survivors
        return Population.merge(survivors, pop[copies[: n_survive - len(survivors)]])
