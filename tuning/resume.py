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
import os
from dataclasses import dataclass
from pathlib import Path

from flyover.core.io import write_json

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
    with open(path, "a") as journal:
        journal.write(json.dumps(entry) + "\n")
        journal.flush()
        os.fsync(journal.fileno())


def read_journal(path: Path) -> list[dict]:
    """Entries of the journal; a last line cut short by a kill is skipped."""
    if not path.exists():
        return []
    entries = []
    for line in path.read_text().splitlines():
        try:
            entries.append(json.loads(line))
        except json.JSONDecodeError:
            continue
    return entries


# ---- repair -------------------------------------------------------------------------------------


@dataclass
class Repair:
    kept: int = 0
    dropped_running: int = 0
    restored: int = 0
    replaced: tuple[str, ...] = ()


def repair(smac_folder: Path, journal: Path) -> Repair:
    """Make ``smac_folder`` consistent with every finished trial before SMAC3 resumes from it."""
    report = Repair()
    history_path = smac_folder / "runhistory.json"
    entries = read_journal(journal)
    if not history_path.exists() and not entries:
        return report
    history = _read(history_path) or {"stats": {}, "data": [], "configs": {}, "config_origins": {}}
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
    report.kept = len(finished) - report.restored
    n = len(finished)
    history.update(data=finished, stats={"submitted": n, "finished": n, "running": 0})
    write_json(history_path, history, indent=None)
    report.replaced = _replace_unreadable(smac_folder)
    return report


def _replace_unreadable(smac_folder: Path) -> tuple[str, ...]:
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
        if _read(smac_folder / name) is None:
            write_json(smac_folder / name, state)
            replaced.append(name)
    return tuple(replaced)


def _read(path: Path):
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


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
