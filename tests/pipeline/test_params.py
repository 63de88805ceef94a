"""params.yaml: the shipped profiles parse, and each kind of bad file gets a one-line InputError."""

import copy
from pathlib import Path

import pytest
import yaml

from flyover.core.errors import InputError
from flyover.pipeline.params import load, parse

PARAMS = Path(__file__).resolve().parents[2] / "params.yaml"
RAW = yaml.safe_load(PARAMS.read_text())


@pytest.mark.parametrize("profile", ["quick", "paper", "tiny"])
def test_shipped_profiles_parse(profile):
    params = load(PARAMS, profile)
    assert params.profile == profile and params.evaluation.seeds >= 2
    assert params.tuning.trials >= 1 and params.algorithms == ("spea2", "nsga2", "nsga3")


def test_quick_is_the_default_and_paper_is_the_papers_study():
    assert load(PARAMS).profile == "quick"
    paper = load(PARAMS, "paper")
    assert paper.tuning.trials == 100 and paper.evaluation.seeds >= 10
    assert len(paper.instances.public) == 8 and not paper.instances.sizes
    assert paper.instances.reconstructed_sizes == (150, 200, 250)
    assert paper.instances.reconstructed_versions == (1, 2, 3, 4)


def test_profile_sections_override_the_shared_ones_key_by_key():
    raw = copy.deepcopy(RAW)
    raw["profiles"]["quick"]["tuning"]["ranges"] = {"cr": [0.6, 0.9]}
    params = parse(raw)
    assert params.tuning.ranges["cr"] == [0.6, 0.9] and params.tuning.ranges["pop_size"] == [20, 300]


def _broken(edit):
    raw = copy.deepcopy(RAW)
    edit(raw)
    return raw


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda r: r.update(profile="huge"), "unknown profile 'huge'"),
        (lambda r: r.update(algorithms=["nsga2", "moead"]), "unknown algorithm 'moead'"),
        (lambda r: r["profiles"]["quick"]["tuning"].update(trials=-3), "tuning.trials: must be an integer >= 1"),
        (lambda r: r["profiles"]["quick"]["evaluation"].update(evaluations=0), "evaluation.evaluations"),
        (lambda r: r["profiles"]["quick"]["evaluation"].update(seeds=2.5), "evaluation.seeds"),
        (lambda r: r["reference"].update(time_limit=-1), "reference.time_limit: must be a positive number"),
        (lambda r: r["profiles"]["quick"]["tuning"].update(trails=3), "unknown key tuning.trails"),
        (lambda r: r["tuning"]["ranges"].update(cr=[1.0, 0.5]), "tuning.ranges: tuning range cr must be"),
        (lambda r: r["tuning"]["ranges"].update(mu=[0, 5]), "tuning range mu must lie in [0, 1]"),
        (lambda r: r["tuning"]["ranges"].update(pop_size=[2, 40]), "pop_size must be integers >= 4"),
        (
            lambda r: r["profiles"]["quick"]["tuning"].update(evaluations=200),
            "tuning.evaluations: evaluations (200) must cover",
        ),
        (
            lambda r: r["profiles"]["quick"]["evaluation"].update(evaluations=50),
            "evaluation.evaluations: 50 evaluations do not cover",
        ),
        (lambda r: r["profiles"]["quick"]["instances"]["generated"].update(sizes=[-50]), "sizes[0]"),
        (
            lambda r: r["profiles"]["quick"]["instances"].update(reconstructed={"sizes": [100], "versions": [1]}),
            "reconstructed: sizes must be among",
        ),
        (lambda r: r.update(mode="both"), "mode: unknown mode 'both' (choose from three, weighted)"),
        (lambda r: r.update(operators=["paper", "genetic"]), "operators: unknown operator set 'genetic'"),
        (lambda r: r.update(operators=["flyover", "flyover"]), "operators: listed twice"),
        (lambda r: r.update(operators=[]), "operators: must be a non-empty list"),
        (lambda r: r.update(operators="paper"), "operators: must be a non-empty list"),
        (lambda r: r["tuning"].update(objectives=["hv", "speed"]), "tuning.objectives"),
    ],
)
def test_bad_params_get_one_line_errors(edit, message):
    with pytest.raises(InputError) as error:
        parse(_broken(edit))
    assert message in str(error.value) and "\n" not in str(error.value)


def test_operator_sets_are_read_and_default_to_the_papers():
    assert parse(RAW).operators == ("paper", "flyover")
    assert parse(_broken(lambda r: r.pop("operators"))).operators == ("paper",)
    assert parse(_broken(lambda r: r.update(operators=["flyover"]))).as_dict()["operators"] == ["flyover"]


def test_unreadable_files_name_the_file(tmp_path):
    bad = tmp_path / "params.yaml"
    bad.write_text("profile: [unclosed\n")
    with pytest.raises(InputError, match="params.yaml: not valid YAML"):
        load(bad)
    with pytest.raises(InputError, match="no such file"):
        load(tmp_path / "missing.yaml")


def test_a_key_written_twice_is_refused_with_both_lines(tmp_path):
    """PyYAML keeps the last of two equal keys silently (DVC refuses the file later, in 11 lines):
    the project's reader names both lines, at the top level and inside a profile; YAML's merge key
    (<<) may still override what it merges."""
    text = PARAMS.read_text()
    bad = tmp_path / "params.yaml"
    bad.write_text(text + "\nmode: weighted\n")
    line = text.count("\n") + 2
    with pytest.raises(
        InputError, match=rf"params.yaml: key 'mode' appears twice in one mapping \(lines \d+ and {line}\)"
    ):
        load(bad)
    bad.write_text(text.replace("      trials: 100\n", "      trials: 100\n      trials: 5\n", 1))
    with pytest.raises(InputError, match="key 'trials' appears twice"):
        load(bad)
    merged = tmp_path / "merged.yaml"
    merged.write_text("base: &b {x: 1, y: 2}\nother:\n  <<: *b\n  y: 3\n")
    from flyover.core.paramsfile import read_yaml

    assert read_yaml(merged)["other"] == {"x": 1, "y": 3}


def test_a_stage_with_a_bad_params_file_stops_with_one_line(tmp_path, monkeypatch, capsys):
    from flyover.pipeline.stage import run_stage

    raw = copy.deepcopy(RAW)
    raw["profile"] = "huge"
    (tmp_path / "params.yaml").write_text(yaml.safe_dump(raw))
    monkeypatch.chdir(tmp_path)
    worked = []
    assert run_stage("tune", lambda params, argv: worked.append(1), argv=[]) == 2
    err = capsys.readouterr().err
    assert not worked and err.count("\n") == 1 and "tune: error: params.yaml: unknown profile" in err


@pytest.mark.parametrize(
    "section, key, value",
    [
        ("tuning", "seeds", 100_000_000),
        ("tuning", "trials", 1_000_000_000),
        ("tuning", "workers", 1000),
        ("evaluation", "n_jobs", 1000),
        ("evaluation", "evaluations", 10**9),
        ("reference", "supported_weights", 10**6),
    ],
)
def test_settings_that_size_work_are_bounded_where_read(section, key, value):
    raw = copy.deepcopy(RAW)
    raw["profiles"]["quick"].setdefault(section, {})[key] = value
    with pytest.raises(InputError, match=rf"{section}.{key}: must be at most [\d,]+, got {value:,}"):
        parse(raw, "quick")


def test_processes_are_bounded_by_the_cores_and_the_work():
    import os

    from flyover.core.guarded import local_processes

    cores = len(os.sched_getaffinity(0))
    assert local_processes(1000, 10**6) == cores and local_processes(1000, 1) == 1
    assert local_processes(2, 0) == 0 and local_processes(1, 5) == 1


def test_the_plan_counts_and_names_the_processes_the_stages_start(monkeypatch):
    """``workers: 200`` planned and said "on 200 workers" while the stages start at most the
    cores' number: the plan divides by, and says, what the stages start."""
    import copy

    import yaml

    from flyover.core import guarded
    from flyover.pipeline.plan import describe, make_plan

    monkeypatch.setattr(guarded.os, "sched_getaffinity", lambda pid: {0, 1}, raising=False)
    raw = yaml.safe_load((Path(__file__).resolve().parents[2] / "params.yaml").read_text())
    asked = {}
    for n in (2, 200):
        edited = copy.deepcopy(raw)
        edited["tuning"]["workers"] = edited["evaluation"]["n_jobs"] = n
        edited["profiles"]["paper"]["tuning"].pop("workers", None)
        params = parse(edited, "paper")
        plan = make_plan(params)
        asked[n] = plan.seconds
        text = describe(params, plan)
        assert "on 2 workers" in text and "on 200 workers" not in text
    assert asked[200] == asked[2]


def test_a_plan_beyond_a_day_starts_only_with_yes(tmp_path):
    import subprocess
    import sys

    for name in ("params.yaml", "dvc.yaml"):
        (tmp_path / name).write_text((PARAMS.parent / name).read_text())
    text = PARAMS.read_text().replace("      trials: 100\n", "      trials: 90000\n", 1)
    (tmp_path / "params.yaml").write_text(text)
    done = subprocess.run(
        [sys.executable, "-m", "flyover", "study", "--profile", "paper"], cwd=tmp_path, capture_output=True, text=True
    )
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert done.stderr.count("\n") == 1 and "more than a day" in done.stderr and "--yes" in done.stderr
    assert (tmp_path / "params.yaml").read_text() == text  # nothing written: the profile not switched


def test_a_second_study_in_one_folder_is_refused_before_it_writes_anything(tmp_path):
    """While a study runs (it holds data/), another `flyover study` there says so in one line and
    leaves params.yaml and the running study's progress file as they were."""
    import subprocess
    import sys

    from flyover.core.io import locked_folder

    for name in ("params.yaml", "dvc.yaml"):
        (tmp_path / name).write_text((PARAMS.parent / name).read_text())
    (tmp_path / "data").mkdir()
    progress = tmp_path / "data" / "progress.json"
    progress.write_text('{"started": 1}')
    with locked_folder(tmp_path / "data"):
        command = [sys.executable, "-m", "flyover", "study", "--profile", "tiny"]
        done = subprocess.run(command, cwd=tmp_path, capture_output=True, text=True)
    assert done.returncode == 2 and done.stderr.count("\n") == 1, done.stderr
    assert "in use by PID" in done.stderr and "data" in done.stderr
    assert progress.read_text() == '{"started": 1}' and (tmp_path / "params.yaml").read_text() == PARAMS.read_text()
