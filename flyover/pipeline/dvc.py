"""What the study's commands ask of DVC and of the project folder: where the project is, which
stages are out of date, DVC's own error line, and whether ``dvc.lock`` can be read."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

from flyover.core.errors import InputError


def project_root() -> Path:
    """The folder holding dvc.yaml and params.yaml: the current one or a parent."""
    here = Path.cwd()
    for folder in (here, *here.parents):
        if (folder / "dvc.yaml").exists() and (folder / "params.yaml").exists():
            return folder
    raise InputError("no dvc.yaml and params.yaml here or above: run inside the flyover repository")


def out_of_date_stages(root: Path) -> list[str]:
    result = subprocess.run(
        [sys.executable, "-m", "dvc", "status", "--json"], cwd=root, capture_output=True, text=True, check=False
    )
    if result.returncode:
        raise InputError(f"dvc status failed: {dvc_problem(result.stderr)}")
    return list(json.loads(result.stdout or "{}"))


def dvc_problem(stderr: str) -> str:
    """The line of DVC's error output that says what went wrong: its last ``ERROR:`` line, not
    the "Having any troubles?" advertisement that follows it."""
    lines = [line.strip() for line in stderr.splitlines() if line.strip()]
    errors = [line.removeprefix("ERROR:").strip() for line in lines if line.startswith("ERROR")]
    rest = [line for line in lines if not line.startswith("Having any troubles")]
    return (errors or rest or ["no message"])[-1]


def check_lock(root: Path) -> None:
    """Refuse (one line) a ``dvc.lock`` that DVC cannot read: ``dvc repro`` would fail on it at
    once and every rerun the same way. Removing it is safe: DVC rebuilds it, and the stages find
    their finished work in ``data/``."""
    import yaml

    lock = root / "dvc.lock"
    if not lock.exists():
        return
    try:
        document = yaml.safe_load(lock.read_bytes()[:10_000_001].decode("utf-8"))
        good = isinstance(document, dict) and isinstance(document.get("stages", {}), dict)
    except (OSError, UnicodeDecodeError, yaml.YAMLError, RecursionError):
        good = False
    if not good:
        raise InputError(
            "is damaged (DVC cannot read it): remove it and rerun; finished work in data/ is kept", where=lock
        )


def release_killed_locks(root: Path) -> list[int]:
    """Drop from DVC's lock file the locks of the processes that are gone (a study killed with its
    stage leaves them), returning their ids. DVC would drop them too, but with a warning per path
    (``had been killed. Auto removed it from the lock file``); a lock file DVC cannot read, which
    would stop every ``dvc repro``, is removed. The study holds ``data/`` meanwhile, so no other
    study of this folder is starting; DVC's own guard of the file keeps a bare ``dvc`` out."""
    from dvc.exceptions import DvcException
    from dvc.fs import localfs
    from dvc.rwlock import RWLOCK_FILE, _edit_rwlock

    lock_dir = root / ".dvc" / "tmp"
    if not (lock_dir / RWLOCK_FILE).exists():
        return []
    gone: set[int] = set()
    try:
        with _edit_rwlock(str(lock_dir), localfs, False) as lock:
            for path, holder in list(lock["write"].items()):
                if not _alive(holder["pid"]):
                    gone.add(holder["pid"])
                    del lock["write"][path]
            for path, holders in list(lock["read"].items()):
                gone |= {holder["pid"] for holder in holders if not _alive(holder["pid"])}
                lock["read"][path] = [holder for holder in holders if _alive(holder["pid"])]
                if not lock["read"][path]:
                    del lock["read"][path]
    except DvcException:  # unreadable: it holds no lock anyone can release
        (lock_dir / RWLOCK_FILE).unlink(missing_ok=True)
    return sorted(gone)


def _alive(pid: int) -> bool:
    """Whether ``pid`` runs: a zombie (killed, not yet reaped, as a killed study's dvc can stay
    for a while) does not."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        return True
    try:
        with open(f"/proc/{pid}/stat") as stat:
            return stat.read().rpartition(")")[2].split()[0] != "Z"
    except (OSError, IndexError):  # no /proc: as the signal said
        return True
