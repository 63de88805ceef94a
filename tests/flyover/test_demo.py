"""The newcomer's first command: it runs, every printed walk is feasible, and it draws."""

import json

import pytest

from flyover.cli import main
from flyover.instances import load
from flyover.solvers.objectives import Objectives, violations
from flyover.solvers.paths import read_paths
from tests.conftest import public_file


def test_demo_on_a_public_file(tmp_path, capsys):
    file = public_file("TestCase1_1")
    assert main(["demo", "--instance", str(file), "--paths", "3", "--out-dir", str(tmp_path)]) == 0
    printed = capsys.readouterr().out
    assert printed.count("(feasible)") == 3 and "INFEASIBLE" not in printed
    assert (tmp_path / "demo.png").stat().st_size > 10_000
    inst = load(file)
    parsed = read_paths(tmp_path / "demo-paths.json", inst)
    stored = json.loads((tmp_path / "demo-paths.json").read_text())["solutions"]
    paths = [p for p, _ in parsed]
    assert all(violations(inst, p) == [] for p in paths)
    values = Objectives(inst).evaluate(paths)
    assert [s["length"] for s in stored] == values[:, 0].tolist()


@pytest.mark.parametrize("seed", ["-1", str(2**32)])
def test_demo_refuses_a_seed_outside_the_generator_range(tmp_path, capsys, seed):
    out = tmp_path / "demo"
    assert main(["demo", "--seed", seed, "--out-dir", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert "--seed must be between 0 and 2**32 - 1" in err and "\n" not in err
    assert not out.exists()


def test_demo_with_a_missing_instance_leaves_no_output_folder(tmp_path, capsys):
    out = tmp_path / "new" / "demo"
    assert main(["demo", "--instance", str(tmp_path / "missing.mat"), "--out-dir", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert "missing.mat" in err and "\n" not in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    "argv",
    [[], ["demo"], ["instances"], ["instances", "generate"], ["evaluate"], ["exact"], ["solve"], ["tune"], ["plan"]],
)
def test_help_is_plain_text(capsys, argv):
    with pytest.raises(SystemExit) as exit_info:
        main([*argv, "--help"])
    out = capsys.readouterr().out
    assert exit_info.value.code == 0 and "usage:" in out
    assert "``" not in out and ":class:" not in out
