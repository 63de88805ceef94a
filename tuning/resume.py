"""Resume support: a journal of finished trials, and the repair of SMAC3's run folder before a rerun.

SMAC3 continues a run from ``runhistory.json`` when the scenario is unchanged (``overwrite=False``),
but after a kill the folder can hold (a) trials still marked RUNNING, which SMAC3 would count as
submitted and wait for forever, (b) a trial that finished after the last save, or (c) a file cut
short by the kill (SMAC3 writes its files in place). So every finished trial is also appended to
``trials.jsonl`` (flushed and fsync'ed) before SMAC3 saves, and ``repair`` rewrites the run history
before SMAC3 reads it: RUNNING entries dropped, journal trials restored, counters recomputed, and
unreadable intensifier/optimisation files replaced by empty states (the intensifier rebuilds its
incumbents from the run history).
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from pathlib import Path

from flyover.core.io import atomic_path, open_to_append, write_json

RUNNING = 0  # smac.runhistory.StatusType.RUNNING
JOURNAL = "trials.jsonl"


# ---- the journal --------------------------------------------------------------------------------


def journal_entry(config: dict, instance: str, seed: int, value) -> dict:
    return {
        "config": config,
        "instance": instance,
        "seed": seed,
        "budget": None,
        "cost": value.cost,
        "time": value.time,
        "cpu_time": value.cpu_time,
        "status": int(value.status),
        "starttime": value.starttime,
        "endtime": value.endtime,
        "additional_info": value.additional_info,
    }


def append_journal(path: Path, entry: dict) -> None:
    with open_to_append(path) as journal:
        journal.write(json.dumps(entry) + "\n")
        journal.flush()
        os.fsync(journal.fileno())


def read_journal(path: Path) -> list[dict]:
    """Entries of the journal; a last line cut short by a kill, and any line that is not a
    finished trial (:func:`checked_journal`), are skipped."""
    return checked_journal(path)[0]


def checked_journal(path: Path) -> tuple[list[dict], list[int]]:
    """(the journal's trials, the numbers of its complete lines that are not one): a trial is
    never taken from a line of another shape, however it got there; a last line cut short by a
    kill (no newline at its end) is dropped without a word."""
    try:
        text = path.read_text()
    except FileNotFoundError:
        return [], []
    except (OSError, UnicodeDecodeError):
        return [], [0]
    return json_lines(text, is_trial)


def json_lines(text: str, accept) -> tuple[list, list[int]]:
    """(the JSON values of ``text``'s lines that ``accept`` takes, the numbers of its complete
    lines that are not one): a last line cut short by a kill (no newline at its end) is neither."""
    entries, bad = [], []
    lines = text.split("\n")
    for number, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            entry = json.loads(line)
        except (ValueError, RecursionError):
            entry = None
        if accept(entry):
            entries.append(entry)
        elif number < len(lines):  # a complete line (the last, cut short, has no newline)
            bad.append(number)
    return entries, bad


def is_trial(entry) -> bool:
    """Whether ``entry`` is a journal entry of a finished trial (``journal_entry``'s fields and types)."""

    def number(value, finite=True) -> bool:
        return not isinstance(value, bool) and isinstance(value, (int, float)) and (not finite or math.isfinite(value))

    if not isinstance(entry, dict) or set(entry) != JOURNAL_FIELDS:
        return False
    cost = entry["cost"]
    costs = cost if isinstance(cost, list) and cost else [cost]
    return (
        isinstance(entry["config"], dict)
        and isinstance(entry["instance"], str)
        and isinstance(entry["seed"], int)
        and not isinstance(entry["seed"], bool)
        and (entry["budget"] is None or number(entry["budget"]))
        and all(number(c, finite=False) and not math.isnan(c) for c in costs)
        and all(number(entry[k]) for k in ("time", "cpu_time", "starttime", "endtime"))
        and isinstance(entry["status"], int)
        and not isinstance(entry["status"], bool)
        and entry["status"] != RUNNING
        and isinstance(entry["additional_info"], dict)
    )


JOURNAL_FIELDS = frozenset(
    ("config", "instance", "seed", "budget", "cost", "time", "cpu_time", "status", "starttime", "endtime")
    + ("additional_info",)
)


# ---- repair -------------------------------------------------------------------------------------


@dataclass
class Repair:
    kept: int = 0
    dropped_running: int = 0
    restored: int = 0
    replaced: tuple[str, ...] = ()
    dropped_lines: tuple[int, ...] = ()  # journal lines that were not a finished trial (removed)
    # the configurations whose trials the intensifier is to be told of, in order: the restored
    # trials', or every trial's when its state was replaced
    restored_configs: tuple[dict, ...] = ()


def repair(smac_folder: Path, journal: Path) -> Repair:
    """Make ``smac_folder`` consistent with every finished trial before SMAC3 resumes from it."""
    report = Repair()
    history_path = smac_folder / "runhistory.json"
    entries, bad = checked_journal(journal)
    if bad:  # kept out of every later resume too: the journal keeps only its trials
        with atomic_path(journal) as partial:
            partial.write_text("".join(json.dumps(e) + "\n" for e in entries))
        report.dropped_lines = tuple(bad)
    if not history_path.exists() and not entries:
        return report
    history = _history(history_path)
    rebuilt = history is None  # from the journal alone: its configurations numbered anew
    history = history or {"stats": {}, "data": [], "configs": {}, "config_origins": {}}
    finished = [e for e in history["data"] if e["status"] != RUNNING]
    report.dropped_running = len(history["data"]) - len(finished)
    keys = {_key(e) for e in finished}
    for entry in entries:
        config_id = _config_id(history, entry["config"])
        row = {k: v for k, v in entry.items() if k != "config"} | {"config_id": config_id}
        if _key(row) not in keys:
            finished.append(row)
            keys.add(_key(row))
            report.restored += 1
            report.restored_configs += (entry["config"],)
    report.kept = len(finished) - report.restored
    n = len(finished)
    history.update(data=finished, stats={"submitted": n, "finished": n, "running": 0})
    write_json(history_path, history, indent=None)
    report.replaced = _replace_unreadable(smac_folder, stale_ids=rebuilt or not _ids_known(smac_folder, history))
    if "intensifier.json" in report.replaced:  # its incumbents rebuilt from every trial, in the history's order
        report.restored_configs = tuple(history["configs"][str(e["config_id"])] for e in finished)
    return report


def _ids_known(smac_folder: Path, history: dict) -> bool:
    """Whether every configuration id the intensifier's state names is one of the run history's."""
    state = _read(smac_folder / "intensifier.json")
    if not isinstance(state, dict):
        return True  # unreadable: replaced anyway
    named = [*(state.get("incumbent_ids") or []), *(state.get("rejected_config_ids") or [])]
    return all(str(i) in history["configs"] for i in named)


def _replace_unreadable(smac_folder: Path, stale_ids: bool = False) -> tuple[str, ...]:
    """Replace the unreadable state files by empty states, and the intensifier's when its
    configuration ids no longer name the run history's (``stale_ids``): it then rebuilds its
    incumbents from the run history, where a stale id would silently name another configuration."""
    empty = {
        "intensifier.json": {
            "incumbent_ids": [],
            "rejected_config_ids": [],
            "incumbents_changed": 0,
            "trajectory": [],
            "state": {"queue": []},
        },
        "optimization.json": {
            "used_walltime": 0.0,
            "used_target_function_walltime": 0.0,
            "used_target_function_cputime": 0.0,
            "last_update": 0.0,
            "finished": False,
        },
    }
    replaced = []
    for name, state in empty.items():
        if _read(smac_folder / name) is None or (stale_ids and name == "intensifier.json"):
            write_json(smac_folder / name, state)
            replaced.append(name)
    return tuple(replaced)


def _read(path: Path):
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def _history(path: Path) -> dict | None:
    """The run history when it is of SMAC3's shape (else None: it is rebuilt from the journal)."""
    history = _read(path)
    if not (
        isinstance(history, dict)
        and isinstance(history.get("data"), list)
        and isinstance(history.get("configs"), dict)
        and all(isinstance(c, dict) for c in history["configs"].values())
    ):
        return None
    for entry in history["data"]:
        if not (
            isinstance(entry, dict)
            and isinstance(entry.get("config_id"), int)
            and str(entry["config_id"]) in history["configs"]
            and isinstance(entry.get("instance"), str)
            and isinstance(entry.get("seed"), int)
            and isinstance(entry.get("status"), int)
        ):
            return None
    history.setdefault("config_origins", {})
    return history


def _key(entry: dict) -> tuple:
    return int(entry["config_id"]), entry["instance"], entry["seed"], entry.get("budget")


def _config_id(history: dict, values: dict) -> int:
    for config_id, stored in history["configs"].items():
        if stored == values:
            return int(config_id)
    config_id = max((int(i) for i in history["configs"]), default=0) + 1
    history["configs"][str(config_id)] = values
    history.setdefault("config_origins", {})[str(config_id)] = "Journal"
    return config_id
