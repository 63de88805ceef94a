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
import re
import zlib
from pathlib import Path

import numpy as np

from flyover.core.errors import InputError
from flyover.instances import dataset
from flyover.instances.generator import PAPER_SIZES, PAPER_VERSIONS
from flyover.solvers.objectives import OBJECTIVES

FORMAT = "flyover-reference/1"
FOLDER = Path(__file__).resolve().parents[2] / "references"
SUFFIX = ".json.gz"
# Set for the reference stage by `flyover study --recompute-references` (reference.published: false).
RECOMPUTE_REFERENCES = "FLYOVER_RECOMPUTE_REFERENCES"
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
        test_case, written_version = label.split("-")
        size, version = PAPER_SIZES[int(test_case[1:]) - 1], int(written_version)
        if not test_case.startswith("T") or version not in PAPER_VERSIONS:
            raise ValueError
    except (ValueError, IndexError):
        raise InputError(f"{label!r} is not a paper label (T1-1 ... T5-4)") from None
    name = dataset.test_case_name(size, version)
    return dataset.rebuild(name) if name in dataset.PUBLISHED else dataset.reconstructed(size, version)


def file_of(label: str, folder: Path | None = None) -> Path:
    return Path(folder or FOLDER) / f"{instance_of(label).name}{SUFFIX}"


# ---- the certificate ------------------------------------------------------------------------


def certificate(record: dict) -> dict:
    """The box, both hypervolumes and rho of a record, recomputed from its stored sets."""
    from flyover.solvers.indicators import Box, hypervolume

    result = record["result"]
    entry, front = result["entry"], result["front"]
    points = _points(front)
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


def _points(front: dict) -> np.ndarray:
    return np.array([[s[o] for o in OBJECTIVES] for s in front["solutions"]], dtype=float).reshape(-1, 3)


def seal(record: dict) -> dict:
    """``record`` with its certificate (recomputed) and the digest of everything else."""
    body = {k: v for k, v in record.items() if k not in ("certificate", "digest") and not k.startswith("_")}
    body["certificate"] = certificate(body)
    return dict(body, digest=digest(body))


def digest(body: dict) -> str:
    text = json.dumps({k: v for k, v in body.items() if k != "digest" and not k.startswith("_")}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


def write(record: dict, folder: Path | None = None) -> Path:
    """``folder/NAME.json.gz``, written whole (a temporary file renamed over it)."""
    from flyover.core.io import atomic_path

    target = Path(folder or FOLDER) / f"{record['instance']}{SUFFIX}"
    target.parent.mkdir(parents=True, exist_ok=True)
    data = gzip.compress(json.dumps(record, allow_nan=False).encode(), mtime=0)
    with atomic_path(target, follow_links=False) as tmp:
        Path(tmp).write_bytes(data)
    return target


# ---- reading and verifying ------------------------------------------------------------------


def read(path) -> dict:
    """The record in ``path`` as written: a complete gzip file of one JSON object of this format
    whose digest matches its content; else one line naming the file."""
    path = Path(path)
    try:
        data = gzip.decompress(path.read_bytes())
    except FileNotFoundError:
        raise InputError("no such file", str(path)) from None
    except (OSError, EOFError, zlib.error) as error:
        raise InputError(f"not a complete gzip file ({error})", str(path)) from None
    try:
        record = json.loads(data)
    except (ValueError, RecursionError):
        raise InputError("not a JSON reference", str(path)) from None
    if not isinstance(record, dict) or record.get("format") != FORMAT:
        raise InputError(f"not a reference of format {FORMAT}", str(path))
    if record.get("digest") != digest(record):
        raise InputError("its content does not match its digest (edited or damaged)", str(path))
    return record


def verified(path, instance=None) -> dict:
    """The record in ``path`` once everything it claims is checked: its digest, its instance (the
    file's name, the label's instance and that instance's content key), every point's objectives
    against its path (``ReferenceResult.check``), every point no better than the lower-bound set
    allows, and the certificate (box, lower bound, both hypervolumes, rho) recomputed from the
    stored sets."""
    from flyover.pipeline.cache import instance_digest
    from flyover.pipeline.records import ReferenceResult

    path = Path(path)
    record = read(path)
    try:
        name, label = str(record["instance"]), str(record["label"])
        instance = instance_of(label) if instance is None else instance
        if path.name != f"{name}{SUFFIX}" or name != instance.name:
            raise InputError(f"holds the reference of {name} ({label}), not of {path.name.removesuffix(SUFFIX)}")
        if record["instance_key"] != instance_digest(instance):
            raise InputError(f"was computed on another {name} (content key {record['instance_key']})")
        result = ReferenceResult.from_json(record["result"], path, "result").check(instance, path, "result")
        _check_certificate(record, path)
    except InputError as error:
        raise error.at(path) from None
    except (KeyError, TypeError, ValueError) as error:
        raise InputError(f"not a reference record ({type(error).__name__}: {error})", str(path)) from None
    record["_result"] = result
    return record


def _check_certificate(record: dict, path: Path) -> None:
    stored, again = record["certificate"], certificate(record)
    for name in ("box", "reference_point", "lower_bound"):
        if stored[name] != again[name]:
            raise InputError(f"certificate.{name} is not what its front and lower-bound set give")
    for name in ("hv_front", "hv_lower_bound", "rho"):
        if not np.isclose(stored[name], again[name], rtol=1e-12, atol=0):
            raise InputError(f"certificate.{name} {stored[name]!r} is not the {again[name]!r} its sets give")
    points = _points(record["result"]["front"])
    bounded = lower_bounded(points, np.asarray(again["lower_bound"], dtype=float))
    if not bounded.all():
        i = int(np.flatnonzero(~bounded)[0])
        raise InputError(f"front point {i} {points[i].tolist()} beats every row of its lower-bound set")


def check(folder: Path | None = None) -> list[dict]:
    """One row per paper label: its published reference verified (``ok`` true), its one-line
    problem (``ok`` false), or not published (``ok`` None: the reference stage computes it)."""
    rows: list[dict] = []
    for label in labels():
        path = file_of(label, folder)
        name = path.name.removesuffix(SUFFIX)
        if not path.exists() and not path.is_symlink():
            rows.append({"label": label, "instance": name, "ok": None, "error": "not published"})
            continue
        try:
            record = verified(path)
        except InputError as error:
            rows.append({"label": label, "instance": name, "ok": False, "error": str(error)})
            continue
        entry, p = record["result"]["entry"], record["provenance"]
        rows.append(
            {
                "label": label,
                "instance": record["instance"],
                "ok": True,
                "exact": entry["exact"],
                "eps": entry["eps"],
                "rho": record["certificate"]["rho"],
                "points": entry["points"],
                "cpu_seconds": p["cpu_seconds"],
                "peak_gb": p["peak_gb"],
                "labels_popped": p["labels_popped"],
                "commit": p["commit"],
            }
        )
    return rows


def exported(record: dict) -> dict:
    """The record as plain numbers anyone can check: the front, the lower-bound set, the box and
    rho (HV of the front over HV of the lower bound, both normalised by the box, reference point
    ``REFERENCE_POINT`` in every objective)."""
    c = record["certificate"]
    return {
        "label": record["label"],
        "instance": record["instance"],
        "objectives": list(OBJECTIVES),
        "exact": record["result"]["entry"]["exact"],
        "eps": record["result"]["entry"]["eps"],
        "front": _points(record["result"]["front"]).tolist(),
        "lower_bound": c["lower_bound"],
        "box": c["box"],
        "reference_point": c["reference_point"],
        "hv_front": c["hv_front"],
        "hv_lower_bound": c["hv_lower_bound"],
        "rho": c["rho"],
    }


# ---- what the reference stage takes ----------------------------------------------------------


def matches(exact: bool, eps: float | None, settings, n_cells: int) -> bool:
    """Whether a published reference (exact, or (1 + eps)-approximate) is at least as tight as
    what the reference stage's ``settings`` compute first on an instance of ``n_cells`` cells:
    the exact front where they ask for it; else an exact one or a (1 + eps)-approximate one of at
    most the ε they try first (``eps``, or ``coarse_eps`` beyond ``approx_max_cells``); anything
    where they would take the supported points."""
    if n_cells <= settings.exact_max_cells or exact:
        return exact
    tried = settings.approx_max_cells is None or n_cells <= settings.approx_max_cells
    asked = settings.eps if tried else settings.coarse_eps
    return eps is not None and (asked is None or eps <= asked * (1 + 1e-12))


def published_kind(name: str, folder: Path | None = None) -> tuple[bool, float | None] | None:
    """(exact, eps) that the published reference of instance ``name`` claims (its digest checked,
    nothing else: what the plan needs), or None when there is none or it is unreadable."""
    path = Path(folder or FOLDER) / f"{name}{SUFFIX}"
    if not path.is_file():
        return None
    try:
        entry = read(path)["result"]["entry"]
        return bool(entry["exact"]), entry["eps"]
    except (InputError, KeyError, TypeError):
        return None


def published_result(instance, settings, folder: Path | None = None):
    """The published ``ReferenceResult`` of ``instance`` when there is one for it (same name and
    content key) that these settings would compute (:func:`matches`), verified; None otherwise.
    A published file that fails verification is an InputError naming it; where computing it
    instead would take long (a T5 front), the error says how long and how to go on."""
    from dataclasses import replace

    from flyover.pipeline.cache import instance_digest

    path = Path(folder or FOLDER) / f"{instance.name}{SUFFIX}"
    if not path.exists() and not path.is_symlink():
        return None
    try:
        record = read(path)
        if record.get("instance_key") != instance_digest(instance):
            return None  # another instance of that name (a user's own file): not ours to judge
        record = verified(path, instance)
    except InputError as error:
        minutes = COMPUTE_MINUTES.get(_test_case(instance) or "", 0)
        if minutes > LONG_MINUTES:
            raise LongRecompute(
                f"{error.problem}; computing it instead takes about {minutes} min of CPU: restore it "
                f"(git checkout -- references/{path.name}), or compute it with `flyover references compute "
                f"{_label(instance)}` or `flyover study --recompute-references`",
                error.where,
            ) from None
        raise
    result = record["_result"]
    if not matches(result.entry.exact, result.entry.eps, settings, instance.n_cells):
        return None
    commit = (record["provenance"].get("commit") or "")[:7]
    entry = replace(result.entry, published=str(path), note=f"published reference ({result.entry.note}; {commit})")
    return replace(result, entry=entry)


class LongRecompute(InputError):
    """A damaged published reference whose front takes too long to compute unasked."""


# CPU minutes of one reference front per test case as measured for the published set (docs/exact.md);
# past LONG_MINUTES, a damaged published front is not computed without being asked to.
COMPUTE_MINUTES = {"T1": 1, "T2": 1, "T3": 4, "T4": 12, "T5": 35}
LONG_MINUTES = 15


def _test_case(instance) -> str | None:
    rows = instance.shape[0]
    return f"T{PAPER_SIZES.index(rows) + 1}" if rows in PAPER_SIZES else None


def _label(instance) -> str:
    """T5-1 for TestCase5_1_reconstructed (a paper instance's name), else the name."""
    match = re.match(r"TestCase(\d+)_(\d+)", instance.name)
    return f"T{match.group(1)}-{match.group(2)}" if match else instance.name


def lower_bounded(points: np.ndarray, lower: np.ndarray, chunk: int = 64) -> np.ndarray:
    """Mask of the points no better than some row of ``lower`` in every objective (1e-9 relative
    slack): what every feasible point must be, if ``lower`` is a lower-bound set."""
    bounded = np.zeros(len(points), dtype=bool)
    for start in range(0, len(points), chunk):
        block = points[start : start + chunk]
        limit = block + 1e-9 * np.abs(block)
        bounded[start : start + chunk] = np.all(lower[None, :, :] <= limit[:, None, :], axis=2).any(axis=1)
    return bounded
