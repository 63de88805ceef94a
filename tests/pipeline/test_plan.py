"""flyover plan's counts, and flyover study's profile switch, without running anything."""

from pathlib import Path

import pytest

from flyover.pipeline.cli import select_profile
from flyover.pipeline.params import load
from flyover.pipeline.plan import make_plan

ROOT = Path(__file__).resolve().parents[2]


def _params(profile, monkeypatch):
    monkeypatch.chdir(ROOT)  # public_dir is relative to the repository
    return load(ROOT / "params.yaml", profile)


def test_paper_plan_is_the_papers_twenty_instances_and_its_run_counts(monkeypatch):
    params = _params("paper", monkeypatch)
    plan = make_plan(params)
    assert len(plan.instances) == 20
    assert sorted({(i.size, i.group) for i in plan.instances}) == [
        (50, "T1"),
        (100, "T2"),
        (150, "T3"),
        (200, "T4"),
        (250, "T5"),
    ]
    sets = len(params.operators)  # each algorithm tuned and evaluated with each operator set
    assert sets == 2
    assert plan.evaluation_runs == 20 * 3 * sets * 2 * params.evaluation.seeds
    assert plan.tuning_runs == 3 * sets * 5 * 100
    assert plan.total_seconds > 3600


def test_quick_plan_counts(monkeypatch):
    params = _params("quick", monkeypatch)
    plan = make_plan(params)
    expected = len(params.instances.sizes) * len(params.instances.versions) + len(params.instances.public)
    assert len(plan.instances) + len(plan.missing_public) == expected
    sources = 1 + len(params.tuning.configurators)  # default, and each configurator's tuned variant
    assert params.tuning.configurators == ("mac", "random")  # the baseline, within the 15 minutes
    assert plan.evaluation_runs == len(plan.instances) * 3 * len(params.operators) * sources * params.evaluation.seeds
    assert plan.tunings == 3 * len(params.operators) * len(params.tuning.configurators)  # one training set
    assert plan.tuning_runs == plan.tunings * params.tuning.trials
    # PILOT_RUNS per training instance, algorithm and operator set: the configurators share them
    assert plan.pilot_runs == 3 * len(params.operators) * len(plan.instances) * 3
    assert 0 < plan.total_seconds < 15 * 60


def test_a_random_configurator_adds_its_tunings_and_runs_to_the_plan(monkeypatch):
    from dataclasses import replace

    params = _params("paper", monkeypatch)
    assert params.tuning.configurators == ("mac",)
    mac = make_plan(params)
    both = make_plan(replace(params, tuning=replace(params.tuning, configurators=("mac", "random"))))
    assert both.tuning_runs == 2 * mac.tuning_runs and both.pilot_runs == mac.pilot_runs  # one box for both
    assert both.evaluation_runs == mac.evaluation_runs * 3 // 2  # tuned, default, random
    assert 1.5 * mac.seconds["tuning"] < both.seconds["tuning"] < 2 * mac.seconds["tuning"]


def test_select_profile_rewrites_only_the_profile_line(tmp_path):
    file = tmp_path / "params.yaml"
    file.write_text("# comment\nprofile: quick   # note\nother: 1\n")
    select_profile(file, "paper")
    assert file.read_text() == "# comment\nprofile: paper\nother: 1\n"


def test_public_files_missing_are_rebuilt_or_reported_not_fatal(monkeypatch, tmp_path):
    import copy

    import yaml

    from flyover.pipeline.params import parse
    from flyover.pipeline.plan import describe

    raw = yaml.safe_load((ROOT / "params.yaml").read_text())
    raw = copy.deepcopy(raw)
    raw["instances"]["public_dir"] = str(tmp_path / "nowhere")
    params = parse(raw, "quick")
    plan = make_plan(params)
    assert not plan.missing_public
    assert [(i.name, i.source, i.rebuilt) for i in plan.instances] == [
        ("TestCase1_1", "public", True),
        ("gen50_v2_s2021", "generated", False),
    ]
    assert "rebuilt from the dataset's stream" in describe(params, plan)
    raw["profiles"]["quick"]["instances"]["public"] = ["TestCase1_1", "MyCity"]
    plan = make_plan(parse(raw, "quick"))
    assert plan.missing_public == [str(tmp_path / "nowhere" / "MyCity.mat")]
    assert [i.name for i in plan.instances] == ["TestCase1_1", "gen50_v2_s2021"]


def test_paper_profile_plans_the_eight_published_files_and_twelve_reconstructed():
    plan = make_plan(load(ROOT / "params.yaml", "paper"))
    sources = [(i.group, i.source) for i in plan.instances]
    assert len(sources) == 20
    assert sources.count(("T1", "public")) == sources.count(("T2", "public")) == 4
    assert all(sources.count((t, "reconstructed")) == 4 for t in ("T3", "T4", "T5"))


def test_dry_study_with_a_profile_writes_nothing(tmp_path, monkeypatch, capsys):
    from flyover.cli import main

    (tmp_path / "dvc.yaml").write_text("stages: {}\n")
    text = (ROOT / "params.yaml").read_text()
    (tmp_path / "params.yaml").write_text(text)
    monkeypatch.chdir(tmp_path)
    assert main(["study", "--dry", "--profile", "paper"]) in (0, None)
    assert (tmp_path / "params.yaml").read_text() == text
    assert "params.yaml left as it is" in capsys.readouterr().out
    assert sorted(p.name for p in tmp_path.iterdir()) == ["dvc.yaml", "params.yaml"]  # no temporary left


def test_dry_study_on_a_fresh_clone_names_the_stages_and_builds_nothing(tmp_path, monkeypatch, capsys):
    import shutil
    import subprocess

    from flyover.cli import main

    for name in ("dvc.yaml", "params.yaml", ".dvcignore"):
        shutil.copy2(ROOT / name, tmp_path / name)
    shutil.copytree(ROOT / ".dvc", tmp_path / ".dvc", ignore=shutil.ignore_patterns("tmp", "cache"))
    subprocess.run(["git", "init", "-q"], cwd=tmp_path, check=True)
    monkeypatch.chdir(tmp_path)
    assert main(["study", "--dry"]) == 0, capsys.readouterr().err
    out = capsys.readouterr().out
    assert "would run instances, reference, tune@" in out and "report" in out.splitlines()[-1]
    assert not (tmp_path / "data").exists()


def test_select_profile_writes_atomically(tmp_path, monkeypatch):
    import flyover.core.io

    file = tmp_path / "params.yaml"
    file.write_text("profile: quick\n")
    used = []
    real = flyover.core.io.atomic_path

    def spy(path):
        used.append(Path(path))
        return real(path)

    monkeypatch.setattr(flyover.core.io, "atomic_path", spy)
    select_profile(file, "paper")
    assert used == [file] and file.read_text() == "profile: paper\n"


def test_plan_into_a_closed_pipe_stops_quietly():
    import subprocess
    import sys

    process = subprocess.Popen(
        [sys.executable, "-m", "flyover", "plan"], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    process.stdout.close()  # the reader is gone before the first line, as after ``| head -0``
    _, err = process.communicate(timeout=120)
    assert process.returncode == 141 and err == b""


def test_flyover_runs_are_priced_by_their_operator_factor(monkeypatch):
    """A plan with both sets costs the paper set's run time plus the flyover set's, which is the
    paper's times the measured factor (growing with the grid side)."""
    from dataclasses import replace

    from flyover.pipeline import plan as plan_module

    params = _params("paper", monkeypatch)
    monkeypatch.setattr(plan_module, "seconds_per_evaluation", lambda: (3e-4, False))
    both = make_plan(replace(params, operators=("paper", "flyover")))
    paper = make_plan(replace(params, operators=("paper",)))
    assert plan_module.operator_factor("paper", 250) == 1.0
    assert plan_module.operator_factor("flyover", 250) >= plan_module.operator_factor("flyover", 50) > 1.0
    fixed = plan_module.EVALUATE_SECONDS_PER_STAGE * len(params.algorithms)  # start-up, paid once
    ratio = (both.seconds["evaluation"] - fixed) / (paper.seconds["evaluation"] - fixed)
    sizes = [i.size for i in paper.instances]
    assert ratio > 1 + min(plan_module.operator_factor("flyover", n) for n in sizes) - 1e-9
    assert ratio < 1 + max(plan_module.operator_factor("flyover", n) for n in sizes) + 1e-9


def test_plan_reference_stage_follows_approx_max_cells_and_n_jobs(monkeypatch):
    """Beyond approx_max_cells the plan counts the supported points without the time limit spent
    on a failed approximate attempt, or the coarse approximation where it fits the time limit;
    n_jobs instances at a time divide the stage's time (down to its longest instance)."""
    from dataclasses import replace

    from flyover.pipeline import plan as plan_module

    # a machine of two cores, whatever this one is (the plan starts at most the cores it may use)
    monkeypatch.setattr(plan_module, "local_processes", lambda requested, work: max(0, min(requested, 2, work)))
    params = _params("paper", monkeypatch)
    assert params.reference.n_jobs == 2
    # the fronts computed (not the published ones), T5 beyond approx_max_cells, and a time limit
    # short of the plan's 250x250 (1 + eps) front, whatever the profile's
    computed = replace(params.reference, published=False, approx_max_cells=200 * 200, time_limit=900.0)
    params = replace(params, reference=computed)
    plan = make_plan(params)
    assert plan.approximate_references == 8 and plan.references - plan.exact_references - 8 == 4
    unlimited = make_plan(replace(params, reference=replace(params.reference, approx_max_cells=None)))
    assert unlimited.approximate_references == 8  # T5's would not fit the time limit either ...
    saved = unlimited.seconds["reference"] - plan.seconds["reference"]
    assert saved == pytest.approx(4 * params.reference.time_limit / 2)  # ... but were tried
    one = make_plan(replace(params, reference=replace(params.reference, n_jobs=1)))
    assert one.seconds["reference"] == pytest.approx(2 * plan.seconds["reference"])
    coarse = make_plan(replace(params, reference=replace(params.reference, coarse_eps=0.1)))
    assert coarse.coarse_references == 4 and coarse.approximate_references == 8  # T5 at the coarse eps
    assert coarse.references - coarse.exact_references - 8 - 4 == 0
    # a time limit just short of T5's coarse front (and longer than T3's and T4's (1 + eps) ones):
    # T5 falls back to the supported points
    short = replace(params.reference, coarse_eps=0.1, time_limit=0.99 * plan_module.coarse_seconds(250 * 250))
    assert plan_module.approximate_seconds(200 * 200) < short.time_limit
    cut = make_plan(replace(params, reference=short))
    assert (cut.approximate_references, cut.coarse_references) == (8, 0)
    assert cut.references - cut.exact_references - 8 == 4
    # and one short of T4's (1 + eps) front too: T4 falls back to the coarse one, T3 keeps its own
    shorter = replace(short, time_limit=0.99 * plan_module.approximate_seconds(200 * 200))
    assert plan_module.coarse_seconds(200 * 200) < shorter.time_limit
    cut = make_plan(replace(params, reference=shorter))
    assert (cut.approximate_references, cut.coarse_references) == (4, 4)
