"""The validator (SPEC §2) names every way a path breaks the model, and only those."""

import json

import numpy as np
import pytest

from flyover.cli import main
from flyover.instances.model import MOVES
from flyover.solvers.exact.dijkstra import single_objective_optima
from flyover.solvers.objectives import violations
from flyover.solvers.paths import FlightPath


@pytest.fixture(scope="module")
def shortest(t1):
    return single_objective_optima(t1)[0].path


def _replace(path, t, cell=None, level=None):
    cells, levels = path.cells.copy(), path.levels.copy()
    if cell is not None:
        cells[t] = cell
    if level is not None:
        levels[t] = level
    return FlightPath(cells, levels)


def test_a_feasible_path_has_no_violation(t1, shortest):
    assert violations(t1, shortest) == []


def test_wrong_start_goal_and_start_level(t1, shortest):
    cells, levels = shortest.cells, shortest.levels
    assert any("not at Start" in v for v in violations(t1, FlightPath(cells[1:], levels[1:])))
    assert any("not at Goal" in v for v in violations(t1, FlightPath(cells[:-1], levels[:-1])))
    assert any("not at StartAltitude" in v for v in violations(t1, _replace(shortest, 0, level=levels[0] + 1)))


def test_a_step_that_is_not_one_of_the_moves(t1, shortest):
    jumped = FlightPath(np.delete(shortest.cells, 2), np.delete(shortest.levels, 2))
    found = violations(t1, jumped)
    assert any("step 1:" in v and "is not one of the 5 moves" in v for v in found)
    west = _replace(shortest, 1, cell=t1.cell(t1.start[0], t1.start[1] - t1.east))
    assert any("is not one of the 5 moves" in v for v in violations(t1, west))


def test_a_repeated_cell(t1, shortest):
    c = int(shortest.cells[1])
    row, col = t1.row_col(c)
    # go north and come back south: both steps are moves, the cell repeats
    north = t1.cell(row + MOVES[0][0], col)
    cells = np.concatenate([shortest.cells[:2], [north, c], shortest.cells[2:]])
    levels = np.concatenate([shortest.levels[:2], [t1.ceiling[north]] * 1, [shortest.levels[1]], shortest.levels[2:]])
    assert any("repeats cell 1" in v for v in violations(t1, FlightPath(cells, levels)))


def test_an_unused_column(t1):
    unused = int(np.flatnonzero(t1.unused)[0])
    path = FlightPath([t1.start_cell, unused, t1.goal_cell], [t1.start_level, 0, 0])
    assert any("is in an unused column" in v for v in violations(t1, path))


def test_levels_below_the_obstacle_above_the_ceiling_and_off_the_grid(t1, shortest):
    t = next(t for t in range(1, len(shortest)) if t1.obstacle[shortest.cells[t]] > 0)
    c = shortest.cells[t]
    assert any(
        f"below the obstacle level {t1.obstacle[c] + 1}" in v
        for v in violations(t1, _replace(shortest, t, level=t1.obstacle[c] - 1))
    )
    t = next(t for t in range(1, len(shortest)) if t1.ceiling[shortest.cells[t]] < t1.n_levels - 1)
    c = shortest.cells[t]
    assert any(
        f"above the ceiling {t1.ceiling[c] + 1}" in v
        for v in violations(t1, _replace(shortest, t, level=t1.ceiling[c] + 1))
    )
    assert any("outside 1..41" in v for v in violations(t1, _replace(shortest, 2, level=41)))


def test_cells_and_levels_of_different_length(t1, shortest):
    assert violations(t1, FlightPath(shortest.cells, shortest.levels[:-1])) == [
        f"{len(shortest)} cells but {len(shortest) - 1} levels"
    ]


def test_flyover_evaluate_reports_the_violation(t1, shortest, tmp_path, capsys):
    from tests.conftest import public_file

    t = next(t for t in range(1, len(shortest)) if t1.obstacle[shortest.cells[t]] > 0)
    broken = _replace(shortest, t, level=t1.obstacle[shortest.cells[t]] - 1)
    file = tmp_path / "p.json"
    file.write_text(json.dumps({"solutions": [shortest.to_json(t1), broken.to_json(t1)]}))
    assert main(["evaluate", "--instance", str(public_file("TestCase1_1")), "--path", str(file)]) == 0
    good, bad = json.loads(capsys.readouterr().out)
    assert good["feasible"] and good["violations"] == []
    assert not bad["feasible"] and len(bad["violations"]) == 1 and "below the obstacle" in bad["violations"][0]
    assert bad["length"] is not None


@pytest.mark.parametrize(
    "command",
    [
        ["demo", "--out-dir", "{blocked}"],
        ["instances", "generate", "--size", "10", "--out", "{blocked}/x.mat"],
        ["evaluate", "--instance", "{mat}", "--path", "{dir}"],
    ],
)
def test_unwritable_or_unreadable_places_are_one_line_errors(command, tmp_path, capsys):
    from tests.conftest import public_file

    blocked = tmp_path / "a-file"
    blocked.write_text("")
    args = [a.format(blocked=blocked, mat=public_file("TestCase1_1"), dir=tmp_path) for a in command]
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "error:" in err


@pytest.mark.parametrize(
    "text, words",
    [
        (f'{{"cells": [[1, 1], [{2**64}, 2]], "levels": [1, 1]}}', f'"cells" holds {2**64}, outside the 64-bit'),
        (f'{{"cells": [[1, 1], [1, 2]], "levels": [1, {2**63}]}}', f'"levels" holds {2**63}, outside the 64-bit'),
        ("[" * 100_000 + "]" * 100_000, "not a JSON file (nested too deeply)"),
    ],
)
def test_a_path_file_beyond_what_is_read_is_a_one_line_error(text, words, tmp_path, capsys):
    from tests.conftest import public_file

    file = tmp_path / "p.json"
    file.write_text(text)
    assert main(["evaluate", "--instance", str(public_file("TestCase1_1")), "--path", str(file)]) == 2
    out, err = capsys.readouterr()
    assert out == "" and len(err.strip().splitlines()) == 1 and words in err and str(file) in err
