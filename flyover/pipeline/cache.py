"""Content keys for the pipeline's per-run caches.

A cached result is reused only when its key matches: the key hashes what the result depends on
(the instance's content — not its .mat file, whose header carries a date —, the configuration,
the budget, the seed, and the source code that computes it), so an interrupted stage resumes
without redoing finished work and a changed input or solver never reuses a stale result.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np

FORMAT = 1  # bump to invalidate every cached result after a change in what a result holds


def instance_digest(instance) -> str:
    h = hashlib.sha256()
    for array in (instance.obstacle, instance.ceiling, instance.risk, instance.rho, instance.unused):
        h.update(np.ascontiguousarray(array).tobytes())
    h.update(json.dumps([instance.shape, instance.start, instance.goal, instance.start_level]).encode())
    return h.hexdigest()[:16]


def key(**parts) -> str:
    text = json.dumps({"format": FORMAT, **parts}, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def code_digest(paths, exclude=("stage.py", "cli.py", "milp.py")) -> str:
    """Hash of the Python sources under ``paths`` (files or folders). Stage and CLI modules are
    left out (they orchestrate, they do not change a result), and so is the MILP, which no run
    uses."""
    h = hashlib.sha256()
    for path in sorted(paths):
        path = Path(path)
        files = sorted(path.rglob("*.py")) if path.is_dir() else [path]
        for file in files:
            if file.name not in exclude and file.exists():
                h.update(str(file).encode() + b"\0" + file.read_bytes())
    return h.hexdigest()[:16]
