"""Content keys for the pipeline's per-run caches.

A cached result is reused only when its key matches: the key hashes what the result depends on
(the instance's content — not its .mat file, whose header carries a date —, the configuration,
the budget, the seed), so an interrupted stage resumes without redoing finished work and a
changed input never reuses a stale result.
"""

from __future__ import annotations

import hashlib
import json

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
