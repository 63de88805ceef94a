"""The tuning box (fixed before the first trial by pilot runs), the derived SMAC3 seeds, the random
baseline configurator and what TUNED.json says the tuning did."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np
import pytest

from flyover.core.errors import InputError
from flyover.instances.generator import generate
from flyover.instances.matfile import save
from flyover.solvers.emo.components import OPERATOR_SETS
from flyover.solvers.emo.table import ALGORITHMS
from flyover.tuning.box import BOX_FILE, TuningBox, make_box, read_boxes
from flyover.tuning.results import HV_ZERO_LIMIT, HV_ZERO_WARNING, hv_zero_warning
from flyover.tuning.runner import split_key, target
from flyover.tuning.seeds import (
    evaluation_seeds,
    is_evaluation_seed,
    is_pilot_seed,
    is_tuning_seed,
    pilot_seeds,
    smac_seed,
    tuning_seeds,
)
from flyover.tuning.space import TASK_RANGES
from flyover.tuning.tuner import CONFIGURATORS, TuningSettings, tune

RANGES = dict(TASK_RANGES, pop_size=[20, 100])


@pytest.fixture(scope="module")
def instances(tmp_path_factory):
    folder = tmp_path_factory.mktemp("train")
    return tuple(
        str(save(inst, folder / f"{inst.name}.mat")) for inst in (generate(10, v, seed=11, levels=6) for v in (1, 2))
    )


def _settings(instances, run_dir, **changes):
    values = dict(
        algorithm="nsga2",
        instances=instances,
        evaluations=200,
        run_dir=str(run_dir),
        trials=6,
        seeds=tuple(tuning_seeds(2)),
        ranges=RANGES,
        workers=1,
        pilot_runs=2,
    )
    return TuningSettings(**(values | changes))


# ---- seeds --------------------------------------------------------------------------------------


def test_pilot_seeds_are_neither_tuning_nor_evaluation_seeds():
    pilot = pilot_seeds(10_000)
    assert len(set(pilot)) == 10_000 and max(pilot) < 2**32
    assert not set(pilot) & (set(tuning_seeds(10_000)) | set(evaluation_seeds(10_000)))
    assert all(is_pilot_seed(s) and not is_tuning_seed(s) and not is_evaluation_seed(s) for s in pilot)
    assert not any(is_pilot_seed(s) for s in tuning_seeds(10_000) + evaluation_seeds(10_000))
    assert not is_tuning_seed(pilot_seeds(1)[0]) and is_tuning_seed(pilot_seeds(1)[0] - 1)


def test_no_two_different_tunings_share_a_smac_seed():
    """Every tuning the study could make (algorithm x operator set x training set x configurator x
    profile) gets its own seed; the same tuning always the same one, whatever the instance order."""
    training_sets = [
        ("G50_2",),
        *[tuple(f"TestCase{t}_{v}" for v in range(1, 5)) for t in (1, 2)],
        *[tuple(f"T{t}-{v}" for v in range(1, 5)) for t in (3, 4, 5)],
        *[(f"TestCase{t}_{v}",) for t in (1, 2) for v in range(1, 5)],
    ]
    tunings = list(
        itertools.product(ALGORITHMS, OPERATOR_SETS, training_sets, CONFIGURATORS, ("quick", "paper", "test", ""))
    )
    seeds = {smac_seed(*t) for t in tunings}
    assert len(seeds) == len(tunings)
    assert all(0 <= s < 2**31 for s in seeds)
    algorithm, operators, names, configurator, tag = tunings[7]
    assert smac_seed(algorithm, operators, names[::-1], configurator, tag) == smac_seed(*tunings[7])


def test_settings_derive_the_seed_unless_given(instances, tmp_path):
    derived = _settings(instances, tmp_path, smac_seed=None)
    names = [Path(p).stem for p in instances]
    assert derived.resolved_smac_seed == smac_seed("nsga2", "paper", names, "mac", "")
    assert _settings(instances, tmp_path, smac_seed=None, tag="quick").resolved_smac_seed != derived.resolved_smac_seed
    assert _settings(instances, tmp_path, smac_seed=None, configurator="random").resolved_smac_seed != (
        derived.resolved_smac_seed
    )
    assert _settings(instances, tmp_path, smac_seed=17).resolved_smac_seed == 17
    assert derived.identity()["smac_seed"] == derived.resolved_smac_seed


@pytest.mark.parametrize(
    ("changes", "words"),
    [
        ({"configurator": "smac"}, "configurator must be one of mac, random"),
        ({"smac_seed": -1}, "smac_seed must be an integer"),
        ({"smac_seed": 2**31}, "smac_seed must be an integer"),
        ({"pilot_runs": 0}, "pilot_runs must be an integer >= 1"),
    ],
)
def test_bad_settings_are_one_line_errors(instances, tmp_path, changes, words):
    with pytest.raises(InputError, match=words):
        tune(_settings(instances, tmp_path / "run", **changes), progress=False)


# ---- the box ------------------------------------------------------------------------------------


def test_box_spans_the_ideal_to_the_worst_of_pilots_and_reference_and_scores_as_table_1():
    from flyover.reports.scoring import study_box, study_hv

    ideal = np.array([1.0, 1.0, 1.0])
    reference = np.array([[1.0, 3.0, 2.0], [2.0, 1.0, 3.0], [3.0, 2.0, 1.0]])
    pilots = [np.array([[4.0, 3.0, 2.0]]), np.array([[2.0, 6.0, 2.5], [5.0, 2.0, 1.5]])]
    box = make_box(ideal, pilots, reference)
    assert box.nadir == (5.0, 6.0, 3.0) and box.ideal == (1.0, 1.0, 1.0)
    table_1 = study_box(ideal, [*pilots, reference])  # Table I's box over the same fronts
    for F in (reference, pilots[0], pilots[1], np.array([[1.5, 1.5, 1.5]])):
        assert box.hv(F) == pytest.approx(study_hv(F, table_1), abs=1e-12)
    assert box.reference_hv == pytest.approx(study_hv(reference, table_1), abs=1e-12)
    assert box.hv(np.zeros((0, 3))) == 0.0 and box.hv(np.array([[9.0, 9.0, 9.0]])) == 0.0
    assert TuningBox.from_tuple(box.as_tuple()) == box


def test_hv_zero_warning_appears_only_from_the_limit_on():
    assert hv_zero_warning(None) is None and hv_zero_warning(0.0) is None
    assert hv_zero_warning(HV_ZERO_LIMIT - 0.001) is None
    assert "5 % of the successful trials had HV 0 in the tuning box" in hv_zero_warning(HV_ZERO_LIMIT)
    assert hv_zero_warning(1.0) == HV_ZERO_WARNING and "every trial had HV 0 in the tuning box" in HV_ZERO_WARNING


# ---- tunings ------------------------------------------------------------------------------------


def test_a_tuning_scores_in_its_box_fixed_before_the_first_trial(instances, tmp_path):
    run = tmp_path / "run"
    settings = _settings(instances, run, smac_seed=None, tag="test")
    out = tmp_path / "TUNED.json"
    tune(settings, out=out, progress=False)
    tuned = json.loads(out.read_text())
    stored = read_boxes(run)
    assert set(stored["instances"]) == set(instances) and stored["pilot"]["seeds"] == pilot_seeds(2)
    assert {k: stored["pilot"]["config"][k] for k in tuned["default"]} == tuned["default"]  # the default runs
    assert tuned["tuning_box"] == stored
    # the box was written before the first trial finished
    journal = run / "smac" / str(settings.resolved_smac_seed) / "trials.jsonl"
    assert (run / BOX_FILE).stat().st_mtime_ns <= journal.stat().st_mtime_ns
    # what TUNED.json says the tuning did
    assert tuned["configurator"] == "mac" and tuned["smac_seed"] == settings.resolved_smac_seed
    history = json.loads((journal.parent / "runhistory.json").read_text())
    hv = [e["additional_info"]["indicators"]["tuning_hv"] for e in history["data"]]
    assert tuned["hv_zero_share"] == pytest.approx(sum(v == 0 for v in hv) / len(hv))
    assert tuned["configurations"] == len({e["config_id"] for e in history["data"]})
    per = tuned["trials_per_configuration"]
    assert sum(int(n) * k for n, k in per["histogram"].items()) == tuned["trials"] == 6
    assert sum(per["histogram"].values()) == tuned["configurations"]
    curve = tuned["trajectory"]
    assert [p["trials"] for p in curve] == list(range(1, 7))
    assert curve[-1]["config"] == tuned["incumbent"]
    assert curve[-1]["hv_ratio"] == pytest.approx(tuned["incumbent_indicators"]["tuning_hv_ratio"])
    # a trial rerun alone, in the stored box, costs what it cost in the tuning (no dependence on
    # which trials finished before it)
    entry = history["data"][-1]
    path, seed = split_key(entry["instance"])
    box = TuningBox.from_tuple(
        (
            stored["instances"][path]["ideal"],
            stored["instances"][path]["nadir"],
            stored["instances"][path]["reference_hv"],
        )
    )
    from flyover.tuning.space import to_run_values

    config = to_run_values(history["configs"][str(entry["config_id"])], "nsga2")
    fixed = run / "reference" / f"{Path(path).stem}.json"
    again = target(config, path, seed, evaluations=200, reference=str(fixed), tuning_box=box)
    recorded = entry["additional_info"]["indicators"]
    assert again["tuning_hv"] == recorded["tuning_hv"] and again["tuning_hv_ratio"] == recorded["tuning_hv_ratio"]
    # a rerun of the finished tuning reads the same box (no pilot runs again)
    before = (run / BOX_FILE).read_bytes()
    tune(settings, out=out, progress=False)
    assert (run / BOX_FILE).read_bytes() == before and json.loads(out.read_text())["trials"] == 6


def test_the_configurators_share_one_box_and_its_pilot_runs(instances, tmp_path, monkeypatch):
    import flyover.tuning.box as box_module

    made = []
    pilot_front = box_module.pilot_front
    monkeypatch.setattr(box_module, "pilot_front", lambda *a, **k: made.append(a[1]) or pilot_front(*a, **k))
    shared = tmp_path / "shared-box.json"
    for configurator in CONFIGURATORS:
        run = tmp_path / configurator
        tune(_settings(instances, run, trials=2, configurator=configurator, shared_box=str(shared)), progress=False)
    assert len(made) == 2 * len(instances)  # the pilot runs of the first tuning only
    boxes = [read_boxes(tmp_path / c) for c in CONFIGURATORS]
    assert boxes[0] == boxes[1] == json.loads(shared.read_text())
    # a shared file of other pilot settings is not taken: the pilots run again, and it is replaced
    made.clear()
    tune(_settings(instances, tmp_path / "other", trials=2, pilot_runs=1, shared_box=str(shared)), progress=False)
    assert len(made) == len(instances) and json.loads(shared.read_text())["pilot"]["seeds"] == pilot_seeds(1)


def test_random_configurator_at_the_same_budget(instances, tmp_path, capsys):
    from flyover.cli import main

    params = tmp_path / "params.yaml"
    params.write_text("tuning:\n  ranges: {pop_size: [20, 100], cr: [0.5, 1.0], mp: [0, 1], mu: [0, 0.5]}\n")
    out = tmp_path / "random.json"
    argv = ["tune", "--algorithm", "nsga2", "--instances", *instances, "--trials", "6", "--evaluations", "200"]
    argv += ["--seeds", "2", "--workers", "1", "--params", str(params), "--configurator", "random", "--out", str(out)]
    assert main([*argv, "--quiet", "--pilot-runs", "2"]) in (0, None)
    tuned = json.loads(out.read_text())
    assert tuned["configurator"] == "random" and tuned["smac"]["facade"] == "RandomFacade"
    assert tuned["trials"] == 6 and tuned["seeds"] == tuning_seeds(2)
    names = [Path(p).stem for p in instances]
    assert tuned["smac_seed"] == smac_seed("nsga2", "paper", names, "random", "")
    history = json.loads((out.with_suffix(".run") / "smac" / str(tuned["smac_seed"]) / "runhistory.json").read_text())
    assert history["configs"]["1"] == {"cr": 0.9, "mp": 1.0, "mu_rule": "per_length", "pop_size": 100}  # default first
    assert {split_key(e["instance"])[1] for e in history["data"]} <= set(tuning_seeds(2))
    assert tuned["incumbent"] in [p["config"] for p in tuned["pareto_configs"]]
    assert len(tuned["trajectory"]) == 6 and tuned["configurations"] >= 2


def test_help_says_what_the_commands_do(capsys):
    from flyover.cli import main

    for command in ("tune", "solve"):
        with pytest.raises(SystemExit):
            main([command, "--help"])
        text = " ".join(capsys.readouterr().out.split())
        assert "flyover" in text and "operator" in text
    with pytest.raises(SystemExit):
        main(["tune", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "--configurator" in text and "random" in text and "--smac-seed" in text and "tuning box" in text


def test_a_full_disk_while_smac3_saves_names_the_file_and_leaves_no_cut_history(instances, tmp_path, monkeypatch):
    import errno
    import os

    from smac.runhistory.runhistory import RunHistory

    run = tmp_path / "run"
    settings = _settings(instances, run, trials=2)
    history = run / "smac" / str(settings.resolved_smac_seed) / "runhistory.json"
    save = RunHistory.save

    def cut_short(self, filename):
        Path(filename).write_text('{"data": [')  # what a full disk leaves of the file
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(RunHistory, "save", cut_short)
    with pytest.raises(InputError) as error:
        tune(settings, progress=False)
    assert str(history) in str(error.value) and "No space left on device" in str(error.value)
    assert not history.exists() and not [p for p in history.parent.iterdir() if "runhistory" in p.name]
    monkeypatch.setattr(RunHistory, "save", save)
    tuned = tune(settings, progress=False)  # the disk has room again: the tuning runs from the start
    assert tuned.trials == 2 and len(json.loads(history.read_text())["data"]) == 2


@pytest.mark.parametrize(
    "edit, words",
    [
        (lambda e: e.update(nadir=[e["nadir"][0] * 1.5, *e["nadir"][1:]]), "do not match its digest"),
        (lambda e: e.update(nadir=[float("nan"), *e["nadir"][1:]]), "do not match its digest"),
        (lambda e: e.update(nadir=[1.0, 1.0, 1.0]), "not a finite point no better than its ideal"),
        (lambda e: e.update(reference_hv=e["reference_hv"] / 2), "says reference HV"),
        (lambda e: e.update(ideal=[0.0, 0.0, 0.0]), "does not start at its ideal"),
    ],
)
def test_an_edited_box_is_named_and_made_again_from_its_pilots(tmp_path, monkeypatch, capsys, edit, words):
    """A number edited in a box file (the run folder's copy, or the shared file it came from) is
    damage: named in one line, the box made again by its pilots, the same box as before. Past the
    digest (rewritten too, as an editor of the numbers might), each box is checked against its ideal,
    its order and its reference front's HV."""
    import flyover.tuning.box as box_module

    rng = np.random.default_rng(3)
    fronts = {f"i{k}.mat": rng.uniform(10, 20, (8, 3)) for k in range(2)}
    instances = {file: (file[:-4], (5.0, 6.0, 7.0), F * 0.9) for file, F in fronts.items()}
    pilot = {file: {"final": [], "span": F.tolist()} for file, F in fronts.items()}
    monkeypatch.setattr(box_module, "pilot_front", lambda config, file, *a: pilot[file])
    made = dict(config={"a": 1}, seeds=[1], evaluations=10, known_boxes={})
    shared = tmp_path / "shared.json"
    first = box_module.tuning_boxes(tmp_path / "run", instances, shared=shared, **made)
    for damaged in (tmp_path / "run" / BOX_FILE, shared):
        stored = json.loads(damaged.read_text())
        edit(stored["instances"]["i1.mat"])
        if "digest" not in words:
            stored["digest"] = box_module._digest(stored["instances"])
        damaged.write_text(json.dumps(stored))
    assert box_module.tuning_boxes(tmp_path / "run", instances, shared=shared, **made) == first
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 2 and all(words in line and "(damaged: made again)" in line for line in lines)
    assert str(tmp_path / "run" / BOX_FILE) in lines[0] and str(shared) in lines[1]
