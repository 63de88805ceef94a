"""One rule per setting, used by every reader: what a later stage or the tuner would refuse, the
up-front check refuses (naming params.yaml), and ``flyover tune --params`` reads the file as the
study does (profile overrides included)."""

import copy
from pathlib import Path

import pytest
import yaml

from flyover.cli import main
from flyover.core.errors import InputError
from flyover.instances.generator import generate
from flyover.instances.matfile import save
from flyover.pipeline.params import parse
from flyover.tuning.space import OBJECTIVE_SETS, check_objectives
from flyover.tuning.tuner import TuningSettings, check_settings

RAW = yaml.safe_load((Path(__file__).resolve().parents[2] / "params.yaml").read_text())


def edited(**tuning):
    raw = copy.deepcopy(RAW)
    raw["profiles"]["quick"]["tuning"].update(tuning)
    return raw


@pytest.mark.parametrize("objectives", [["igd+"], ["count"], ["hv", "count"], ["igd+", "hv", "count"], [], "hv"])
def test_objectives_the_tuner_refuses_are_refused_up_front(objectives, tmp_path):
    with pytest.raises(InputError, match="tuning.objectives: ") as error:
        parse(edited(objectives=objectives))
    assert "\n" not in str(error.value)
    settings = TuningSettings(
        algorithm="nsga2",
        instances=(str(tmp_path / "a.mat"),),
        evaluations=400,
        run_dir=str(tmp_path / "run"),
        objectives=tuple(objectives),
    )
    with pytest.raises(InputError, match="objectives must be"):
        check_settings(settings)


@pytest.mark.parametrize("objectives", [list(names) for names in OBJECTIVE_SETS])
def test_objectives_the_tuner_takes_pass_up_front(objectives):
    assert parse(edited(objectives=objectives)).tuning.objectives == check_objectives(objectives)


@pytest.mark.parametrize("sizes, fragment", [([5000], "too large"), ([2], "sizes[0]")])
def test_generated_sizes_the_generator_refuses_are_refused_up_front(sizes, fragment):
    raw = copy.deepcopy(RAW)
    raw["profiles"]["quick"]["instances"]["generated"]["sizes"] = sizes
    with pytest.raises(InputError, match="instances.generated") as error:
        parse(raw)
    assert fragment in str(error.value)


def test_the_plan_refuses_the_objectives_before_any_work(tmp_path, monkeypatch, capsys):
    raw = edited(objectives=["igd+"])
    (tmp_path / "params.yaml").write_text(yaml.safe_dump(raw))
    (tmp_path / "dvc.yaml").write_text((Path(__file__).resolve().parents[2] / "dvc.yaml").read_text())
    monkeypatch.chdir(tmp_path)
    assert main(["plan"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "params.yaml: tuning.objectives: objectives must be" in err, err


# -- flyover tune --params: the same reader ------------------------------------------------------


@pytest.fixture(scope="module")
def instance(tmp_path_factory):
    return str(save(generate(10, 1, seed=11, levels=6), tmp_path_factory.mktemp("train") / "train.mat"))


def tune_error(capsys, instance, tmp_path, *extra):
    argv = [
        "tune",
        "--algorithm",
        "nsga2",
        "--instances",
        instance,
        "--evaluations",
        "300",
        "--workers",
        "1",
        "--out",
        str(tmp_path / "t.json"),
        *extra,
    ]
    assert main(argv) == 2
    out, err = capsys.readouterr()
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert not (tmp_path / "t.json").exists() and not (tmp_path / "t.run").exists()
    return err


def test_tune_reads_the_profiles_ranges_as_the_study_does(tmp_path):
    from flyover.tuning.cli import read_ranges

    raw = copy.deepcopy(RAW)
    raw["profiles"]["quick"]["tuning"]["ranges"] = {"cr": [0.6, 0.9]}
    (tmp_path / "params.yaml").write_text(yaml.safe_dump(raw))
    assert read_ranges(str(tmp_path / "params.yaml")) == parse(raw).tuning.ranges


@pytest.mark.parametrize(
    "tuning, fragment",
    [
        ({"ranges": 5}, "tuning.ranges: tuning ranges must map"),
        ({"ranges": {"pop_size": [20, 300], "cr": [0.5, 1.7], "mp": [0, 1], "mu": [0, 0.5]}}, "cr must lie in [0, 1]"),
    ],
)
def test_tune_params_errors_name_the_file(capsys, instance, tmp_path, tuning, fragment):
    params = tmp_path / "p.yaml"
    params.write_text(yaml.safe_dump({"tuning": tuning}))
    err = tune_error(capsys, instance, tmp_path, "--params", str(params))
    assert f"{params}: " in err and fragment in err, err


def test_an_empty_output_name_is_refused_before_any_work(capsys, instance, tmp_path):
    err = tune_error(capsys, instance, tmp_path, "--out", "")
    assert "empty output file name" in err
