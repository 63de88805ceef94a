"""The paper's operators: shift cases of the crossover by hand, validity by hypothesis."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from flyover.core.errors import InputError
from flyover.instances.constants import DEFAULT, air_density_ratio
from flyover.instances.model import Instance, unused_columns
from flyover.solvers.emo.chromosome import Chromosome, MoveTable, as_X, draw_levels
from flyover.solvers.emo.counters import Counters
from flyover.solvers.emo.operators import (
    ChromosomeDuplicates,
    LevelMutation,
    RandomWalkSampling,
    ShiftCrossover,
    find_join,
    random_chromosome,
    random_walk,
)
from flyover.solvers.emo.problem import PathProblem
from flyover.solvers.objectives import violations
from tests.conftest import tiny_instance


def open_grid(rows=5, cols=4, levels=3, start=(2, 0), goal=(2, 3)) -> Instance:
    n = rows * cols
    return Instance(
        name="open",
        shape=(rows, cols),
        obstacle=np.zeros(n),
        ceiling=np.full(n, levels - 1),
        risk=np.full((n, levels), 0.5),
        rho=air_density_ratio(DEFAULT.altitudes(levels)),
        start=start,
        goal=goal,
        start_level=0,
        unused=unused_columns((rows, cols), start, goal),
    )


def cells_of(instance, row_cols):
    return np.array([instance.cell(r, c) for r, c in row_cols], dtype=np.int64)


def chromosome_of(instance, row_cols):
    cells = cells_of(instance, row_cols)
    return Chromosome(cells, np.zeros(len(cells), dtype=np.int64), 0.25)


# -- crossover: the shift cases by hand (5 x 4 open grid, Start (2, 0), Goal (2, 3), 0-based) ---


@pytest.fixture(scope="module")
def grid():
    instance = open_grid()
    return instance, MoveTable.build(instance)


@pytest.mark.parametrize(
    "head, tail, cut, child, kind",
    [
        # plain cut: (2, 1) -> (1, 2) is a north-east move
        ([(2, 0), (2, 1), (2, 2), (2, 3)], [(2, 0), (1, 1), (1, 2), (2, 3)], 1, [(2, 0), (2, 1), (1, 2), (2, 3)], None),
        # (2, 1) -> (0, 1) is no move; shifting the tail parent's cut by one: (2, 1) -> (1, 2)
        (
            [(2, 0), (2, 1), (3, 2), (2, 3)],
            [(2, 0), (1, 1), (0, 1), (1, 2), (2, 3)],
            1,
            [(2, 0), (2, 1), (1, 2), (2, 3)],
            "one",
        ),
        # (3, 1) -> (1, 2) and (3, 1) -> (2, 3) are no moves; shifting the head parent's cut: (2, 2) -> (1, 2)
        (
            [(2, 0), (3, 1), (2, 2), (2, 3)],
            [(2, 0), (2, 1), (1, 2), (2, 3)],
            1,
            [(2, 0), (3, 1), (2, 2), (1, 2), (2, 3)],
            "one",
        ),
        # one parent's shift never joins at s = 1, both cuts shifted do: (2, 2) -> (3, 3)
        (
            [(2, 0), (1, 1), (2, 2), (2, 3)],
            [(2, 0), (3, 1), (4, 2), (3, 3), (2, 3)],
            1,
            [(2, 0), (1, 1), (2, 2), (3, 3), (2, 3)],
            "both",
        ),
        # (1, 1) -> (2, 1) is a move but the tail passes (1, 1) again; so does the both-shift at s = 1;
        # the tail shift at s = 2 joins (1, 1) -> (1, 2) without repeating a cell
        (
            [(2, 0), (1, 1), (2, 1), (3, 1), (3, 2), (2, 3)],
            [(2, 0), (3, 1), (2, 1), (1, 1), (1, 2), (2, 3)],
            1,
            [(2, 0), (1, 1), (1, 2), (2, 3)],
            "one",
        ),
    ],
)
def test_crossover_reproduces_the_shift_cases(grid, head, tail, cut, child, kind):
    instance, table = grid
    a, b = chromosome_of(instance, head), chromosome_of(instance, tail)
    i, j, found = find_join(table, a.cells, b.cells, cut)
    assert found == kind
    got = np.concatenate([a.cells[: i + 1], b.cells[j:]])
    assert got.tolist() == cells_of(instance, child).tolist()
    assert violations(instance, chromosome_of(instance, child).path) == []


def test_crossover_without_a_join_returns_the_head_parent(grid):
    instance, table = grid
    a = chromosome_of(instance, [(2, 0), (1, 1), (0, 2), (0, 3), (1, 3), (2, 3)])
    b = chromosome_of(instance, [(2, 0), (3, 0), (4, 0), (4, 1), (4, 2), (3, 2), (2, 3)])
    assert find_join(table, a.cells, b.cells, 3) is None
    problem = PathProblem(instance)
    counters = problem.counters
    crossover = ShiftCrossover(cr=1.0)
    rng = np.random.default_rng(0)
    X = np.empty((2, 1, 1), dtype=object)
    X[0, 0, 0], X[1, 0, 0] = a, b
    out = crossover._do(problem, X, random_state=rng)
    replay = np.random.default_rng(0)  # the operator's draws: the crossing test, then the cut
    replay.random(1)
    cut = int(replay.integers(1, min(len(a.cells), len(b.cells)) - 1))
    joins = [find_join(table, a.cells, b.cells, cut), find_join(table, b.cells, a.cells, cut)]
    assert joins[0] is None  # the case this test is about: A's head finds no join in B's tail
    assert counters.crossovers == 2
    assert counters.crossover_failed == sum(join is None for join in joins)
    assert counters.crossover_shift_one == sum(join is not None and join[2] == "one" for join in joins)
    assert counters.crossover_shift_both == sum(join is not None and join[2] == "both" for join in joins)
    for child, head, join in zip(out[:, 0, 0], (a, b), joins, strict=True):
        if join is None:  # no join: the child is its head parent itself
            assert child is head
        assert violations(instance, child.path) == []


def test_children_take_the_weight_of_their_head_parent(grid):
    instance, table = grid
    a = Chromosome(cells_of(instance, [(2, 0), (2, 1), (2, 2), (2, 3)]), np.zeros(4, np.int64), 0.1)
    b = Chromosome(cells_of(instance, [(2, 0), (1, 1), (1, 2), (2, 3)]), np.ones(4, np.int64) * 2, 0.9)
    b.levels[0] = 0
    X = np.empty((2, 1, 1), dtype=object)
    X[0, 0, 0], X[1, 0, 0] = a, b
    out = ShiftCrossover(cr=1.0)._do(PathProblem(instance), X, random_state=np.random.default_rng(1))
    first, second = out[0, 0, 0], out[1, 0, 0]
    assert first.weight == 0.1 and second.weight == 0.9
    assert first.cells[1] == a.cells[1] and second.cells[1] == b.cells[1]
    assert first.levels[-1] == 2 and second.levels[-1] == 0  # levels travel with their cells


# -- the level rule -----------------------------------------------------------------------


@pytest.mark.parametrize("previous, kept", [(3, 3), (7, 5), (0, 1)])
def test_level_rule_draws_the_three_rules_equally(previous, kept):
    """Cell with obstacle 1, ceiling 5: P(obstacle) = 1/3 + 1/15, P(kept previous, clipped into
    [1, 5]) = 1/3 + 1/15, every other allowed level 1/15 (rules a, b, c equally likely)."""
    n, levels = 2, 8
    instance = Instance(
        name="rule",
        shape=(1, 2),
        obstacle=[0, 1],
        ceiling=[7, 5],
        risk=np.full((n, levels), 0.5),
        rho=air_density_ratio(DEFAULT.altitudes(levels)),
        start=(0, 0),
        goal=(0, 1),
        start_level=previous,
        unused=np.zeros(n, bool),
    )
    table = MoveTable.build(instance)
    rng = np.random.default_rng(7)
    draws = np.array(
        [draw_levels(table, np.array([0, 1]), np.array([previous, 0]), np.array([1]), rng)[1] for _ in range(30000)]
    )
    freq = np.bincount(draws, minlength=levels) / len(draws)
    expected = np.zeros(levels)
    expected[1:6] = 1 / 15
    expected[1] += 1 / 3
    expected[kept] += 1 / 3
    assert np.abs(freq - expected).max() < 0.015


# -- validity on generated instances (hypothesis) ------------------------------------------

instances = st.builds(
    lambda seed, rows, cols, levels, share: tiny_instance(seed, rows, cols, levels, share),
    st.integers(0, 10_000),
    st.integers(2, 7),
    st.integers(2, 7),
    st.integers(2, 6),
    st.sampled_from([0.0, 0.3, 0.7]),
)
SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(instances, st.integers(0, 2**32 - 1))
def test_random_walks_always_validate(instance, seed):
    table, rng, counters = MoveTable.build(instance), np.random.default_rng(seed), Counters()
    for _ in range(5):
        x = random_chromosome(table, rng, counters)
        assert violations(instance, x.path) == []
        assert 0.0 <= x.weight <= 1.0
    assert counters.walks == 5 + counters.dead_end_walks


@SETTINGS
@given(instances, st.integers(0, 2**32 - 1), st.floats(0.0, 1.0))
def test_crossover_children_always_validate(instance, seed, cr):
    problem, rng = PathProblem(instance), np.random.default_rng(seed)
    table, counters = problem.table, problem.counters
    parents = [random_chromosome(table, rng) for _ in range(8)]
    X = np.empty((2, 4, 1), dtype=object)
    for k in range(4):
        X[0, k, 0], X[1, k, 0] = parents[2 * k], parents[2 * k + 1]
    out = ShiftCrossover(cr)._do(problem, X, random_state=rng)
    assert out.shape == (2, 4, 1)
    for child in out.reshape(-1):
        assert violations(instance, child.path) == []
    shifted = counters.crossover_shift_one + counters.crossover_shift_both
    assert counters.crossover_failed + shifted <= counters.crossovers


@SETTINGS
@given(
    instances, st.integers(0, 2**32 - 1), st.floats(0.0, 1.0), st.one_of(st.none(), st.floats(0.0, 1.0)), st.booleans()
)
def test_mutation_keeps_cells_and_validity(instance, seed, mp, mu, weighted):
    problem, rng = PathProblem(instance, mode="weighted" if weighted else "three"), np.random.default_rng(seed)
    table, counters = problem.table, problem.counters
    parents = [random_chromosome(table, rng) for _ in range(6)]
    before = [(x.cells.copy(), x.levels.copy(), x.weight) for x in parents]
    out = LevelMutation(mp, mu)._do(problem, as_X(parents), random_state=rng)
    for child, parent, (cells, levels, weight) in zip(out[:, 0], parents, before):
        assert np.array_equal(child.cells, cells)
        assert np.array_equal(parent.levels, levels) and parent.weight == weight  # parents untouched
        assert child.levels[0] == instance.start_level
        assert violations(instance, child.path) == []
        assert weighted or child.weight == weight
    if mp == 0.0:
        assert counters.mutated_offspring == 0


def test_mutation_rate_counts_genes():
    instance = tiny_instance(3, rows=6, cols=8, levels=5)
    problem, rng = PathProblem(instance), np.random.default_rng(0)
    table, counters = problem.table, problem.counters
    parents = [random_chromosome(table, rng) for _ in range(200)]
    LevelMutation(1.0, 0.5)._do(problem, as_X(parents), random_state=rng)
    genes = sum(len(x.cells) - 1 for x in parents)
    assert counters.mutated_offspring == 200
    assert abs(counters.mutated_genes / genes - 0.5) < 0.05


def test_sampling_and_duplicates_are_pymoo_operators():
    from pymoo.core.population import Population

    instance = tiny_instance(5, rows=4, cols=3, levels=2)
    pop = RandomWalkSampling().do(PathProblem(instance), 40, random_state=np.random.default_rng(2))
    assert len(pop) == 40
    twice = Population.merge(pop, Population.new("X", pop.get("X")))
    unique = ChromosomeDuplicates().do(twice)
    keys = {ind.X[0].key for ind in pop}
    assert len(unique) == len(keys) <= 40


def test_random_walk_gives_up_after_the_retry_cap():
    from flyover.solvers.emo.operators import WalkError

    instance = open_grid(rows=3, cols=2, start=(1, 0), goal=(0, 1))
    table = MoveTable.build(instance)
    with pytest.raises(WalkError, match=f"instance {instance.name}: none of 0 random walks") as caught:
        random_walk(table, np.random.default_rng(0), max_attempts=0)
    assert isinstance(caught.value, InputError) and "\n" not in str(caught.value)


def test_solve_command_reports_a_walk_that_never_arrives_in_one_line(tmp_path, capsys, monkeypatch):
    import dataclasses

    from flyover.cli import main
    from flyover.instances.matfile import save

    instance = open_grid(rows=3, cols=3, start=(1, 0), goal=(1, 2))
    save(instance, tmp_path / "grid.mat")
    build = MoveTable.build

    def start_is_a_dead_end(inst):  # every walk stops at once
        table = build(inst)
        lists = list(table.successor_lists)
        lists[inst.start_cell] = []
        return dataclasses.replace(table, successor_lists=tuple(lists))

    monkeypatch.setattr(MoveTable, "build", staticmethod(start_is_a_dead_end))
    out = tmp_path / "out.json"
    code = main(
        [
            "solve",
            "--instance",
            str(tmp_path / "grid.mat"),
            "--algorithm",
            "nsga2",
            "--evaluations",
            "8",
            "--seed",
            "0",
            "--pop",
            "4",
            "--quiet",
            "--out",
            str(out),
        ]
    )
    err = capsys.readouterr().err.strip()
    assert code == 2 and "\n" not in err and "Traceback" not in err
    assert "instance grid: none of 1000 random walks" in err and not out.exists()  # named after its file


def _numpy_draw_levels(table, cells, levels, genes, rng):
    """The level rule as whole-array numpy expressions and a loop over the kept genes (its former form)."""
    out = levels.copy()
    if len(genes) == 0:
        return out
    lo, hi = table.low[cells[genes]], table.high[cells[genes]]
    rule = rng.integers(0, 3, len(genes))
    uniform = lo + np.floor(rng.random(len(genes)) * (hi - lo + 1)).astype(np.int64)
    out[genes] = np.where(rule == 0, lo, uniform)
    for i in np.flatnonzero(rule == 1).tolist():
        t = genes[i]
        out[t] = min(max(out[t - 1], lo[i]), hi[i])
    return out


def test_the_level_rule_kernel_draws_what_the_numpy_form_drew(t1):
    """Same stream, same levels, and the generator left in the same state."""
    from flyover.solvers.emo.operators import random_chromosome

    table = MoveTable.build(t1)
    rng = np.random.default_rng(5)
    for _ in range(200):
        x = random_chromosome(table, rng)
        genes = 1 + np.flatnonzero(rng.random(len(x.cells) - 1) < rng.random())
        seed = int(rng.integers(1 << 30))
        a, b = np.random.default_rng(seed), np.random.default_rng(seed)
        assert np.array_equal(
            draw_levels(table, x.cells, x.levels, genes, a), _numpy_draw_levels(table, x.cells, x.levels, genes, b)
        )
        assert a.random() == b.random()
