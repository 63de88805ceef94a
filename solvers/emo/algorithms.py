"""The algorithms of the table (pymoo's NSGA-II, NSGA-III, SPEA-II, SMS-EMOA) wired with an
operator set (solvers.emo.components): the operators of resolved components, the algorithm of a
run's configuration, and the further arguments some of their pymoo classes take.

Which algorithms there are, and their pymoo classes, is :mod:`flyover.solvers.emo.table`'s."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from functools import partial
from math import comb

import numpy as np
from pymoo.algorithms.moo.nsga3 import ReferenceDirectionSurvival
from pymoo.algorithms.moo.sms import LeastHypervolumeContributionSurvival
from pymoo.algorithms.moo.spea2 import SPEA2Survival
from pymoo.core.population import Population
from pymoo.util.ref_dirs import get_reference_directions

from flyover.solvers.emo.components import FLYOVER, ORIGINAL
from flyover.solvers.emo.config import default_config
from flyover.solvers.emo.operators import ChromosomeDuplicates, LevelMutation, RandomWalkSampling, ShiftCrossover
from flyover.solvers.emo.search_operators import GuidedSampling, RelinkCrossover, SearchMutation, SeededSampling
from flyover.solvers.emo.table import ALGORITHMS, algorithm

__all__ = [
    "ALGORITHMS",
    "build_algorithm",
    "build_operators",
    "das_dennis_partitions",
    "nsga3_ref_dirs",
    "paper_algorithm",
]


def das_dennis_partitions(n_obj: int, pop_size: int) -> int:
    """The most partitions whose Das-Dennis directions number fewer than the population
    (3 objectives, population 92 -> 12 partitions, 91 directions as in SPEC §6)."""
    p = 1
    while comb(p + 1 + n_obj - 1, n_obj - 1) < pop_size:
        p += 1
    return p


def nsga3_ref_dirs(n_obj: int, pop_size: int):
    """NSGA-III's reference directions (pymoo's ``ref_dirs``): the Das-Dennis lattice of
    :func:`das_dennis_partitions` partitions."""
    return get_reference_directions("das-dennis", n_obj, n_partitions=das_dennis_partitions(n_obj, pop_size))


# component -> its operator, built from the component's parameters and the run's rates (cr, mp,
# mu); every component of solvers.emo.components.COMPONENTS has one (tests/solvers/test_algorithm_table.py)
def _search_mutation(values: dict, cr: float, mp: float, mu, kinds: str):
    share, segment, window = values.get("share", 1.0), values.get("segment", 2), values.get("window", 0)
    return SearchMutation(mp, kinds.split("+"), share, segment, window, mu)


BUILDERS: dict[str, dict[str, Callable[..., object]]] = {
    "init": {
        "walk": lambda values, cr, mp, mu: RandomWalkSampling(),
        "guided": lambda values, cr, mp, mu: GuidedSampling(values["bias"]),
        "seeded": lambda values, cr, mp, mu: SeededSampling(values["seed_share"], values["bias"]),
    },
    "crossover": {
        "shift": lambda values, cr, mp, mu: ShiftCrossover(cr),
        "relink": lambda values, cr, mp, mu: RelinkCrossover(cr),
    },
    "mutation": {
        "levels": lambda values, cr, mp, mu: LevelMutation(mp, mu),
        **{
            kinds: partial(_search_mutation, kinds=kinds)
            for kinds in ("reroute", "altitude", "reroute+altitude", "reroute+levels", "altitude+levels")
        },
    },
}


def build_operators(chosen: dict, values: dict, cr: float, mp: float, mu):
    """(sampling, crossover, mutation) for resolved components."""
    return tuple(BUILDERS[slot][chosen[slot]](values, cr, mp, mu) for slot in ("init", "crossover", "mutation"))


def paper_algorithm(name: str, operators: str = ORIGINAL, **params):
    """The pymoo algorithm ``name`` (an entry of the algorithm table) with SPEC §6's defaults and the operator
    set ``operators``; ``params`` are any RunConfig fields (pop_size, cr, mp, mu, mode, init,
    mutation, crossover and the components' parameters). Pass it with a :class:`PathProblem` of
    the same mode to ``pymoo.optimize.minimize``."""
    config = replace(default_config(name, params.get("mode", "three"), operators), **params).validate()
    return build_algorithm(config, 3 if config.mode == "three" else 2)


def build_algorithm(config, n_obj: int):
    """The pymoo algorithm of ``config`` (a :class:`solvers.emo.run.RunConfig`); its operators
    read the domain from the problem it is set up with."""
    chosen, values = config.components()
    sampling, crossover, mutation = build_operators(chosen, values, config.cr, config.mp, config.mu)
    operators = dict(
        pop_size=config.pop_size,
        sampling=sampling,
        crossover=crossover,
        mutation=mutation,
        eliminate_duplicates=ChromosomeDuplicates(),
    )
    entry = algorithm(config.algorithm)
    return entry.pymoo_type()(**entry.extra_arguments(config, n_obj), **operators)


# -- what the table's algorithms take besides the operators (table.Algorithm.arguments) -------


def nsga3_arguments(config, n_obj: int) -> dict:
    """The reference directions; with the flyover set, :class:`DistinctReferenceDirectionSurvival`."""
    ref_dirs = nsga3_ref_dirs(n_obj, config.pop_size)
    if config.operators == FLYOVER:
        return {"ref_dirs": ref_dirs, "survival": DistinctReferenceDirectionSurvival(ref_dirs)}
    return {"ref_dirs": ref_dirs}


def spea2_arguments(config, n_obj: int) -> dict:
    # a fresh survival: pymoo's default instance keeps its normalisation between runs
    return {"survival": SPEA2Survival(normalize=True)}


def smsemoa_arguments(config, n_obj: int) -> dict:
    # a fresh survival, not the instance pymoo's signature shares between all its runs
    return {"survival": LeastHypervolumeContributionSurvival()}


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
