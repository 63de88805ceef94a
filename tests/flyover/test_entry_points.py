"""The smaller refusals of the command line and the stage modules: one line and exit 2 where a
traceback, an unbounded run or a file that differs by its timing were."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from flyover.cli import main
from flyover.instances import save
from tests.conftest import tiny_instance

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def tiny_file(tmp_path_factory):
    return save(tiny_instance(5, 4, 4, levels=4), tmp_path_factory.mktemp("entry") / "tiny.mat")


def one_line(capsys, argv, *fragments):
    assert main([str(a) for a in argv]) == 2
    out, err = capsys.readouterr()
    assert out == "" and len(err.splitlines()) == 1 and "Traceback" not in err, err
    for fragment in fragments:
        assert fragment in err, (fragment, err)


def test_show_refuses_a_path_whose_cells_and_levels_differ(capsys, tmp_path, tiny_file):
    path = tmp_path / "p.json"
    path.write_text('{"cells": [[1, 1], [1, 2], [1, 3]], "levels": [1, 1]}')
    one_line(
        capsys,
        ["instances", "show", tiny_file, "--out", tmp_path / "f.png", "--path", path],
        str(path),
        "3 cells but 2 levels",
    )
    assert not (tmp_path / "f.png").exists()


@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["exact", "--method", "supported", "--n-weights", "99999999999"], "--n-weights must be between 1 and"),
        (["demo", "--paths", "100000000"], "--paths must be between 1 and"),
    ],
)
def test_unbounded_sizes_are_refused(capsys, tmp_path, tiny_file, argv, fragment):
    where = ["--instance", tiny_file] + (
        ["--out", tmp_path / "x.json"] if argv[0] == "exact" else ["--out-dir", tmp_path / "demo"]
    )
    one_line(capsys, argv + where, fragment)


@pytest.mark.parametrize("method", ["front", "supported"])
def test_exact_without_timing_is_byte_identical(tmp_path, tiny_file, method):
    outs = [tmp_path / f"{method}{i}.json" for i in (1, 2)]
    for out in outs:
        assert (
            main(
                [
                    "exact",
                    "--instance",
                    str(tiny_file),
                    "--method",
                    method,
                    "--n-weights",
                    "7",
                    "--no-timing",
                    "--out",
                    str(out),
                    "--quiet",
                ]
            )
            == 0
        )
    assert outs[0].read_bytes() == outs[1].read_bytes()
    front = json.loads(outs[0].read_text())
    assert front["seconds"] is None and all(v is None for k, v in front.get("stats", {}).items() if "seconds" in k)
    from flyover.solvers.exact.front import read_front

    assert len(read_front(outs[0]).points) == len(front["solutions"])  # still a front file


def test_a_stage_without_its_inputs_is_one_line(tmp_path):
    """``python -m flyover.pipeline.stages.tune nsga2`` before the instances and reference stages."""
    (tmp_path / "params.yaml").write_text((REPO / "params.yaml").read_text())
    done = subprocess.run(
        [sys.executable, "-m", "flyover.pipeline.stages.tune", "nsga2"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
        env=dict(os.environ, PYTHONPATH=""),
    )
    assert done.returncode == 2 and done.stdout == "", done.stderr
    assert done.stderr.splitlines() == [
        "tune: error: data/instances/index.json: no such file (run the stage that writes it)"
    ]
