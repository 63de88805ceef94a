"""A damaged or edited cache heals: every cached record (run, reference front, tuning) is read
whole and checked, a bad one is named in one line and recomputed, and Table I equals the one of
the undamaged study; no stage removes its previous outputs before its inputs are read and checked.

One tiny study (the tiny profile with one algorithm and the paper's operators, one worker) is
built once per test process; each case damages a copy of it and reruns the stages in process.
"""

from __future__ import annotations

import contextlib
import copy
import json
import shutil
import signal
from pathlib import Path

import pytest
import yaml

from flyover.core.errors import InputError
from flyover.pipeline.params import parse

ROOT = Path(__file__).resolve().parents[2]
ALGORITHM = "nsga2"
TABLE = Path("results/out/table1.csv")


def _params():
    raw = copy.deepcopy(yaml.safe_load((ROOT / "params.yaml").read_text()))
    raw.update(algorithms=[ALGORITHM], operators=["paper"])
    raw["tuning"]["workers"] = 1
    raw["evaluation"]["n_jobs"] = raw["reference"]["n_jobs"] = 1
    return parse(raw, "tiny")


def _tables(params) -> str:
    """Table I as the report writes it (the report's loading, checking and scoring; no figures)."""
    from flyover.pipeline.stages.report import load_study, score, write_tables

    study = load_study(params)
    write_tables(study, score(study))
    return TABLE.read_text()


def _stages(params, first: str = "reference") -> str:
    """The study's stages from ``first`` on (what `dvc repro` reruns after the damage), Table I."""
    from flyover.pipeline.stages import evaluate, reference, tune

    order = ["reference", "tune", "evaluate"]
    handler = signal.getsignal(signal.SIGINT)
    for stage in order[order.index(first) :]:
        if stage == "reference":
            reference.build(params)
        elif stage == "tune":
            tune.run_all(params, ALGORITHM)
        else:
            evaluate.run_all(params, ALGORITHM)
        # one job runs in this process: a stage must leave Ctrl-C as it found it
        assert signal.getsignal(signal.SIGINT) is handler, stage
    return _tables(params)


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    from flyover.pipeline.stages import instances

    folder = tmp_path_factory.mktemp("study")
    params = _params()
    with contextlib.chdir(folder):
        instances.build(params)
        table = _stages(params)
        import matplotlib

        matplotlib.use("Agg")
        from flyover.pipeline.stages.report import build

        build(params)  # the whole report once: figures and plots too
        assert TABLE.read_text() == table
    return folder, table


@pytest.fixture
def study(built, tmp_path, monkeypatch):
    """A copy of the finished study to damage (the current folder), Table I of the undamaged one."""
    folder, table = built
    shutil.copytree(folder, tmp_path / "study", symlinks=True)
    monkeypatch.chdir(tmp_path / "study")
    return _params(), table


def _run(variant: str = "tuned", seed: int = 0) -> Path:
    (file,) = Path("data/runs", ALGORITHM).glob(f"*/{variant}-s{seed}.json")
    return file


def _edit(file: Path, change) -> None:
    data = json.loads(file.read_text())
    change(data)
    file.write_text(json.dumps(data))


def _named_once(out: str, file: Path) -> None:
    lines = [line for line in out.splitlines() if "damaged" in line]
    assert len(lines) == 1 and str(file) in lines[0], out


# ---- runs (#1-#3) -------------------------------------------------------------------------------


@pytest.mark.parametrize("content", ["null", "[]", "", '{"key": ', "7"])
def test_a_run_file_that_is_not_a_record_is_recomputed(study, content, capsys):
    params, table = study
    file = _run()
    file.write_text(content)
    from flyover.pipeline.plan import make_plan

    make_plan(params)  # flyover plan reads the stored runs for its rate: no traceback
    assert _stages(params, "evaluate") == table
    out = capsys.readouterr().out
    _named_once(out, file)
    assert "4 runs, 3 cached, 1 to run" in out


@pytest.mark.parametrize(
    "change",
    [
        lambda run: run.pop("seconds"),
        lambda run: run["solutions"][0].pop("energy"),
        lambda run: run["solutions"][0].update(length="229.6"),
        lambda run: run["solutions"][0].update(levels=[99] * len(run["solutions"][0]["levels"])),
        lambda run: run["checkpoints"][0]["points"][0].__setitem__(1, 1.0),  # below the ideal
        lambda run: run.update(solutions={}),
    ],
    ids=["no seconds", "no energy", "a string", "a level outside the grid", "a checkpoint", "not a list"],
)
def test_a_run_file_that_keeps_its_key_but_not_its_schema_is_recomputed(study, change, capsys):
    params, table = study
    file = _run()
    _edit(file, change)
    assert _stages(params, "evaluate") == table
    _named_once(capsys.readouterr().out, file)
    assert json.loads(file.read_text())["seconds"] is not None


def test_an_edited_objective_below_the_exact_ideal_is_detected_and_recomputed(study, capsys):
    """The issue's case: one length edited by hand (229.6 -> 29.6 m, below the exact front's
    ideal); the stored paths' objectives are recomputed, so the edit cannot reach Table I."""
    params, table = study
    file = _run()
    _edit(file, lambda run: run["solutions"][0].update(length=run["solutions"][0]["length"] - 200))
    assert _stages(params, "evaluate") == table
    out = capsys.readouterr().out
    _named_once(out, file)
    assert "length" in out and "is not its path's" in out


def test_an_edited_objective_is_refused_by_the_report_stage_alone(study):
    """A run edited after its stage (the report run by itself, without DVC): one line naming
    it, and the previous report left in place (it is removed only once the inputs are read)."""
    from flyover.pipeline.stages.report import build

    params, _ = study
    file = _run()
    before = TABLE.read_text()
    _edit(file, lambda run: run["solutions"][0].update(energy=run["solutions"][0]["energy"] * 1.01))
    with pytest.raises(InputError) as error:
        build(params)
    assert str(file) in str(error.value) and "the run is made again" in str(error.value)
    assert "\n" not in str(error.value)
    assert TABLE.read_text() == before
    # the evaluate stage's summary is gone, so `dvc repro` runs that stage (and it heals the run)
    assert not Path(f"data/evaluation/{ALGORITHM}.json").exists()
    assert _stages(params, "evaluate") == before


@pytest.mark.parametrize("when", ["interrupted", "killed"])
def test_the_previous_report_stays_until_the_new_one_is_complete(study, monkeypatch, when):
    """A Ctrl-C while the report is written puts the previous report back at once; after a kill
    (nothing could put it back) the next run does, before anything else."""
    import flyover.pipeline.stages.report as report

    params, _ = study
    before = {p: p.read_bytes() for p in Path("results").rglob("*") if p.is_file()}

    def stop(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(report, "write_plots", stop)  # the tables and figures written, not the rest
    if when == "interrupted":
        with pytest.raises(KeyboardInterrupt):
            report.build(params)
    else:
        restore = report.restore_previous
        monkeypatch.setattr(report, "restore_previous", lambda: None)  # what a SIGKILL skips
        with pytest.raises(KeyboardInterrupt):
            report.build(params)
        assert report.PREVIOUS.is_dir() and not Path("results/README.md").exists()
        restore()  # what the next run of the stage does first
    after = {p: p.read_bytes() for p in Path("results").rglob("*") if p.is_file()}
    assert after == before and not report.PREVIOUS.exists()


def test_the_report_stage_keeps_its_outputs_when_a_run_lacks_seconds(study):
    from flyover.pipeline.stages.report import build

    params, _ = study
    file = _run("default", 1)
    _edit(file, lambda run: run.pop("seconds"))
    plots = Path("results/plots/convergence.csv").read_text()
    with pytest.raises(InputError, match="seconds"):
        build(params)
    assert TABLE.exists() and Path("results/plots/convergence.csv").read_text() == plots


# ---- reference fronts (#4) ----------------------------------------------------------------------


def _reference_cache() -> Path:
    (file,) = Path("data/cache/reference").glob("*.json")
    return file


@pytest.mark.parametrize(
    "damage",
    [
        lambda file: file.write_text(file.read_text()[:100]),  # truncated
        lambda file: _edit(file, lambda r: r["front"]["solutions"][0].update(risk=0.5)),
        lambda file: _edit(file, lambda r: r["entry"].update(ideal=[1.0, 1.0, 1.0])),
        lambda file: _edit(file, lambda r: r["front"]["solutions"].pop()),
        lambda file: _edit(
            file, lambda r: r["entry"].update(payoff_nadir=[x * 1.1 for x in r["entry"]["payoff_nadir"]])
        ),
        lambda file: _edit(file, lambda r: r["entry"].update(exact=False) or r["front"].update(exact=False)),
    ],
    ids=["truncated", "an edited risk", "an edited ideal", "a solution removed", "a payoff nadir", "not exact"],
)
def test_a_damaged_reference_cache_file_is_recomputed(study, damage, capsys):
    params, table = study
    file = _reference_cache()
    damage(file)
    assert _stages(params, "reference") == table
    _named_once(capsys.readouterr().out, file)
    from flyover.instances.matfile import load
    from flyover.pipeline.records import ReferenceResult

    (instance,) = Path("data/instances").glob("*.mat")
    ReferenceResult.verified(file, load(instance))  # healed in place


def test_the_reference_stage_keeps_its_outputs_until_its_inputs_are_read(study):
    from flyover.pipeline.stages.reference import build

    params, _ = study
    Path("data/instances/index.json").write_text("null")
    before = sorted(p.name for p in Path("data/reference").iterdir())
    with pytest.raises(InputError, match="index.json"):
        build(params)
    assert sorted(p.name for p in Path("data/reference").iterdir()) == before


# ---- tunings (#5) -------------------------------------------------------------------------------


def _run_folder() -> Path:
    (folder,) = [p for p in Path("data/cache/tuning", ALGORITHM).iterdir() if p.is_dir()]  # beside: the shared box
    return folder


def _tuned() -> dict:
    return json.loads(Path("data/tuning", ALGORITHM, "12x12.json").read_text())


def test_a_truncated_tuned_file_is_made_again_not_copied(study, capsys):
    params, table = study
    file = _run_folder() / "TUNED.json"
    incumbent = _tuned()["incumbent"]
    file.write_text(file.read_text()[:50])
    assert _stages(params, "tune") == table
    _named_once(capsys.readouterr().out, file)
    assert _tuned()["incumbent"] == incumbent and json.loads(file.read_text())["incumbent"] == incumbent


@pytest.mark.parametrize("content", ["{garbled", "[]"])
def test_a_garbled_settings_file_starts_the_tuning_again(study, content, capsys):
    params, table = study
    folder = _run_folder()
    (folder / "TUNED.json").unlink()  # the tuning was interrupted: its folder is read again
    (folder / "settings.json").write_text(content)
    incumbent = _tuned()["incumbent"]
    assert _stages(params, "tune") == table
    _named_once(capsys.readouterr().out, folder / "settings.json")
    assert _tuned()["incumbent"] == incumbent
    assert json.loads((folder / "settings.json").read_text())["algorithm"] == ALGORITHM


def test_a_journal_line_that_is_not_a_trial_is_dropped(study, capsys):
    params, table = study
    folder = _run_folder()
    (folder / "TUNED.json").unlink()
    (journal,) = folder.glob("smac/*/trials.jsonl")
    with journal.open("a") as lines:
        lines.write('{"x": 1}\n')
    incumbent = _tuned()["incumbent"]
    assert _stages(params, "tune") == table
    err = capsys.readouterr().err
    (line,) = [line for line in err.splitlines() if "not a finished trial" in line]
    assert line.startswith(f"{journal}: line 3 not a finished trial")
    assert _tuned()["incumbent"] == incumbent
    assert '"x"' not in journal.read_text()


def test_the_tune_stage_keeps_its_outputs_until_its_inputs_are_read(study):
    from flyover.pipeline.stages.tune import run_all

    params, _ = study
    Path("data/reference/index.json").write_text('{"instances": ')
    before = sorted(p.name for p in Path("data/tuning", ALGORITHM).iterdir())
    with pytest.raises(InputError, match="index.json"):
        run_all(params, ALGORITHM)
    assert sorted(p.name for p in Path("data/tuning", ALGORITHM).iterdir()) == before


@pytest.mark.parametrize(
    "change, words",
    [
        (lambda t: t["incumbent"].update(pop_size=t["incumbent"]["pop_size"] + 1), "none of the configurations"),
        (lambda t: t.update(smac_seed=t["smac_seed"] + 1), "with SMAC3 seed"),
        (lambda t: t.update(configurator="random"), "is the tuning of random"),
    ],
)
def test_a_tuned_file_of_another_incumbent_or_tuning_is_made_again(study, capsys, change, words):
    """An incumbent no trial ran (an edited value), or TUNED.json of another tuning copied over
    (the MAC tuning's over the random one's: another configurator and SMAC3 seed) is named in one
    line and made again from the run folder: Table I is the undamaged one."""
    params, table = study
    file = _run_folder() / "TUNED.json"
    incumbent = _tuned()["incumbent"]
    _edit(file, change)
    assert _stages(params, "tune") == table
    out = capsys.readouterr().out
    _named_once(out, file)
    assert words in out and _tuned()["incumbent"] == incumbent


@pytest.mark.parametrize(
    "change, words",
    [
        (lambda run: run.update(evaluations=run["evaluations"] - 100), "evaluations"),
        (lambda run: run.update(seed=run["seed"] + 1), "seed"),
        (lambda run: run["config"].update(cr=0.123), "another configuration"),
    ],
)
def test_a_run_file_whose_budget_seed_or_configuration_is_not_its_keys_is_recomputed(study, change, words, capsys):
    """An edited count of evaluations changed the convergence data silently: a run's budget, seed
    and configuration must be its key's (and its budget what its history counted)."""
    params, table = study
    file = _run()
    _edit(file, change)
    assert _stages(params, "evaluate") == table
    out = capsys.readouterr().out
    _named_once(out, file)
    assert words in out


# ---- links planted where the stages write ----------------------------------------------------


def test_a_link_planted_at_every_file_of_the_study_is_replaced_never_followed(study, tmp_path, capsys):
    """Every file a finished study holds under data/ and results/ (found there, not listed by
    hand) replaced by a symbolic link to a file outside the project: the stages, rerun, read
    each as damaged, write their files in the links' places, and leave every outside file as it
    was; the tables are the undamaged study's."""
    from flyover.pipeline.stages import instances
    from flyover.pipeline.stages.report import build

    params, table = study
    outside = tmp_path / "outside"
    outside.mkdir()
    files = sorted(p for folder in ("data", "results") for p in Path(folder).rglob("*") if p.is_file())
    assert len(files) > 50
    for i, path in enumerate(files):
        target = outside / str(i)
        target.write_text("not the study's\n")
        path.unlink()
        path.symlink_to(target)
    instances.build(params)
    assert _stages(params) == table
    build(params)
    changed = [str(files[int(p.name)]) for p in outside.iterdir() if p.read_text() != "not the study's\n"]
    assert changed == [] and len(list(outside.iterdir())) == len(files)
    linked = [str(p) for p in files if p.is_symlink()]
    assert linked == [], linked[:5]
    said = capsys.readouterr()
    assert "a symbolic link: replaced by the file" in said.out + said.err


@pytest.mark.parametrize("damage", ["settings edited", "intensifier truncated"])
def test_a_run_folder_with_edited_settings_or_a_cut_intensifier_heals_on_the_first_rerun(study, capsys, damage):
    """Settings that disagree with the folder's key (an edited settings.json) are damage: the
    tuning starts again, saying so; a cut intensifier.json is replaced and rebuilt from the run
    history. Either way the tuning's incumbent and Table I are the undamaged ones."""
    params, table = study
    folder = _run_folder()
    (folder / "TUNED.json").unlink()  # the tuning was interrupted: its folder is read again
    incumbent = _tuned()["incumbent"]
    if damage == "settings edited":
        _edit(folder / "settings.json", lambda s: s.update(trials=s["trials"] + 1))
    else:
        (intensifier,) = folder.glob("smac/*/intensifier.json")
        intensifier.write_text(intensifier.read_text()[:40])
    assert _stages(params, "tune") == table
    out = capsys.readouterr()
    if damage == "settings edited":
        _named_once(out.out, folder)
    assert _tuned()["incumbent"] == incumbent
