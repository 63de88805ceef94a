"""One study-level progress line while `dvc repro` runs the stages one after another.

``flyover study`` starts ``data/progress.json`` from the plan (per stage: its units — reference
fronts, tuning target runs, evaluation runs — and its seconds by the plan's model); each stage
counts its finished units there (a cached one counts at once) and prints one line for the whole
study, rewritten in place on a terminal, every ``LOG_SECONDS`` otherwise:

    study 412/2700 runs | evaluate@nsga2 130/400 | elapsed 1 h 12 min | ETA 38 min

The ETA is the plan's model seconds of what is left (each stage's share not yet done), times the
pace observed so far: the wall time a stage took for the units it computed over the model's
seconds for them (units counted in its first ``CACHED_SECONDS`` came from its cache and are left
out), kept in the file for the stages that follow (a loaded machine's "2 min" becomes 9). A stage
run by `dvc repro` alone starts the file itself when it is missing, belongs to another profile
or selection, or the last study finished.
"""

from __future__ import annotations

import json
import os
import sys
import threading
import time
from contextlib import contextmanager
from pathlib import Path

from flyover.core.io import write_json
from flyover.pipeline import layout

STATE = layout.PROGRESS
LOG_SECONDS = 60.0  # without a terminal: a line at most this often (and at each stage's end)
RUN_STAGES = ("tune", "evaluate")  # the stages whose units are target runs
CACHED_SECONDS = 2.0  # units a stage counts this soon after it starts were cached, not computed
PACE_UNITS = 2  # computed units a stage needs before its pace replaces the one known so far
PACE_RANGE = (0.05, 50.0)  # the pace is kept within these bounds (a stalled or an instant unit)


def fingerprint(params) -> dict:
    return {"profile": params.profile, "only": list(getattr(params, "only", ())), "algorithms": list(params.algorithms)}


def planned_stages(params, plan) -> dict:
    """Stage -> {"total": units, "seconds": model seconds, "done": 0}, in dvc.yaml's order."""
    n = len(params.algorithms)
    stages = {"reference": (plan.references, plan.seconds["reference"])}
    stages.update({f"tune@{a}": (plan.tuning_runs // n, plan.seconds["tuning"] / n) for a in params.algorithms})
    stages.update(
        {f"evaluate@{a}": (plan.evaluation_runs // n, plan.seconds["evaluation"] / n) for a in params.algorithms}
    )
    stages["report"] = (1, plan.seconds["report"])
    return {
        name: {"total": int(total), "seconds": float(seconds), "done": 0} for name, (total, seconds) in stages.items()
    }


def start(params, plan, state_file: Path = STATE, now: float | None = None) -> dict:
    state = {
        "study": fingerprint(params),
        "started": time.time() if now is None else now,
        "finished": False,
        "stages": planned_stages(params, plan),
    }
    write_json(state_file, state)
    return state


def current(params, state_file: Path = STATE) -> dict:
    """The running study's state; a new one from the plan when there is none for these params."""
    try:
        state = json.loads(Path(state_file).read_text())
        if state["study"] == fingerprint(params) and not state["finished"]:
            return state
    except (OSError, ValueError, KeyError, TypeError):
        pass
    from flyover.pipeline.plan import make_plan

    return start(params, make_plan(params), state_file)


def line(state: dict, stage: str, now: float) -> str:
    stages = state["stages"]
    runs = {name: s for name, s in stages.items() if name.split("@")[0] in RUN_STAGES}
    done = sum(min(s["done"], s["total"]) for s in runs.values())
    left = sum(s["seconds"] * max(0.0, 1 - s["done"] / s["total"]) if s["total"] else 0.0 for s in stages.values())
    left *= state.get("pace", 1.0)
    this = stages.get(stage, {"done": 0, "total": 0})
    return (
        f"study {done}/{sum(s['total'] for s in runs.values())} runs | {stage} {this['done']}/{this['total']} | "
        f"elapsed {duration(now - state['started'])} | ETA {duration(left)}"
    )


def duration(seconds: float) -> str:
    seconds = max(0, round(seconds))
    if seconds < 60:
        return f"{seconds} s"
    minutes = round(seconds / 60)
    return f"{minutes} min" if minutes < 60 else f"{minutes // 60} h {minutes % 60:02d} min"


LOAD_SECONDS = 60.0  # the machine's load average is sampled at most this often


class StageProgress:
    """A stage's share of the study's progress: ``advance`` after each finished unit."""

    def __init__(self, state: dict, stage: str, total: int, state_file: Path, stream, clock=time.time):
        self.state, self.stage, self.state_file, self.stream, self.clock = state, stage, state_file, stream, clock
        planned = state["stages"].setdefault(stage, {"seconds": 0.0})
        planned.update(total=int(total), done=0)
        self.terminal = bool(getattr(stream, "isatty", lambda: False)())
        self.last_printed = None
        self.began = clock()
        self.cached, self.cached_at = 0, self.began  # units counted at the start: from the cache
        self.lock = threading.Lock()  # a stage may count from a second thread
        self._update()

    @property
    def done(self) -> int:
        return self.state["stages"][self.stage]["done"]

    def advance(self, units: int = 1) -> None:
        if units:
            with self.lock:
                self.state["stages"][self.stage]["done"] += units
                self._learn_pace(self.clock())
                self._update()

    def _learn_pace(self, now: float) -> None:
        stage = self.state["stages"][self.stage]
        if now - self.began <= CACHED_SECONDS:
            self.cached, self.cached_at = stage["done"], now
            return
        computed = stage["done"] - self.cached
        if computed < PACE_UNITS or not stage["total"] or stage["seconds"] <= 0:
            return
        modelled = stage["seconds"] * computed / stage["total"]
        low, high = PACE_RANGE
        self.state["pace"] = min(high, max(low, (now - self.cached_at) / modelled))

    def say(self, message: str) -> None:
        """Print one line of the stage's own (stdout) above the progress line."""
        with self.lock:
            if self.terminal:
                self.stream.write("\r\033[K")
                self.stream.flush()
            print(message, flush=True)
            if self.terminal:
                self._update()

    def close(self) -> None:
        stages = self.state["stages"]
        stages[self.stage]["done"] = max(stages[self.stage]["done"], stages[self.stage]["total"])
        self.state["finished"] = self.stage == list(stages)[-1]
        if self.state["finished"]:
            self.state["finished_at"] = self.clock()
        self._update(force=True)
        if self.terminal:
            self.stream.write("\n")
            self.stream.flush()

    def _sample_load(self, now: float) -> None:
        """Keep the 1-minute load average's mean and maximum over the study (a published result
        states the load it was measured at)."""
        load = self.state.setdefault("load", {"samples": 0, "sum": 0.0, "max": 0.0, "at": None})
        if load["at"] is not None and now - load["at"] < LOAD_SECONDS:
            return
        try:
            value = os.getloadavg()[0]
        except OSError:
            return
        load.update(samples=load["samples"] + 1, sum=load["sum"] + value, max=max(load["max"], value), at=now)

    def _update(self, force: bool = False) -> None:
        now = self.clock()
        self._sample_load(now)
        write_json(self.state_file, self.state)
        if self.terminal:
            self.stream.write("\r" + line(self.state, self.stage, now).ljust(100))
        elif force or self.last_printed is None or now - self.last_printed >= LOG_SECONDS:
            self.stream.write(line(self.state, self.stage, now) + "\n")
            self.last_printed = now
        else:
            return
        self.stream.flush()


@contextmanager
def stage_progress(params, stage: str, total: int, state_file: Path = STATE, stream=None, clock=time.time):
    """The study's progress while ``stage`` finishes its ``total`` units (printed on stderr)."""
    progress = StageProgress(
        current(params, state_file), stage, total, Path(state_file), sys.stderr if stream is None else stream, clock
    )
    yield progress
    progress.close()
