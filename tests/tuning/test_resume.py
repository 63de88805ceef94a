"""Repair of a SMAC3 run folder left by a kill: RUNNING trials dropped, journal trials restored,
files cut short replaced; SMAC3 then loads it and the intensifier rebuilds its incumbents."""

from __future__ import annotations

import json
from types import SimpleNamespace

from flyover.core.io import write_json
from flyover.tuning.resume import append_journal, journal_entry, read_journal, repair

A, B, C = ({"cr": 0.9, "mp": 1.0, "mu_rule": "per_length", "pop_size": p} for p in (100, 50, 70))


def _entry(config_id, instance, status=1, cost=(0.5, 0.1, -3.0)):
    return {
        "config_id": config_id,
        "instance": instance,
        "seed": 7,
        "budget": None,
        "cost": list(cost),
        "time": 1.0,
        "cpu_time": 1.0,
        "status": status,
        "starttime": 0.0,
        "endtime": 1.0,
        "additional_info": {},
    }


def _folder(tmp_path):
    folder = tmp_path / "smac" / "0"
    history = {
        "stats": {"submitted": 4, "finished": 2, "running": 2},
        "data": [
            _entry(1, "a::1"),
            _entry(1, "b::1"),
            _entry(2, "a::1", status=0, cost=()),
            _entry(2, "b::1", status=0, cost=()),
        ],
        "configs": {"1": A, "2": B},
        "config_origins": {"1": "Default", "2": "Random"},
    }
    write_json(folder / "runhistory.json", history)
    return folder


def test_running_trials_dropped_and_journal_restored(tmp_path):
    folder = _folder(tmp_path)
    journal = folder / "trials.jsonl"
    value = SimpleNamespace(
        cost=[0.4, 0.2, -2.0],
        time=2.0,
        cpu_time=2.0,
        status=1,
        starttime=0.0,
        endtime=2.0,
        additional_info={"indicators": {}},
    )
    append_journal(journal, journal_entry(A, "a::1", 7, value) | {"cost": [0.5, 0.1, -3.0]})  # already saved
    append_journal(journal, journal_entry(B, "a::1", 7, value))  # finished after the last save
    append_journal(journal, journal_entry(C, "b::1", 7, value))  # a config SMAC3 never saved
    with open(journal, "a") as file:
        file.write('{"config": {"cr": 0.')  # the kill cut this line short
    (folder / "intensifier.json").write_text('{"incumbent_ids": [1, 2')
    report = repair(folder, journal)
    history = json.loads((folder / "runhistory.json").read_text())
    assert report.dropped_running == 2 and report.restored == 2 and report.kept == 2
    assert history["stats"] == {"submitted": 4, "finished": 4, "running": 0}
    assert all(e["status"] != 0 for e in history["data"])
    assert history["configs"]["3"] == C
    keys = sorted((e["config_id"], e["instance"]) for e in history["data"])
    assert keys == [(1, "a::1"), (1, "b::1"), (2, "a::1"), (3, "b::1")]
    assert "intensifier.json" in report.replaced and "optimization.json" in report.replaced
    assert len(read_journal(journal)) == 3


def test_unreadable_run_history_is_rebuilt_from_the_journal(tmp_path):
    folder = _folder(tmp_path)
    (folder / "runhistory.json").write_text('{"stats": {"submitted"')
    journal = folder / "trials.jsonl"
    value = SimpleNamespace(
        cost=[0.4, 0.2, -2.0],
        time=2.0,
        cpu_time=2.0,
        status=3,
        starttime=0.0,
        endtime=2.0,
        additional_info={"error": "RuntimeError()"},
    )
    append_journal(journal, journal_entry(A, "a::1", 7, value))
    append_journal(journal, journal_entry(B, "b::1", 7, value))
    repair(folder, journal)
    history = json.loads((folder / "runhistory.json").read_text())
    assert history["stats"]["finished"] == 2 and history["configs"] == {"1": A, "2": B}
    assert [e["status"] for e in history["data"]] == [3, 3]


def test_nothing_to_repair(tmp_path):
    report = repair(tmp_path / "smac" / "0", tmp_path / "smac" / "0" / "trials.jsonl")
    assert report.kept == report.restored == report.dropped_running == 0
    assert not (tmp_path / "smac").exists()


def test_a_journal_line_that_is_not_a_trial_is_dropped_and_named(tmp_path):
    folder = _folder(tmp_path)
    journal = folder / "trials.jsonl"
    value = SimpleNamespace(
        cost=[0.4, 0.2, -2.0], time=2.0, cpu_time=2.0, status=1, starttime=0.0, endtime=2.0, additional_info={}
    )
    append_journal(journal, journal_entry(B, "a::1", 7, value))
    with open(journal, "a") as file:
        file.write('{"x": 1}\n[]\n{"config": {}, "instance": 3}\n')
    append_journal(journal, journal_entry(C, "b::1", 7, value))
    write_json(folder / "intensifier.json", {"incumbent_ids": [1], "rejected_config_ids": [], "state": {}})
    report = repair(folder, journal)
    assert report.dropped_lines == (2, 3, 4) and report.restored == 2
    assert report.restored_configs == (B, C)
    assert [e["config"] for e in read_journal(journal)] == [B, C] and '"x"' not in journal.read_text()
    assert repair(folder, journal).dropped_lines == ()  # named once: the journal keeps only its trials


def test_a_run_history_not_of_smac3s_shape_is_rebuilt_from_the_journal(tmp_path):
    folder = _folder(tmp_path)
    (folder / "runhistory.json").write_text('{"data": [{"x": 1}], "configs": {}}')
    journal = folder / "trials.jsonl"
    value = SimpleNamespace(cost=0.5, time=1.0, cpu_time=1.0, status=1, starttime=0.0, endtime=1.0, additional_info={})
    append_journal(journal, journal_entry(A, "a::1", 7, value))
    repair(folder, journal)
    history = json.loads((folder / "runhistory.json").read_text())
    assert history["configs"] == {"1": A} and history["stats"]["finished"] == 1


def test_a_cut_or_malformed_tuning_curve_line_is_dropped(tmp_path, capsys):
    """A kill during the trajectory's append leaves its last line cut: dropped without a word (it
    used to stop every rerun with a traceback); a complete line that is no curve point (a value
    edited to a string) is dropped with one line naming the file, never copied into TUNED.json."""
    from flyover.tuning.results import read_trajectory

    point = {"trials": 3, "hv_ratio": 0.5, "igd_plus": 0.1, "count": 7.0, "config_trials": 2, "config": {"a": 1}}
    path = tmp_path / "trajectory.jsonl"
    good = json.dumps(point)
    path.write_text(good + "\n" + json.dumps(dict(point, trials="3")) + "\n" + good + "\n" + good[:20])
    assert read_trajectory(path) == [point, point]
    err = capsys.readouterr().err
    assert err == f"tuning: {path}: line 2 is not a point of the tuning curve (dropped)\n"


def test_a_rebuilt_run_history_resets_the_intensifier_whose_ids_it_renumbered(tmp_path):
    """An emptied runhistory.json is rebuilt from the journal with its configurations numbered in
    the journal's order; a kept intensifier.json naming the old numbers would make another
    configuration the incumbent (the default, in the case found), so it is replaced and rebuilds
    its incumbents from the history. An intact history keeps a consistent intensifier."""
    folder = _folder(tmp_path)
    journal = folder / "trials.jsonl"
    value = SimpleNamespace(cost=[0.4, 0.2, -2.0], time=2.0, cpu_time=2.0, status=1, starttime=0.0, endtime=2.0)
    value.additional_info = {}
    for config in (A, B, C):
        append_journal(journal, journal_entry(config, "a::1", 7, value))
    state = {"incumbent_ids": [3], "rejected_config_ids": [1], "incumbents_changed": 2, "trajectory": []}
    write_json(folder / "intensifier.json", dict(state, state={"queue": []}))
    write_json(folder / "optimization.json", {"used_walltime": 1.0, "finished": False})
    assert "intensifier.json" not in repair(folder, journal).replaced  # ids 1..3 are the history's
    (folder / "runhistory.json").write_text("")
    report = repair(folder, journal)
    intensifier = json.loads((folder / "intensifier.json").read_text())
    assert "intensifier.json" in report.replaced and intensifier["incumbent_ids"] == []
    assert report.restored_configs == (A, B, C)  # every trial told again: the incumbents rebuilt
    assert json.loads((folder / "runhistory.json").read_text())["configs"] == {"1": A, "2": B, "3": C}
