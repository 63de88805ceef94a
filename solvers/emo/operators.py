"""The paper's operators (SPEC §6) as pymoo operator classes.

- :class:`RandomWalkSampling`: cells by a random walk over not-yet-used allowed moves until the
  goal; a walk that dead-ends is discarded and walked again (retry, never repaired), up to
  ``max_attempts`` times per chromosome; levels by the three equally likely rules.
- :class:`ShiftCrossover`: one-point crossover on the cell row; when the two parts do not join,
  the cut is shifted to the right in one parent or in both (the two cases of the paper's Fig. 1b).
- :class:`LevelMutation`: redraws level genes only; the cell row is never touched.
- :class:`ChromosomeDuplicates`: pymoo duplicate elimination by exact identity of both rows
  (and the weight), through hashing rather than pymoo's pairwise element-wise comparison.

Operators take only their hyper-parameters and read the move table and the :class:`Counters`
from the problem (a :class:`solvers.emo.problem.PathProblem`) in ``_do``, as pymoo's own operators
read the bounds. The counters report how often walks dead-ended and crossovers shifted or failed.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from pymoo.core.crossover import Crossover
from pymoo.core.duplicate import DuplicateElimination
from pymoo.core.mutation import Mutation
from pymoo.core.sampling import Sampling

from flyover.core.errors import InputError
from flyover.solvers.emo.chromosome import Chromosome, MoveTable, as_X, chromosomes, draw_levels
from flyover.solvers.emo.counters import Counters


class WalkError(InputError):
    """No random walk reached the goal within the retry cap: the instance (not the code) is the
    problem, so the command line shows it as one line."""


# -- initialisation -------------------------------------------------------------------------


class _Uniforms:
    """Uniform numbers drawn from a Generator in blocks (a scalar draw per step is slow)."""

    def __init__(self, rng: np.random.Generator, block: int = 4096):
        self.rng, self.block = rng, block
        self.values, self.pos = rng.random(block).tolist(), 0

    def next(self) -> float:
        if self.pos == self.block:
            self.values, self.pos = self.rng.random(self.block).tolist(), 0
        self.pos += 1
        return self.values[self.pos - 1]


def random_walk(
    table: MoveTable, rng: np.random.Generator, counters: Counters | None = None, max_attempts: int = 1000
) -> np.ndarray:
    """A cell row from Start to Goal, each step uniform over the allowed moves into unused cells."""
    inst = table.instance
    start, goal = inst.start_cell, inst.goal_cell
    succ = table.successor_lists
    uniforms = _Uniforms(rng, block=256)
    for _ in range(max_attempts):
        if counters is not None:
            counters.walks += 1
        cells, used, here = [start], {start}, start
        while here != goal:
            options = [c for c in succ[here] if c not in used]
            if not options:
                break
            here = options[int(uniforms.next() * len(options))]
            cells.append(here)
            used.add(here)
        if here == goal:
            return np.array(cells, dtype=np.int64)
        if counters is not None:
            counters.dead_end_walks += 1
    raise WalkError(
        f"instance {inst.name}: none of {max_attempts} random walks from start to goal avoided a dead end "
        "(the paper's initialisation cannot build a first population here)"
    )


def random_chromosome(
    table: MoveTable, rng: np.random.Generator, counters: Counters | None = None, weight: float | None = None
) -> Chromosome:
    cells = random_walk(table, rng, counters)
    levels = np.full(len(cells), table.instance.start_level, dtype=np.int64)
    levels = draw_levels(table, cells, levels, np.arange(1, len(cells)), rng)
    return Chromosome(cells, levels, rng.random() if weight is None else weight)


class RandomWalkSampling(Sampling):
    def _do(self, problem, n_samples, *args, random_state=None, **kwargs):
        return as_X([random_chromosome(problem.table, random_state, problem.counters) for _ in range(n_samples)])


# -- crossover ------------------------------------------------------------------------------

ONE, BOTH = "one", "both"


@njit(cache=True)
def _joins(successors, c_from, c_to) -> bool:
    for m in range(successors.shape[1]):
        if successors[c_from, m] == c_to:
            return True
    return False


@njit(cache=True)
def _no_repeat(marks, head, i, tail, j) -> bool:
    for t in range(i + 1):
        marks[head[t]] = True
    ok = True
    for t in range(j, len(tail)):
        if marks[tail[t]]:
            ok = False
            break
    for t in range(i + 1):
        marks[head[t]] = False
    return ok


@njit(cache=True)
def _find_join(successors, marks, head, tail, cut):
    """(i, j, kind) with kind 0 no shift, 1 one parent, 2 both; kind -1 when nothing joins."""
    last_i, last_j = len(head) - 2, len(tail) - 1  # the head never holds the goal, the tail does
    for s in range(max(last_i - cut, last_j - cut - 1) + 1):
        for kind_order in range(3):
            if kind_order == 0:
                i, j = cut, cut + 1 + s
            elif s == 0:
                break
            elif kind_order == 1:
                i, j = cut + s, cut + 1
            else:
                i, j = cut + s, cut + 1 + s
            if i > last_i or j > last_j:
                continue
            if _joins(successors, head[i], tail[j]) and _no_repeat(marks, head, i, tail, j):
                return i, j, 0 if s == 0 else (2 if kind_order == 2 else 1)
    return -1, -1, -1


def find_join(table: MoveTable, head: np.ndarray, tail: np.ndarray, cut: int):
    """Where the head parent's cells [:i+1] can be followed by the tail parent's cells [j:].

    Starts from the common cut (i, j) = (cut, cut + 1); if that does not join by an allowed move
    with no repeated cell, shifts the cut to the right by s = 1, 2, ... and at each s tries, in this
    order: the tail parent's cut only (i, j + s), the head parent's cut only (i + s, j), both cuts
    (i + s, j + s). Returns (i, j, kind) with kind None (no shift), "one" or "both"; or None.
    (A numba kernel: it is the hottest part of a run.)"""
    i, j, kind = _find_join(table.successors, table.marks, head, tail, cut)
    if kind < 0:
        return None
    return int(i), int(j), (None, ONE, BOTH)[kind]


def cross_pair(table: MoveTable, head: Chromosome, tail: Chromosome, cut: int, counters: Counters) -> Chromosome:
    """One child: the head parent's first part and the tail parent's second part (weight of the
    head parent, as if the weight were the chromosome's first gene)."""
    join = find_join(table, head.cells, tail.cells, cut)
    counters.crossovers += 1
    if join is None:
        counters.crossover_failed += 1
        return head
    i, j, kind = join
    counters.crossover_shift_one += kind == ONE
    counters.crossover_shift_both += kind == BOTH
    return Chromosome(
        np.concatenate([head.cells[: i + 1], tail.cells[j:]]),
        np.concatenate([head.levels[: i + 1], tail.levels[j:]]),
        head.weight,
    )


class PairCrossover(Crossover):
    """Two parents -> two children: each mating is crossed by :meth:`cross` with probability CR
    (one draw per mating, all drawn first); otherwise the children are the parents. CR is applied
    here, not by pymoo's Crossover.do, so that the counters count only crossovers that happen.
    The mating loop of both operator sets' crossovers."""

    def __init__(self, cr: float):
        super().__init__(n_parents=2, n_offsprings=2, prob=1.0)
        self.cr = cr

    def cross(self, problem, a: Chromosome, b: Chromosome, rng: np.random.Generator) -> tuple[Chromosome, Chromosome]:
        raise NotImplementedError

    def _do(self, problem, X, *args, random_state=None, **kwargs):
        n_matings = X.shape[1]
        out = np.empty((2, n_matings, 1), dtype=object)
        crossing = random_state.random(n_matings) < self.cr
        for k in range(n_matings):
            a, b = X[0, k, 0], X[1, k, 0]
            if crossing[k]:
                a, b = self.cross(problem, a, b, random_state)
            out[0, k, 0], out[1, k, 0] = a, b
        return out


class ShiftCrossover(PairCrossover):
    """Two parents -> two children (A's head + B's tail, B's head + A's tail) with probability CR;
    otherwise the children are the parents (also when a parent has fewer than three cells)."""

    def cross(self, problem, a: Chromosome, b: Chromosome, rng: np.random.Generator) -> tuple[Chromosome, Chromosome]:
        shortest = min(len(a.cells), len(b.cells))
        if shortest < 3:
            return a, b
        cut = int(rng.integers(1, shortest - 1))  # heads keep >= 2 cells, tails >= 1
        table, counters = problem.table, problem.counters
        return cross_pair(table, a, b, cut, counters), cross_pair(table, b, a, cut, counters)


# -- mutation -------------------------------------------------------------------------------


class OffspringMutation(Mutation):
    """Each offspring is mutated by :meth:`mutate` with probability MP (one draw per offspring,
    all drawn first), else kept. MP is applied here, not by pymoo's Mutation.do, so that the
    counters stay exact. The loop of both operator sets' mutations."""

    def __init__(self, mp: float):
        super().__init__(prob=1.0)
        self.mp = mp

    def mutate(self, problem, x: Chromosome, rng: np.random.Generator) -> Chromosome:
        raise NotImplementedError

    def _do(self, problem, X, *args, random_state=None, **kwargs):
        rng = random_state
        out = np.empty_like(X)
        mutate = rng.random(len(X)) < self.mp
        for n, x in enumerate(chromosomes(X)):
            out[n, 0] = self.mutate(problem, x, rng) if mutate[n] else x
        return out


class LevelMutation(OffspringMutation):
    """With probability MP an offspring is mutated: each of its level genes after the start is
    redrawn by the initialisation rule with probability mu (None: 1 / number of cells). In the
    weighted mode the weight is one more gene, redrawn uniformly in [0, 1] with probability mu."""

    def __init__(self, mp: float, mu: float | None):
        super().__init__(mp)
        self.mu = mu

    def mutate(self, problem, x: Chromosome, rng: np.random.Generator) -> Chromosome:
        mu = 1.0 / len(x.cells) if self.mu is None else self.mu
        genes = 1 + np.flatnonzero(rng.random(len(x.cells) - 1) < mu)
        weight = x.weight
        if problem.mode == "weighted" and rng.random() < mu:
            weight = float(rng.random())
        problem.counters.mutated_offspring += 1
        problem.counters.mutated_genes += len(genes)
        if len(genes) == 0 and weight == x.weight:
            return x
        return x.with_levels(draw_levels(problem.table, x.cells, x.levels, genes, rng), weight)


# -- duplicates -----------------------------------------------------------------------------


class ChromosomeDuplicates(DuplicateElimination):
    """Identical chromosomes (same cells, levels and weight) are duplicates."""

    def _do(self, pop, other, is_duplicate):
        seen = set() if other is None else {ind.X[0].key for ind in other}
        for i, ind in enumerate(pop):
            key = ind.X[0].key
            if key in seen:
                is_duplicate[i] = True
            else:
                seen.add(key)
        return is_duplicate
