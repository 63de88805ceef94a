"""The study's progress line: runs done of the plan's total, the current stage, elapsed time and
the ETA of the plan's model, kept in data/progress.json across the stages' processes."""

from __future__ import annotations

import copy
import io
import json
from pathlib import Path

import pytest
import yaml

from flyover.pipeline import progress
from flyover.pipeline.params import parse
from flyover.pipeline.plan import Plan

ROOT = Path(__file__).resolve().parents[2]
RAW = yaml.safe_load((ROOT / "params.yaml").read_text())


def _params(only=None):
    raw = copy.deepcopy(RAW)
    raw.update(algorithms=["nsga2", "spea2"], only=only)
    return parse(raw, "tiny")


def _plan() -> Plan:
    # 2 algorithms: 10 tuning runs and 40 evaluation runs each; the model's seconds per stage
    return Plan(
        instances=[],
        missing_public=[],
        references=3,
        exact_references=3,
        approximate_references=0,
        tuning_runs=20,
        evaluation_runs=80,
        seconds={"instances": 1.0, "reference": 60.0, "tuning": 1200.0, "evaluation": 2400.0, "report": 40.0},
        rate_50=3e-4,
        calibrated=False,
    )


class Terminal(io.StringIO):
    def isatty(self):
        return True


def test_the_line_counts_runs_of_the_plan_and_the_eta_follows_its_model(tmp_path):
    state_file, clock = tmp_path / "progress.json", [1000.0]
    params = _params()
    progress.start(params, _plan(), state_file, now=1000.0)
    log = io.StringIO()
    with progress.stage_progress(params, "reference", 3, state_file, log, lambda: clock[0]) as stage:
        stage.advance(3)
    with progress.stage_progress(params, "tune@nsga2", 10, state_file, log, lambda: clock[0]) as stage:
        clock[0] += 600
        stage.advance(5)
        assert json.loads(state_file.read_text())["stages"]["tune@nsga2"]["done"] == 5
    lines = log.getvalue().splitlines()
    # left by the model: half of one tuning (300 s), the other (600 s), 2 x 1200 s of evaluation, 40 s
    # of report: 3340 s; the 5 runs took 600 s where the model said 300 s, so the ETA is twice that
    assert lines[-2] == "study 5/100 runs | tune@nsga2 5/10 | elapsed 10 min | ETA 1 h 51 min"
    assert lines[-1].startswith("study 10/100 runs | tune@nsga2 10/10 |")  # closed: the stage is done
    state = json.loads(state_file.read_text())
    assert not state["finished"] and state["stages"]["tune@nsga2"]["done"] == 10

    terminal = Terminal()
    with progress.stage_progress(params, "evaluate@nsga2", 40, state_file, terminal) as stage:
        stage.advance(40)
    assert terminal.getvalue().count("\r") == 3 and terminal.getvalue().endswith("\n")
    terminal = Terminal()
    with progress.stage_progress(params, "evaluate@nsga2", 40, state_file, terminal) as stage:
        stage.say("a line of the stage's own")  # clears the progress line, which follows it again
    assert "\r\033[K" in terminal.getvalue() and terminal.getvalue().count("\r") == 4
    assert "study 50/100 runs | evaluate@nsga2 40/40" in terminal.getvalue()


def test_a_stage_alone_starts_a_new_study_when_the_last_one_finished_or_differs(tmp_path):
    state_file = tmp_path / "progress.json"
    params = _params()
    progress.start(params, _plan(), state_file, now=5.0)
    with progress.stage_progress(params, "report", 1, state_file, io.StringIO()):
        pass
    assert json.loads(state_file.read_text())["finished"]  # the report is the last stage
    assert progress.current(params, state_file)["started"] > 5.0  # a new study, from the plan
    progress.start(params, _plan(), state_file, now=7.0)
    assert progress.current(params, state_file)["started"] == 7.0
    assert progress.current(_params("12x12"), state_file)["started"] > 7.0  # another part of the study


def test_durations_read_as_a_person_would_say_them():
    assert [progress.duration(s) for s in (0, 59.4, 61, 3599, 3600, 5 * 3600 + 7 * 60)] == [
        "0 s",
        "59 s",
        "1 min",
        "1 h 00 min",
        "1 h 00 min",
        "5 h 07 min",
    ]


def test_the_last_stage_records_when_the_study_finished_and_the_load_it_ran_at(tmp_path, monkeypatch):
    state_file, clock = tmp_path / "progress.json", [1000.0]
    loads = iter([2.0, 6.0, 4.0, 3.0])
    monkeypatch.setattr(progress.os, "getloadavg", lambda: (next(loads), 0.0, 0.0))
    params = _params()
    progress.start(params, _plan(), state_file, now=1000.0)
    for stage, minutes in [("reference", 1), ("evaluate@nsga2", 2), ("report", 3)]:
        with progress.stage_progress(params, stage, 1, state_file, io.StringIO(), lambda: clock[0]) as running:
            clock[0] += 60 * minutes
            running.advance(1)
    state = json.loads(state_file.read_text())
    assert state["finished"] and state["finished_at"] == 1000.0 + 360
    # one sample a minute at most: at the first update and at the three advances, a minute or more apart
    assert state["load"]["samples"] == 4 and state["load"]["max"] == 6.0 and state["load"]["sum"] == 15.0


def test_the_eta_learns_the_observed_pace_and_leaves_cached_runs_out(tmp_path):
    """On a loaded machine the ETA said "2 min" for 9 minutes: it followed the plan's model only."""
    state_file, clock = tmp_path / "progress.json", [1000.0]
    params = _params()
    progress.start(params, _plan(), state_file, now=1000.0)
    log = io.StringIO()
    with progress.stage_progress(params, "evaluate@nsga2", 40, state_file, log, lambda: clock[0]) as stage:
        stage.advance(20)  # cached: counted at once
        for _ in range(4):
            clock[0] += 180  # the model: 2400 / 2 / 40 = 30 s a run; here 180 s, six times as long
            stage.advance()
        state = json.loads(state_file.read_text())
        assert state["pace"] == pytest.approx(6.0)
        left = sum(s["seconds"] * max(0.0, 1 - s["done"] / s["total"]) for s in state["stages"].values())
        assert progress.line(state, "evaluate@nsga2", clock[0]).endswith(f"ETA {progress.duration(6.0 * left)}")
    with progress.stage_progress(params, "evaluate@spea2", 40, state_file, log, lambda: clock[0]) as stage:
        assert json.loads(state_file.read_text())["pace"] == pytest.approx(6.0)  # kept for the next stage
        clock[0] += 60
        stage.advance(2)  # 30 s a run, as the model says
        assert json.loads(state_file.read_text())["pace"] == pytest.approx(1.0)
