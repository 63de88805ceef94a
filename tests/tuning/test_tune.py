"""End-to-end tunings on small generated instances: a valid TUNED.json, the single-objective mode,
crashed trials, resume after a kill of a real ``flyover tune`` process, a real Dask cluster."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from flyover.instances.generator import generate
from flyover.instances.matfile import save
from flyover.tuning.resume import JOURNAL, read_journal
from flyover.tuning.runner import split_key, target
from flyover.tuning.seeds import evaluation_seeds, is_tuning_seed, tuning_seeds
from flyover.tuning.space import TASK_RANGES
from flyover.tuning.tuner import TuningSettings, pick, tune

RANGES = dict(TASK_RANGES, pop_size=[20, 100])
FLYOVER = str(Path(sys.executable).with_name("flyover"))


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
        smac_seed=0,
    )
    return TuningSettings(**(values | changes))


def _history(run_dir) -> dict:
    return json.loads((Path(run_dir) / "smac" / "0" / "runhistory.json").read_text())


def _finished(history) -> dict:
    """{(config values, instance key): cost} of the finished trials."""
    return {
        (json.dumps(history["configs"][str(e["config_id"])], sort_keys=True), e["instance"]): e["cost"]
        for e in history["data"]
        if e["status"] != 0
    }


def test_tiny_tuning_writes_a_valid_file(instances, tmp_path):
    out = tmp_path / "TUNED.json"
    tune(_settings(instances, tmp_path / "run"), out=out, progress=False)
    tuned = json.loads(out.read_text())
    assert {
        "algorithm",
        "default",
        "incumbent",
        "pareto_configs",
        "trials",
        "instances",
        "seeds",
        "seconds",
        "mode",
        "objectives",
        "failed_trials",
        "rule",
    } <= set(tuned)
    assert tuned["algorithm"] == "nsga2" and tuned["trials"] == 6 and tuned["failed_trials"] == []
    assert tuned["objectives"] == ["hv", "igd+", "count"] and tuned["smac"]["multi_objective"] == "ParEGO"
    assert tuned["default"] == {
        "algorithm": "nsga2",
        "pop_size": 100,
        "cr": 0.9,
        "mp": 1.0,
        "mu": None,
        "mode": "three",
    }
    assert tuned["instances"] == [Path(p).stem for p in instances]
    # honest protocol: only tuning seeds, none of them an evaluation seed
    assert tuned["seeds"] == tuning_seeds(2) and all(is_tuning_seed(s) for s in tuned["seeds"])
    assert not set(tuned["seeds"]) & set(evaluation_seeds(1000))
    history = _history(tmp_path / "run")
    assert {split_key(e["instance"])[1] for e in history["data"]} <= set(tuned["seeds"])
    assert len(history["data"]) == 6 == len(read_journal(tmp_path / "run" / "smac" / "0" / JOURNAL))
    # the incumbent follows the documented rule over the Pareto set, inside the ranges
    pareto = tuned["pareto_configs"]
    assert tuned["incumbent"] in [p["config"] for p in pareto]
    if all(p["indicators"]["tuning_hv_ratio"] == 0 for p in pareto):  # no run in the tuning box
        best = max(pareto, key=lambda p: (-p["indicators"]["igd_plus"], p["trials"]))
    else:
        best = max(
            pareto, key=lambda p: (p["indicators"]["tuning_hv_ratio"], -p["indicators"]["igd_plus"], p["trials"])
        )
    history_hv = [e["additional_info"]["indicators"]["tuning_hv"] for e in _history(tmp_path / "run")["data"]]
    assert tuned["hv_all_zero"] == all(hv == 0 for hv in history_hv)
    assert tuned["hv_zero_share"] == pytest.approx(sum(hv == 0 for hv in history_hv) / len(history_hv))
    assert tuned["incumbent"] == best["config"]
    for p in pareto:
        c = p["config"]
        assert 20 <= c["pop_size"] <= 100 and 0.5 <= c["cr"] <= 1 and 0 <= c["mp"] <= 1
        assert c["mu"] is None or 0 <= c["mu"] <= 0.5
    # what is reported is what ran: rerun one trial of the incumbent and compare its indicators
    config_id = next(
        int(i)
        for i, values in history["configs"].items()
        if values["pop_size"] == tuned["incumbent"]["pop_size"] and values["cr"] == tuned["incumbent"]["cr"]
    )
    entry = next(e for e in history["data"] if e["config_id"] == config_id)
    path, seed = split_key(entry["instance"])
    fixed = tmp_path / "run" / "reference" / f"{Path(path).stem}.json"
    again = target(tuned["incumbent"], path, seed, evaluations=200, reference=str(fixed))
    recorded = entry["additional_info"]["indicators"]
    assert (again["hv"], again["count"]) == (recorded["hv"], recorded["count"])


def test_incumbent_rule_falls_back_to_igd_plus_when_every_hv_is_zero():
    from flyover.tuning.tuner import ConfigSummary

    def summary(hv_ratio, igd, trials, pop):
        return ConfigSummary(
            {"pop_size": pop}, {"hv": hv_ratio, "hv_ratio": hv_ratio, "igd_plus": igd, "count": 3}, trials
        )

    all_zero = [summary(0.0, 0.30, 4, 20), summary(0.0, 0.10, 2, 30), summary(0.0, 0.10, 3, 40)]
    assert pick(all_zero).config == {"pop_size": 40}  # lowest IGD+, then the most trials
    some_hv = [summary(0.0, 0.01, 4, 20), summary(0.2, 0.50, 1, 30), summary(0.2, 0.40, 1, 40)]
    assert pick(some_hv).config == {"pop_size": 40}  # highest HV, then lowest IGD+


def test_cli_warns_when_every_trial_had_hv_zero(instances, tmp_path, capsys, monkeypatch):
    from flyover.cli import main

    params = tmp_path / "params.yaml"
    params.write_text("tuning:\n  ranges: {pop_size: [20, 100], cr: [0.5, 1.0], mp: [0, 1], mu: [0, 0.5]}\n")
    from flyover.tuning.box import TuningBox

    monkeypatch.setattr(TuningBox, "hv", lambda self, F: 0.0)  # no run in the tuning box
    out = tmp_path / "t.json"
    code = main(
        [
            "tune",
            "--algorithm",
            "nsga2",
            "--instances",
            instances[0],
            "--trials",
            "2",
            "--evaluations",
            "120",
            "--seeds",
            "1",
            "--workers",
            "1",
            "--params",
            str(params),
            "--out",
            str(out),
            "--quiet",
        ]
    )
    err = capsys.readouterr().err
    assert code in (0, None), err
    assert json.loads(out.read_text())["hv_all_zero"] is True
    assert err.count("flyover tune: warning: every trial had HV 0") == 1 and err.count("\n") == 1, err


def test_single_objective_hv_mode(instances, tmp_path):
    result = tune(
        _settings(instances, tmp_path / "run", objectives=("hv",), trials=4), out=tmp_path / "t.json", progress=False
    )
    tuned = json.loads((tmp_path / "t.json").read_text())
    assert tuned["objectives"] == ["hv"] and tuned["smac"]["multi_objective"] is None
    assert len(tuned["pareto_configs"]) == 1 and tuned["incumbent"] == tuned["pareto_configs"][0]["config"]
    assert result.trials == 4
    assert all(isinstance(e["cost"], float) for e in _history(tmp_path / "run")["data"])


def test_a_crashing_trial_is_recorded_and_tuning_goes_on(instances, tmp_path, monkeypatch):
    import flyover.solvers.emo.run as run

    real_solve = run.solve

    def solve_failing_for_the_default(instance, config, evaluations, seed, *args, **kwargs):
        # the default configuration's trials (the very first trial), not its pilot runs
        if config.pop_size == 100 and is_tuning_seed(seed):
            raise RuntimeError("solver failure for this configuration")
        return real_solve(instance, config, evaluations, seed, *args, **kwargs)

    monkeypatch.setattr(run, "solve", solve_failing_for_the_default)
    out = tmp_path / "t.json"
    tune(_settings(instances, tmp_path / "run", trials=6), out=out, progress=False)
    tuned = json.loads(out.read_text())
    assert tuned["trials"] == 6
    assert tuned["failed_trials"], "the default's trials crashed"
    for failed in tuned["failed_trials"]:
        assert failed["status"] == "crashed" and "solver failure" in failed["error"]
        assert failed["seed"] in tuned["seeds"]
    assert tuned["incumbent"]["pop_size"] != 100
    statuses = [e["status"] for e in _history(tmp_path / "run")["data"]]
    assert statuses.count(1) == 6 - len(tuned["failed_trials"]) and 0 not in statuses


@pytest.mark.parametrize("stop", [signal.SIGKILL, signal.SIGINT])
def test_resume_after_kill_loses_no_finished_trial(instances, tmp_path, stop):
    run_dir, out = tmp_path / "run", tmp_path / "TUNED.json"
    command = [
        FLYOVER,
        "tune",
        "--algorithm",
        "nsga2",
        "--instances",
        *instances,
        "--trials",
        "8",
        "--evaluations",
        "1500",
        "--seeds",
        "3",
        "--workers",
        "1",
        "--run-dir",
        str(run_dir),
        "--out",
        str(out),
        "--params",
        str(_params(tmp_path)),
        "--smac-seed",
        "0",
    ]
    journal = run_dir / "smac" / "0" / JOURNAL
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 90
    while len(read_journal(journal)) < 3 and time.time() < deadline and process.poll() is None:
        time.sleep(0.02)
    process.send_signal(stop)
    _, err = process.communicate(timeout=60)
    assert process.returncode == (130 if stop == signal.SIGINT else -signal.SIGKILL), err
    assert not out.exists(), "stopped before the end"
    try:  # a kill may cut the run history short while SMAC3 writes it: the journal has it all
        history = _history(run_dir)
    except json.JSONDecodeError:
        assert stop == signal.SIGKILL
        history = {"data": [], "configs": {}}
    before = _finished(history) | {
        (json.dumps(e["config"], sort_keys=True), e["instance"]): e["cost"] for e in read_journal(journal)
    }
    assert 3 <= len(before) < 8
    # on SIGINT SMAC3 saves on the way out, the interrupted trial (if one was running) as RUNNING
    assert [e["status"] for e in history["data"]].count(0) <= (1 if stop == signal.SIGINT else 0)
    rerun = subprocess.run(command, capture_output=True, text=True, timeout=120)
    assert rerun.returncode == 0, rerun.stderr
    after = _finished(_history(run_dir))
    assert all(after.get(key) == cost for key, cost in before.items()), "a finished trial was lost or changed"
    assert len(after) == 8 == json.loads(out.read_text())["trials"]
    assert len(_history(run_dir)["data"]) == 8  # nothing left RUNNING
    assert len(read_journal(journal)) == 8  # no finished trial ran twice


def test_rerun_with_other_settings_is_refused(instances, tmp_path, capsys):
    from flyover.cli import main

    args = [
        "tune",
        "--algorithm",
        "nsga2",
        "--instances",
        *instances,
        "--trials",
        "2",
        "--evaluations",
        "200",
        "--seeds",
        "1",
        "--workers",
        "1",
        "--run-dir",
        str(tmp_path / "run"),
        "--out",
        str(tmp_path / "t.json"),
        "--params",
        str(_params(tmp_path)),
        "--quiet",
    ]
    assert main(args) == 0
    assert main(args) == 0  # the same tuning again: already finished, same result
    capsys.readouterr()  # (a warning when every trial had HV 0 at this tiny budget)
    args[args.index("--evaluations") + 1] = "300"
    assert main(args) == 2
    err = capsys.readouterr().err
    assert "other settings (evaluations differ)" in err and err.count("\n") == 1


def test_dask_cluster_over_tcp(instances, tmp_path):
    from distributed import Client, LocalCluster

    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", protocol="tcp", dashboard_address=":0"
    ) as cluster:
        address = cluster.scheduler_address
        assert address.startswith("tcp://127.0.0.1:")
        with Client(address) as client:
            worker_pids = set(client.run(os.getpid).values())
        out = tmp_path / "t.json"
        tune(
            _settings(instances, tmp_path / "run", trials=6, dask_scheduler=address, workers=2), out=out, progress=False
        )
    tuned = json.loads(out.read_text())
    assert tuned["trials"] == 6 and tuned["smac"]["workers"] == "scheduler"
    pids = {e["additional_info"]["pid"] for e in _history(tmp_path / "run")["data"]}
    assert pids <= worker_pids and os.getpid() not in pids


def test_a_malformed_scheduler_address_is_one_line(instances, tmp_path, capsys):
    from flyover.cli import main

    out = tmp_path / "t.json"
    code = main(
        [
            "tune",
            "--algorithm",
            "nsga2",
            "--instances",
            *instances,
            "--trials",
            "2",
            "--evaluations",
            "200",
            "--seeds",
            "1",
            "--dask-scheduler",
            "notaurl",
            "--params",
            str(_params(tmp_path)),
            "--quiet",
            "--out",
            str(out),
        ]
    )
    err = capsys.readouterr().err
    assert code == 2 and "cannot use the Dask scheduler notaurl" in err and err.count("\n") == 1, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["params.yaml"]  # no TUNED.json, no run folder


def _params(folder: Path) -> Path:
    path = folder / "params.yaml"
    path.write_text("tuning:\n  ranges: {pop_size: [20, 100], cr: [0.5, 1.0], mp: [0.0, 1.0], mu: [0.0, 0.5]}\n")
    return path


def test_walltime_budget_stops_the_tuning(instances, tmp_path):
    started = time.time()
    result = tune(
        _settings(instances, tmp_path / "run", trials=1000, walltime=3.0), out=tmp_path / "t.json", progress=False
    )
    assert 1 <= result.trials < 1000 and time.time() - started < 30
    assert result.seconds >= 3.0


def test_a_supported_front_is_a_reference_not_an_exact_front(instances, tmp_path):
    """--references with supported points: their points join the fixed reference, but they never
    stand in for the exact front (whose nadir would set the HV box)."""
    from flyover.instances.matfile import load
    from flyover.solvers.exact.pareto import pareto_front
    from flyover.solvers.exact.supported import supported_front
    from flyover.solvers.objectives import OBJECTIVES
    from flyover.tuning.tuner import _references

    instance = load(instances[0])
    supported = tmp_path / "supported.json"
    supported.write_text(json.dumps(supported_front(instance, OBJECTIVES, n_weights=6).to_json(instance)))
    exact_file = tmp_path / "exact.json"
    exact_file.write_text(json.dumps(pareto_front(instance, OBJECTIVES).to_json(instance)))
    exact, seen = _references(_settings(instances, tmp_path / "run", references=(str(supported),)))
    assert exact == {} and len(seen[instances[0]]) == 1
    exact, seen = _references(_settings(instances, tmp_path / "run", references=(str(exact_file),)))
    assert exact == {instances[0]: str(exact_file)} and seen == {}


def test_one_worker_tuning_is_reproducible(instances, tmp_path):
    """workers: 1 runs the trials in order, so the same settings give the same trials and the
    same incumbent (with 2 workers the order in which results arrive steers SMAC3)."""
    files = []
    for attempt in ("a", "b"):
        out = tmp_path / f"{attempt}.json"
        tune(_settings(instances, tmp_path / attempt, trials=5), out=out, progress=False)
        files.append(out)
    first, second = (json.loads(f.read_text()) for f in files)
    assert first["incumbent"] == second["incumbent"]
    assert first["pareto_configs"] == second["pareto_configs"]
    assert _finished(_history(tmp_path / "a")) == _finished(_history(tmp_path / "b"))


def test_a_tuning_of_the_flyover_set_configures_components(instances, tmp_path):
    out = tmp_path / "TUNED.json"
    tune(_settings(instances, tmp_path / "run", operators="flyover", trials=4), out=out, progress=False)
    tuned = json.loads(out.read_text())
    assert tuned["default"]["operators"] == "flyover" and tuned["default"]["init"] == "seeded"
    assert tuned["incumbent"]["operators"] == "flyover"
    configs = _history(tmp_path / "run")["configs"].values()
    assert all({"init", "mutation", "crossover"} <= set(c) for c in configs)
    from flyover.solvers.emo.run import RunConfig

    RunConfig(**tuned["incumbent"]).validate()


def test_given_supported_points_make_the_same_fixed_reference_as_recomputing_them(instances, tmp_path):
    """The study's reference stage computes each instance's supported points once; a tuning handed
    them (``TuningSettings.supported``) writes the same fixed IGD+ reference, byte for byte, as a
    tuning computing them itself, and refuses another instance's points."""
    from flyover.core.errors import InputError
    from flyover.core.io import write_json
    from flyover.instances.matfile import load
    from flyover.tuning.reference import supported_points
    from flyover.tuning.tuner import _fixed_references

    alone = _fixed_references(_settings(instances, tmp_path / "alone"), {}, {})
    given = []
    for path in instances:
        instance = load(path)
        points = {"instance": instance.name, "points": supported_points(instance).tolist()}
        given.append((path, str(write_json(tmp_path / f"{instance.name}.supported.json", points, indent=None))))
    handed = _fixed_references(_settings(instances, tmp_path / "handed", supported=tuple(given)), {}, {})
    assert set(alone) == set(handed) == set(instances)
    for path in instances:
        assert Path(alone[path]).read_bytes() == Path(handed[path]).read_bytes()
    swapped = ((instances[0], given[1][1]), (instances[1], given[0][1]))
    with pytest.raises(InputError, match="supported points of"):
        _fixed_references(_settings(instances, tmp_path / "swapped", supported=swapped), {}, {})
    assert (
        _settings(instances, tmp_path / "x", supported=tuple(given)).identity()
        == _settings(instances, tmp_path / "x").identity()
    )


@pytest.mark.parametrize("trials, stop", [(2, 1), (4, 2)])
def test_a_resumed_tuning_keeps_its_budget_and_its_incumbent(instances, tmp_path, monkeypatch, trials, stop):
    """Interrupted after ``stop`` trials while one more finishes (made deterministic as issue 24
    did: its journal line appended before the rerun), then resumed: no trial beyond the target,
    the trials done before are not redone, and the incumbent is the uninterrupted tuning's."""
    from contextlib import contextmanager

    from flyover.tuning import tuner

    whole = tune(_settings(instances, tmp_path / "whole", trials=trials), progress=False)
    journal = tmp_path / "cut" / "smac" / "0" / JOURNAL

    @contextmanager
    def stopped():  # Ctrl-C seen once ``stop`` trials are in the journal
        yield lambda: len(read_journal(journal)) >= stop

    with monkeypatch.context() as patch:
        patch.setattr(tuner, "_interrupts_noted", stopped)
        with pytest.raises(KeyboardInterrupt):
            tune(_settings(instances, tmp_path / "cut", trials=trials), progress=False)
    assert len(read_journal(journal)) == stop == len(_history(tmp_path / "cut")["data"])
    finished = (tmp_path / "whole" / "smac" / "0" / JOURNAL).read_text().splitlines()[stop]
    with journal.open("a") as lines:  # the trial that finished during the interrupt
        lines.write(finished + "\n")
    resumed = tune(_settings(instances, tmp_path / "cut", trials=trials), progress=False)
    assert resumed.trials == trials == len(read_journal(journal)) == len(_history(tmp_path / "cut")["data"])
    done = [(json.dumps(e["config"], sort_keys=True), e["instance"], e["cost"]) for e in read_journal(journal)]
    uninterrupted = [
        (json.dumps(e["config"], sort_keys=True), e["instance"], e["cost"])
        for e in read_journal(tmp_path / "whole" / "smac" / "0" / JOURNAL)
    ]
    assert done[: stop + 1] == uninterrupted[: stop + 1]
    assert resumed.incumbent == whole.incumbent
