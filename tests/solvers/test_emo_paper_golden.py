"""``--operators paper`` (the default) writes byte for byte what the code wrote before the flyover
operator set existed: the files in tests/data were written by commit a4c0929 with the commands
below, on a generated 16x16 instance with 8 levels, 700 evaluations, seed 5."""

from __future__ import annotations

import pytest

from flyover.cli import main
from flyover.instances.generator import generate
from flyover.instances.matfile import save
from tests.conftest import DATA

RUNS = [(algorithm, mode) for algorithm in ("nsga2", "nsga3", "spea2") for mode in ("three", "weighted")]


@pytest.fixture(scope="module")
def instance_file(tmp_path_factory):
    return save(generate(16, 1, 7, levels=8), tmp_path_factory.mktemp("golden") / "golden.mat")


@pytest.mark.parametrize("algorithm, mode", RUNS)
@pytest.mark.parametrize("operators", [None, "paper"])
def test_paper_operators_write_the_same_bytes_as_before(instance_file, tmp_path, algorithm, mode, operators):
    out = tmp_path / "front.json"
    args = [
        "solve",
        "--instance",
        str(instance_file),
        "--algorithm",
        algorithm,
        "--evaluations",
        "700",
        "--seed",
        "5",
        "--mode",
        mode,
        "--no-timing",
        "--quiet",
        "--out",
        str(out),
    ]
    assert main(args + ([] if operators is None else ["--operators", operators])) in (0, None)
    assert out.read_bytes() == (DATA / f"paper_{algorithm}_{mode}.json").read_bytes()
