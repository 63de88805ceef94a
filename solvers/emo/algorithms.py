"""pymoo's NSGA-II, NSGA-III and SPEA-II wired with an operator set (solvers.emo.components).

Which algorithms there are, and their pymoo classes, is :mod:`flyover.solvers.emo.table`'s."""

from __future__ import annotations

from math import comb

from pymoo.algorithms.moo.spea2 import SPEA2Survival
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

    sampling, crossover, mutation = build_operators(*config.components(), config.cr, config.mp, config.mu)
    operators = dict(
        pop_size=config.pop_size,
        sampling=sampling,
        crossover=crossover,
        mutation=mutation,
        eliminate_duplicates=ChromosomeDuplicates(),
    )
    return algorithm(config.algorithm).pymoo_type()(**_extra_arguments(config, n_obj), **operators)


def _extra_arguments(config, n_obj: int) -> dict:
    """What an algorithm's pymoo class needs besides the operators."""
    if config.algorithm == "nsga3":
        return {"ref_dirs": reference_directions(n_obj, config.pop_size)}
    if config.algorithm == "spea2":
        # a fresh survival: pymoo's default instance keeps its normalisation between runs
        return {"survival": SPEA2Survival(normalize=True)}
    return {}
