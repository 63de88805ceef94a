"""The paper's 20 reference fronts, computed once and published with the code (``references/``).

One file per instance, ``references/NAME.json.gz``: the reference stage's record of the instance
(``ReferenceResult``: the front with its paths, the tuner's supported points, the ideal and payoff
nadir, the weighted optima) and what makes it trustworthy: the lower-bound set (every
Pareto-optimal point is no less than one of its rows), the box Table II measures in, both
hypervolumes and rho = HV(front) / HV(lower bound), so that a true HV % lies within [rho p, p] of
a p measured against the front. Its provenance (commit, command, CPU seconds, peak memory,
labels) says how it was made; its digest, over everything else, catches an edit.
"""

from __future__ import annotations

import gzip
import hashlib
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from flyover.core.errors import InputError
from flyover.instances import dataset
from flyover.instances.generator import PAPER_SIZES, PAPER_VERSIONS

FORMAT = "flyover-reference/1"
FOLDER = Path(__file__).resolve().parents[2] / "references"
SUFFIX = ".json.gz"
REFERENCE_POINT = 1.1  # of the normalised box, as every HV of the study
# T1 and T2 (at most 100x100 cells): the exact front; T3-T5 a (1 + eps)-approximate one.
EXACT_MAX_CELLS = 10_000
SUPPORTED_WEIGHTS = 21  # the paper profile's sweep (reference.supported_weights)
# eps per test case: the largest measured to give rho >= 0.99 (docs/exact.md, "Published references")
EPS = {"T3": 0.003, "T4": 0.003, "T5": 0.003}


def labels() -> list[str]:
    """T1-1 ... T5-4, in the dataset's order."""
    return [f"T{t}-{v}" for t in range(1, len(PAPER_SIZES) + 1) for v in PAPER_VERSIONS]


def instance_of(label: str):
    """The paper-profile instance with this label (the published files rebuilt, T3-T5 reconstructed)."""
    try:
        test_case, version = label.split("-")
        size, version = PAPER_SIZES[int(test_case[1:]) - 1], int(version)
        if not test_case.startswith("T") or version not in PAPER_VERSIONS:
            raise ValueError
    except (ValueError, IndexError):
        raise InputError(f"{label!r} is not a paper label (T1-1 ... T5-4)") from None
    name = dataset.test_case_name(size, version)
    return dataset.rebuild(name) if name in dataset.PUBLISHED else dataset.reconstructed(size, version)


def file_of(label: str, folder: Path = FOLDER) -> Path:
    return Path(folder) / f"{instance_of(label).name}{SUFFIX}"


def compute(label: str, eps: float | None = None) -> dict:
    """The published record of ``label``, computed now: exact for T1 and T2, else
    (1 + eps)-approximate (``EPS`` of its test case unless given), with no time limit."""
    from flyover.pipeline.cache import instance_digest
    from flyover.pipeline.params import ReferenceParams
    from flyover.pipeline.stages.reference import computed

    instance = instance_of(label)
    default_eps = EPS.get(label.split("-")[0], 0.0)
    eps = default_eps if eps is None else eps
    settings = ReferenceParams(
        exact_max_cells=EXACT_MAX_CELLS, time_limit=None, supported_weights=SUPPORTED_WEIGHTS, eps=eps
    )
    began, cpu = time.perf_counter(), _cpu_seconds()
    result = computed(instance, _Params(settings))
    cpu, wall = _cpu_seconds() - cpu, time.perf_counter() - began
    record = {
        "format": FORMAT,
        "label": label,
        "instance": instance.name,
        "instance_key": instance_digest(instance),
        "result": result.to_json(),
        "provenance": {
            "commit": _commit(),
            "command": f"flyover references compute {label}" + ("" if eps == default_eps else f" --eps {eps:g}"),
            "cpu_seconds": round(cpu, 1),
            "wall_seconds": round(wall, 1),
            "peak_gb": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20, 2),
            "labels_popped": result.front.get("stats", {}).get("labels_popped"),
            "load": round(os.getloadavg()[0], 2),
            "date": time.strftime("%Y-%m-%d"),
        },
    }
    return seal(record)


class _Params:
    """What the reference stage's ``computed`` reads of the study's parameters."""

    def __init__(self, reference):
        self.reference = reference


def _cpu_seconds() -> float:
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def _commit() -> str | None:
    try:
        out = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=FOLDER.parent, capture_output=True, text=True, check=True
        )
    except (OSError, subprocess.CalledProcessError):
        return None
    return out.stdout.strip()


# ---- the certificate ------------------------------------------------------------------------


def certificate(record: dict) -> dict:
    """The box, both hypervolumes and rho of a record, recomputed from its stored sets."""
    from flyover.solvers.indicators import Box, hypervolume

    result = record["result"]
    entry, front = result["entry"], result["front"]
    points = np.array([[s[o] for o in ("length", "energy", "risk")] for s in front["solutions"]], dtype=float)
    ideal = np.asarray(entry["ideal"], dtype=float)
    nadir = points.max(axis=0) if entry["exact"] else np.asarray(entry["payoff_nadir"], dtype=float)
    lower = points if entry["exact"] else np.maximum(np.asarray(front["lower_bound_set"], dtype=float), ideal)
    box = Box(ideal, nadir)
    hv_front, hv_lower = hypervolume(points, box), hypervolume(lower, box)
    return {
        "box": {"ideal": ideal.tolist(), "nadir": nadir.tolist()},
        "reference_point": REFERENCE_POINT,
        "lower_bound": lower.tolist(),
        "hv_front": hv_front,
        "hv_lower_bound": hv_lower,
        "rho": hv_front / hv_lower,
    }


def seal(record: dict) -> dict:
    """``record`` with its certificate (recomputed) and the digest of everything else."""
    body = {k: v for k, v in record.items() if k not in ("certificate", "digest")}
    body["certificate"] = certificate(body)
    return dict(body, digest=digest(body))


def digest(body: dict) -> str:
    text = json.dumps({k: v for k, v in body.items() if k != "digest"}, sort_keys=True, allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()


def write(record: dict, folder: Path = FOLDER) -> Path:
    """``folder/NAME.json.gz``, written whole (a temporary file renamed over it)."""
    from flyover.core.io import atomic_path

    target = Path(folder) / f"{record['instance']}{SUFFIX}"
    target.parent.mkdir(parents=True, exist_ok=True)
    data = gzip.compress(json.dumps(record, allow_nan=False).encode(), mtime=0)
    with atomic_path(target, follow_links=False) as tmp:
        Path(tmp).write_bytes(data)
    return target


def main(argv=None) -> int:
    """``python -m flyover.pipeline.references LABEL [EPS] [FOLDER]``: compute and write one."""
    argv = sys.argv[1:] if argv is None else argv
    label = argv[0]
    eps = float(argv[1]) if len(argv) > 1 and argv[1] != "-" else None
    folder = Path(argv[2]) if len(argv) > 2 else FOLDER
    record = compute(label, eps)
    path = write(record, folder)
    p, c = record["provenance"], record["certificate"]
    print(
        f"{label}: {record['result']['entry']['points']} points, rho {c['rho']:.4f}, "
        f"{p['cpu_seconds']} s CPU, {p['peak_gb']} GB -> {path}",
        flush=True,
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
