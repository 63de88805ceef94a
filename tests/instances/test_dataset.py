"""The published dataset rebuilt from its random stream and the committed facts: equal to the
published files where they are at hand, valid and self-consistent where they are not; the
start/goal rule fitted to the published files; the reconstructed T3-T5 files."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from flyover.instances import dataset, load
from flyover.instances.constants import DEFAULT, air_density_ratio
from flyover.instances.generator import DATASET_MODEL, DATASET_START_CORNER, PAPER_VERSIONS, edge_band, generate
from flyover.instances.matfile import save
from flyover.instances.published import PUBLISHED
from tests.conftest import public_file

PUBLISHED_NAMES = list(PUBLISHED)


def assert_equal_with_rho_to_one_ulp(rebuilt, published):
    rho_gap = np.abs(rebuilt.rho - published.rho)
    assert np.all(rho_gap <= np.spacing(np.abs(published.rho))), rho_gap.max()
    assert replace(rebuilt, rho=published.rho) == published
    assert rebuilt.rho.tobytes() == published.rho.tobytes()  # the committed row is the published one, bit for bit


# -- against the published files, where they are at hand --------------------------------------


@pytest.mark.parametrize("name", PUBLISHED_NAMES)
def test_rebuilt_file_loads_equal_to_the_published_one(name, tmp_path):
    published = load(public_file(name))
    rebuilt = load(save(dataset.rebuild(name), tmp_path / f"{name}.mat"))
    assert_equal_with_rho_to_one_ulp(rebuilt, published)


def test_exact_fronts_of_rebuilt_and_published_testcase1_1_are_identical(tmp_path):
    from flyover.solvers.exact.pareto import pareto_front

    objectives = ("length", "energy", "risk")
    published = pareto_front(load(public_file("TestCase1_1")), objectives)
    rebuilt = pareto_front(load(save(dataset.rebuild("TestCase1_1"), tmp_path / "TestCase1_1.mat")), objectives)
    assert published.exact and rebuilt.exact and len(published.solutions) > 1
    np.testing.assert_array_equal(rebuilt.points(), published.points())
    for ours, theirs in zip(rebuilt.solutions, published.solutions):
        assert ours.path == theirs.path


# -- without the published files ---------------------------------------------------------------


@pytest.mark.parametrize("name", PUBLISHED_NAMES)
def test_rebuilt_file_is_valid_and_holds_the_committed_facts(name, tmp_path):
    fact = PUBLISHED[name]
    rebuilt = load(save(dataset.rebuild(name), tmp_path / f"{name}.mat"))  # the loader validates
    assert rebuilt.name == name and rebuilt.shape == (fact.size, fact.size) and rebuilt.n_levels == 41
    assert rebuilt.start == (fact.start[0] - 1, fact.start[1] - 1)
    assert rebuilt.goal == (fact.goal[0] - 1, fact.goal[1] - 1)
    assert rebuilt.start_level == fact.start_altitude - 1 and rebuilt.goal_reachable()
    stream = generate(fact.size, fact.version, source="dataset")
    for field in ("obstacle", "ceiling", "risk"):
        np.testing.assert_array_equal(getattr(rebuilt, field), getattr(stream, field), err_msg=field)
    lo, hi = sorted((rebuilt.start[1], rebuilt.goal[1]))
    assert rebuilt.unused.sum() == fact.size * (fact.size - (hi - lo + 1))


def test_committed_rho_is_eq_2_to_one_ulp_but_not_to_the_bit():
    committed = dataset.published_rho()
    formula = air_density_ratio(DEFAULT.altitudes(committed.size))
    gap = np.abs(committed - formula)
    assert np.all(gap <= np.spacing(committed)) and np.count_nonzero(gap) > 0


def test_dataset_command_writes_every_published_file(tmp_path, capsys):
    from flyover.cli import main

    out = tmp_path / "dataset"
    assert main(["instances", "dataset", "--out", str(out)]) in (0, None)
    assert sorted(f.stem for f in out.glob("*.mat")) == sorted(PUBLISHED_NAMES)
    for name in PUBLISHED_NAMES:
        assert load(out / f"{name}.mat") == dataset.rebuild(name)
    assert "TestCase2_4.mat" in capsys.readouterr().out


def test_dataset_command_writes_into_an_existing_folder_and_again(tmp_path, capsys):
    from flyover.cli import main

    out = tmp_path / "dataset"
    out.mkdir()
    for _ in range(2):  # an empty folder, then its own earlier output
        assert main(["instances", "dataset", "--out", str(out)]) in (0, None), capsys.readouterr().err
    assert sorted(f.stem for f in out.glob("*.mat")) == sorted(PUBLISHED_NAMES)
    assert load(out / "TestCase1_1.mat") == dataset.rebuild("TestCase1_1")


def test_dataset_command_refuses_a_file_as_folder(tmp_path, capsys):
    from flyover.cli import main

    out = tmp_path / "a_file"
    out.write_text("x")
    assert main(["instances", "dataset", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(out) in err[0] and "folder" in err[0]
    assert out.read_text() == "x"


# -- the start/goal rule and the reconstructed files -------------------------------------------


def corner_of(start, side):
    return (start[0] < side / 2, start[1] < side / 2)


def test_published_files_follow_the_start_goal_rule():
    for fact in PUBLISHED.values():
        start = (fact.start[0] - 1, fact.start[1] - 1)
        goal = (fact.goal[0] - 1, fact.goal[1] - 1)
        assert corner_of(start, fact.size) == DATASET_START_CORNER[fact.version]
        assert corner_of(goal, fact.size) == tuple(not low for low in DATASET_START_CORNER[fact.version])
        band = edge_band(fact.size, DATASET_MODEL.corner_band)
        for coordinate in start + goal:
            assert min(coordinate, fact.size - 1 - coordinate) < band


@pytest.mark.parametrize("size", [150])
def test_reconstructed_files_follow_the_rule_and_are_marked(size, tmp_path):
    band = edge_band(size, DATASET_MODEL.corner_band)
    for version in PAPER_VERSIONS:
        instance = dataset.reconstructed(size, version)
        assert dataset.is_reconstructed(instance.name) and instance.name == f"TestCase3_{version}_reconstructed"
        assert corner_of(instance.start, size) == DATASET_START_CORNER[version]
        assert all(min(c, size - 1 - c) < band for c in instance.start + instance.goal)
        np.testing.assert_array_equal(instance.rho, dataset.published_rho())
        stream = generate(size, version, source="dataset")
        np.testing.assert_array_equal(instance.obstacle, stream.obstacle)
    again = dataset.reconstructed(size, 1)
    assert load(save(again, tmp_path / f"{again.name}.mat")) == dataset.reconstructed(size, 1)


def test_reconstructed_refuses_published_or_unknown_sizes():
    from flyover.core.errors import InputError

    for size, version in ((50, 1), (150, 5), (120, 1)):
        with pytest.raises(InputError):
            dataset.reconstructed(size, version)
    with pytest.raises(InputError):
        dataset.rebuild("TestCase3_1")
