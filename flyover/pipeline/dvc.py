"""What the study's commands ask of DVC and of the project folder: where the project is, which
stages are out of date, DVC's own error line, and whether ``dvc.lock`` can be read."""

from __future__ import annotations

import json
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
