"""`flyover instances ...` and the bad inputs of every command that reads a test case: one line
on stderr naming the file and the problem, exit status 2, no traceback, no output file."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest
import scipy.io

from flyover.cli import main
from flyover.instances import load, save
from flyover.instances.generator import generate
from flyover.solvers.paths import FlightPath
from tests.conftest import public_file

ROWS, COLS, LEVELS = 8, 10, 6
START, GOAL = (2, 2), (7, 9)  # 1-based; columns 1 and 10 are unused


def mat_fields(path):
    return {k: v for k, v in scipy.io.loadmat(path).items() if not k.startswith("__")}


def cell_1based(row, col):
    return row + ROWS * (col - 1)


@pytest.fixture
def base_file(tmp_path):
    """A valid small test case with fixed start and goal, as the dataset's .mat layout."""
    inst = generate((ROWS, COLS), 1, 0, levels=LEVELS)
    path = save(inst, tmp_path / "base.mat")
    fields = mat_fields(path)
    fields["Start"], fields["Goal"] = np.array([START]), np.array([GOAL])
    fields["NonUsedIDX"] = np.array([[cell_1based(r, c) for c in (1, COLS) for r in range(1, ROWS + 1)]])
    scipy.io.savemat(path, fields)
    load(path)  # valid
    return path


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def assert_one_line_error(code, out, err, *fragments):
    assert code == 2
    assert out == ""
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("flyover instances: error: ") or lines[0].startswith("flyover evaluate: error: ")
    assert "Traceback" not in err
    for fragment in fragments:
        assert fragment in lines[0], (fragment, lines[0])


def straight_path(inst) -> FlightPath:
    """Along the start row to the goal's column, then along that column; each cell at its
    obstacle level (always allowed)."""
    (sr, sc), (gr, gc) = inst.start, inst.goal
    cells = [inst.cell(sr, c) for c in range(sc, gc + inst.east, inst.east)]
    step = 1 if gr > sr else -1
    cells += [inst.cell(r, gc) for r in range(sr + step, gr + step, step)] if gr != sr else []
    levels = [inst.start_level] + [int(inst.obstacle[c]) for c in cells[1:]]
    return FlightPath(cells, levels)


# -- generate ---------------------------------------------------------------------------------


def test_generate_writes_the_generated_instance(capsys, tmp_path):
    out = tmp_path / "g.mat"
    code, stdout, err = run(capsys, "instances", "generate", "--size", 50, "--version", 2, "--seed", 7, "--out", out)
    assert code == 0 and err == "" and "wrote" in stdout
    loaded, expected = load(out), generate(50, 2, 7)
    for field in ("obstacle", "ceiling", "risk", "rho", "unused"):
        assert np.array_equal(getattr(loaded, field), getattr(expected, field))
    assert (loaded.start, loaded.goal, loaded.start_level) == (expected.start, expected.goal, expected.start_level)
    again = tmp_path / "again.mat"
    run(capsys, "instances", "generate", "--size", 50, "--version", 2, "--seed", 7, "--out", again)
    assert np.array_equal(load(again).risk, loaded.risk)


def test_generate_custom_grid_and_dataset_source(capsys, tmp_path):
    out = tmp_path / "small.mat"
    assert run(capsys, "instances", "generate", "--size", 4, "--cols", 9, "--levels", 5, "--out", out)[0] == 0
    assert load(out).shape == (4, 9) and load(out).n_levels == 5
    out = tmp_path / "t1.mat"
    assert run(capsys, "instances", "generate", "--size", 50, "--source", "dataset", "--out", out)[0] == 0
    assert np.array_equal(load(out).risk, generate(50, 1, source="dataset").risk)


@pytest.mark.parametrize(
    "args, fragment",
    [
        (["--size", 1], "at least 2 cells"),
        (["--size", 10, "--version", 0], "version"),
        (["--size", 10, "--levels", 1], "levels"),
        (["--size", 60, "--source", "dataset"], "dataset stream"),
        (["--size", 10, "--seed", -3], "seed"),
        (["--size", 100000], "--size must be from 1 to 1000 cells, got 100000"),
        (["--size", 10, "--cols", 5000], "--cols must be from 1 to 1000 cells"),
        (["--size", 10, "--levels", 9000], "--levels must be from 2 to 8866"),
        (["--size", 1000, "--levels", 500], "--levels give 1000000 cells at 500 levels, too large"),
    ],
)
def test_generate_bad_arguments(capsys, tmp_path, args, fragment):
    out = tmp_path / "x.mat"
    assert_one_line_error(*run(capsys, "instances", "generate", *args, "--out", out), fragment)
    assert list(tmp_path.iterdir()) == []


def test_generate_at_the_highest_level_count_has_no_warning(capsys, tmp_path, recwarn):
    out = tmp_path / "x.mat"
    code, _, err = run(capsys, "instances", "generate", "--size", 3, "--levels", 8866, "--out", out)
    assert code == 0 and err == "" and len(recwarn) == 0
    assert load(out).n_levels == 8866 and (load(out).rho > 0).all()


def test_generate_bad_output(capsys, tmp_path):
    assert_one_line_error(
        *run(capsys, "instances", "generate", "--size", 5, "--out", tmp_path / "x.txt"), "x.txt", ".mat"
    )
    (tmp_path / "d.mat").mkdir()
    assert_one_line_error(*run(capsys, "instances", "generate", "--size", 5, "--out", tmp_path / "d.mat"), "directory")


@pytest.mark.parametrize(
    "argv",
    [
        ["instances"],
        ["instances", "generate", "--size", "ten", "--out", "x.mat"],
        ["instances", "generate", "--size", "5"],
        ["instances", "info"],
    ],
)
def test_usage_errors_are_one_line(capsys, argv):
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    _, err = capsys.readouterr()
    assert exit_info.value.code == 2 and len(err.splitlines()) == 1 and "--help" in err


def test_help(capsys):
    for argv in (
        ["instances", "--help"],
        ["instances", "generate", "--help"],
        ["instances", "info", "--help"],
        ["instances", "show", "--help"],
    ):
        with pytest.raises(SystemExit) as exit_info:
            main(argv)
        assert exit_info.value.code == 0 and "usage" in capsys.readouterr().out


# -- info -------------------------------------------------------------------------------------


def test_info_text_and_json(capsys, base_file):
    code, out, _ = run(capsys, "instances", "info", base_file)
    assert code == 0 and f"{ROWS}x{COLS}" in out and "start (2, 2)" in out and "goal (7, 9)" in out
    assert "goal reachable: yes" in out
    code, out, _ = run(capsys, "instances", "info", base_file, "--json")
    summary = json.loads(out)
    inst = load(base_file)
    assert (summary["rows"], summary["cols"], summary["levels"]) == (ROWS, COLS, LEVELS)
    assert summary["start"] == list(START) and summary["goal"] == list(GOAL) and summary["goal_reachable"] is True
    assert summary["obstacle_share"] == float((inst.obstacle > 0).mean())
    assert sum(summary["stats"]["obstacle_hist"]) == int((inst.obstacle > 0).sum())


def test_info_public(capsys):
    code, out, _ = run(capsys, "instances", "info", public_file("TestCase1_1"), "--json")
    summary = json.loads(out)
    assert code == 0 and summary["start"] == [8, 48] and summary["goal"] == [45, 7] and summary["levels"] == 41


# -- show -------------------------------------------------------------------------------------


def test_show_draws_a_png_with_and_without_paths(capsys, tmp_path, base_file):
    inst = load(base_file)
    path_file = tmp_path / "p.json"
    path_file.write_text(json.dumps(straight_path(inst).to_json(inst)))
    front_file = tmp_path / "front.json"
    front_file.write_text(json.dumps({"solutions": [straight_path(inst).to_json(inst)] * 2}))
    for extra, name in (([], "plain.png"), (["--path", path_file], "path.png"), (["--path", front_file], "front.png")):
        code, out, err = run(capsys, "instances", "show", base_file, "--out", tmp_path / name, *extra)
        assert code == 0 and err == ""
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_show_bad_path_or_output_leaves_no_file(capsys, tmp_path, base_file):
    bad = tmp_path / "bad.json"
    bad.write_text('{"cells": [[1, 2]]}')
    before = set(tmp_path.iterdir())
    out = tmp_path / "fig.png"
    assert_one_line_error(
        *run(capsys, "instances", "show", base_file, "--out", out, "--path", bad), "bad.json", "levels"
    )
    outside = tmp_path / "outside.json"
    outside.write_text('{"cells": [[2, 2], [99, 3]], "levels": [1, 1]}')
    assert_one_line_error(*run(capsys, "instances", "show", base_file, "--out", out, "--path", outside), "outside")
    assert_one_line_error(*run(capsys, "instances", "show", base_file, "--out", tmp_path / "fig.gif"), ".png")
    huge = tmp_path / "huge.json"
    huge.write_text(f'{{"cells": [[2, 2], [{2**63}, 3]], "levels": [1, 1]}}')
    assert_one_line_error(
        *run(capsys, "instances", "show", base_file, "--out", out, "--path", huge),
        "huge.json",
        "outside the 64-bit integer range",
    )
    deep = tmp_path / "deep.json"
    deep.write_text("[" * 100_000 + "]" * 100_000)
    assert_one_line_error(
        *run(capsys, "instances", "show", base_file, "--out", out, "--path", deep), "deep.json", "nested too deeply"
    )
    assert set(tmp_path.iterdir()) == before | {outside, huge, deep}


# -- bad test-case files, through every command that reads one --------------------------------


def edit(fields, **changes):
    out = dict(fields)
    out.update(changes)
    return out


def bad_fields(base):
    """name -> (fields of a broken file, a fragment of the expected message)."""
    f = mat_fields(base)
    obs, ceil, risk = f["Vector_obs"].astype(np.int64), f["Maxallowed_Altitude"].astype(np.int64), f["risk_mat"]
    c = cell_1based(4, 5) - 1
    above = obs.copy()
    above[0, c] = ceil[0, c] + 1
    nan_risk, high_risk, low_risk = risk.copy(), risk.copy(), risk.copy()
    nan_risk[3, 2], high_risk[5, 0], low_risk[7, 4] = np.nan, 1.5, -0.1
    wall = [cell_1based(r, 5) for r in range(1, ROWS + 1)]  # a whole column between start and goal
    unused_start = [cell_1based(r, c) for c in (1, 2, COLS) for r in range(1, ROWS + 1)]
    missing = dict(f)
    del missing["risk_mat"]
    return {
        "missing field": (missing, "missing field risk_mat"),
        "short Vector_obs": (edit(f, Vector_obs=obs[:, :-1]), "Vector_obs"),
        "long Maxallowed_Altitude": (
            edit(f, Maxallowed_Altitude=np.hstack([ceil, ceil[:, :1]])),
            "Maxallowed_Altitude",
        ),
        "risk rows": (edit(f, risk_mat=risk[:-1]), "risk_mat"),
        "rho length": (edit(f, rho=f["rho"][:, :-1]), "risk_mat"),
        "start outside": (edit(f, Start=np.array([[ROWS + 1, 3]])), "Start (9, 3) is outside"),
        "goal outside": (edit(f, Goal=np.array([[0, 9]])), "Goal (0, 9) is outside"),
        "start unused": (edit(f, NonUsedIDX=np.array([unused_start])), "Start (2, 2) is in an unused column"),
        "obstacle above ceiling": (edit(f, Vector_obs=above), "above its ceiling"),
        "risk NaN": (edit(f, risk_mat=nan_risk), "risk"),
        "risk above 1": (edit(f, risk_mat=high_risk), "risk"),
        "risk below 0": (edit(f, risk_mat=low_risk), "risk"),
        "start equals goal": (edit(f, Goal=np.array([START])), "Start equals Goal"),
        "unreachable goal": (edit(f, NonUsedIDX=np.hstack([f["NonUsedIDX"], np.array([wall])])), "no path can reach"),
        "non-integer obstacle": (edit(f, Vector_obs=obs + 0.5), "whole numbers"),
    }


BAD_FILE_NAMES = [
    "missing field",
    "short Vector_obs",
    "long Maxallowed_Altitude",
    "risk rows",
    "rho length",
    "start outside",
    "goal outside",
    "start unused",
    "obstacle above ceiling",
    "risk NaN",
    "risk above 1",
    "risk below 0",
    "start equals goal",
    "unreachable goal",
    "non-integer obstacle",
]


def commands_reading(file, tmp_path):
    """Every command that loads a test case, each with the output file it would write."""
    path_json = tmp_path / "any.json"
    path_json.write_text('{"cells": [[2, 2], [2, 3]], "levels": [1, 1]}')
    return [
        (["instances", "info", file], None),
        (["instances", "info", file, "--json"], None),
        (["instances", "show", file, "--out", tmp_path / "fig.png"], tmp_path / "fig.png"),
        (["evaluate", "--instance", file, "--path", path_json], None),
    ]


def deny_reading(monkeypatch, file):
    """Make opening ``file`` fail as an unreadable file does, for a user (root) whom the mode bits
    do not stop."""
    import errno

    import flyover.instances.matfile as matfile

    def denied(path, *args, **kwargs):
        if os.path.samefile(path, file):
            raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), str(path))
        return open(path, *args, **kwargs)

    monkeypatch.setattr(matfile, "open", denied, raising=False)


def assert_every_command_refuses(capsys, tmp_path, file, *fragments):
    for argv, output in commands_reading(file, tmp_path):
        before = set(tmp_path.iterdir())
        assert_one_line_error(*run(capsys, *argv), str(file), *fragments)
        assert set(tmp_path.iterdir()) == before  # nothing written, no temporary left
        assert output is None or not output.exists()


@pytest.mark.parametrize("name", BAD_FILE_NAMES)
def test_bad_test_case_file(capsys, tmp_path, base_file, name):
    fields, fragment = bad_fields(base_file)[name]
    bad = tmp_path / "bad.mat"
    scipy.io.savemat(bad, fields)
    assert_every_command_refuses(capsys, tmp_path, bad, fragment)


def test_every_broken_file_is_tested(base_file):
    assert set(bad_fields(base_file)) == set(BAD_FILE_NAMES)


@pytest.mark.parametrize("kind", ["missing", "directory", "text", "empty", "truncated", "unreadable"])
def test_file_that_cannot_be_read(capsys, tmp_path, base_file, kind, monkeypatch):
    target = tmp_path / f"{kind}.mat"
    if kind == "directory":
        target.mkdir()
    elif kind == "text":
        target.write_text("Start = [1 2]\n")
    elif kind == "empty":
        target.write_bytes(b"")
    elif kind == "truncated":
        target.write_bytes(base_file.read_bytes()[:300])
    elif kind == "unreadable":
        target.write_bytes(base_file.read_bytes())
        target.chmod(0)
        if os.access(target, os.R_OK):  # root reads any file: refuse it as the system would anyone else
            deny_reading(monkeypatch, target)
    fragment = {
        "missing": "no such file",
        "directory": "directory",
        "unreadable": "cannot read",
        "truncated": "cannot read",
    }.get(kind, "not a MATLAB")
    assert_every_command_refuses(capsys, tmp_path, target, fragment)


# -- malformed path JSON for flyover evaluate ---------------------------------------------------


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("{not json", "not valid JSON"),
        ('{"cells": [[2, 2]]}', '"levels"'),
        ("[1, 2, 3]", '"cells"'),
        ('{"cells": [[2, 2, 1]], "levels": [1]}', "[row, col] pairs"),
        ('{"cells": [[2, 2]], "levels": [1.5]}', "whole numbers"),
        ('{"cells": [[2, "a"]], "levels": [1]}', "whole numbers"),
        ('{"solutions": {"cells": []}}', '"solutions" must be a list'),
        ('{"solutions": [{"cells": [[2, 2]]}]}', "solution 0"),
        (None, "no such file"),
    ],
)
def test_evaluate_malformed_path_json(capsys, tmp_path, base_file, text, fragment):
    path_json = tmp_path / "p.json"
    if text is not None:
        path_json.write_text(text)
    before = set(tmp_path.iterdir())
    assert_one_line_error(*run(capsys, "evaluate", "--instance", base_file, "--path", path_json), "p.json", fragment)
    assert set(tmp_path.iterdir()) == before


# -- once through a real process ----------------------------------------------------------------


def test_real_process(tmp_path, base_file):
    fields, _ = bad_fields(base_file)["obstacle above ceiling"]
    bad = tmp_path / "bad.mat"
    scipy.io.savemat(bad, fields)
    command = [sys.executable, "-m", "flyover", "instances", "info", str(bad)]
    done = subprocess.run(command, capture_output=True, text=True, timeout=120)
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr.count("\n") == 1 and "Traceback" not in done.stderr
    assert done.stderr.startswith(f"flyover instances: error: {bad}: cell (4, 5)")


def test_dataset_refuses_the_root_and_code_folders_before_writing(capsys, tmp_path):
    package = tmp_path / "code"
    package.mkdir()
    (package / "__init__.py").write_text("")
    for folder, words in [
        ("/", "the file system's root"),
        (package, "Python package"),
        (package / "x", "Python package"),
    ]:
        code, out, err = run(capsys, "instances", "dataset", "--out", folder)
        assert_one_line_error(code, out, err, words)
    assert sorted(p.name for p in package.iterdir()) == ["__init__.py"]
    assert not [name for name in os.listdir("/") if name.startswith("TestCase")]


def test_evaluate_summarises_a_path_with_many_violations(capsys, tmp_path, base_file):
    """A long path that jumps everywhere: the first violations listed, the rest counted."""
    from flyover.solvers.cli import MAX_VIOLATIONS

    instance = load(base_file)
    rows, cols = instance.shape
    cells = [[1 + (i * 7) % rows, 1 + (i * 5) % cols] for i in range(400)]  # 1-based, not adjacent
    path_json = tmp_path / "p.json"
    path_json.write_text(json.dumps({"cells": cells, "levels": [1] * len(cells)}))
    code, out, err = run(capsys, "evaluate", "--instance", base_file, "--path", path_json)
    (record,) = json.loads(out)
    assert code == 0 and not record["feasible"] and len(record["violations"]) == MAX_VIOLATIONS + 1
    assert record["violations"][-1].startswith("... and ") and record["violations"][-1].endswith(" more violations")
