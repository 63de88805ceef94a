"""Pipeline stage ``reference``: one reference front per instance in ``data/reference/``.

Reads params.yaml's ``reference`` section: which front stands in where is the exact solvers'
policy (``solvers.exact.policy.reference_front``: the exact front where affordable, else a
(1 + eps)-approximate one, a coarser one, or the supported points); the file and the index say
which (``"exact"``, ``"method"``, ``"eps"``; ``flyover.pipeline.records.ReferenceEntry``).
Also stores SPEC §7's ideal point and payoff-table nadir, which every box starts from, and, for an
instance without an exact front, the tuner's supported points (``tuning.reference.supported_points``,
``NAME.supported.json``), from which every tuning's fixed IGD+ reference starts: computed here
once per instance with the graph the box has just built, not once per tuning. That sweep's
weighted optima (and, for supported points, the reference sweep's own) go into the index entry as
``"weighted_optima"``: half-spaces every feasible point satisfies, which bound the true front's HV
from above (``solvers.indicators.hypervolume_upper_bound``) and so the true HV % of Table II.

A paper instance's published reference (``references/``, ``flyover.pipeline.references``) is
taken, once verified, where it is what the settings compute (``reference.published: false``, or
``flyover study --recompute-references``, computes every one instead).

Each instance's result is cached in ``data/cache/reference/NAME-KEY.json`` (a persistent DVC
output): KEY hashes the instance's content, the ``reference`` parameters, the sources that compute
the front and the vehicle constants. ``data/reference/`` is rebuilt from the cache on every run,
so an interrupted stage loses no finished instance, and a rerun recomputes only what changed.
The missing instances are computed ``reference.n_jobs`` at a time in local processes (joblib, the
largest first), or, with ``tuning.dask_scheduler`` set, on that Dask cluster. Beyond
``approx_max_cells`` cells (when set) the (1 + eps)-approximate front is not tried: the coarse one
(or the supported points) at once (a 250x250 grid's (1 + 0.01)-approximate front does not finish
in 10 minutes, its (1 + 0.1)-approximate one in about 1.5; docs/exact.md).
"""

from __future__ import annotations

import os
import shutil
import sys
import time
from dataclasses import asdict, replace
from pathlib import Path

from flyover.core.errors import InputError
from flyover.core.io import write_json
from flyover.instances.constants import DEFAULT
from flyover.instances.matfile import load
from flyover.pipeline import layout
from flyover.pipeline.cache import code_digest, instance_digest, key
from flyover.pipeline.cluster import map_unordered
from flyover.pipeline.params import StudyParams
from flyover.pipeline.progress import stage_progress
from flyover.pipeline.records import InstanceIndex, ReferenceEntry, ReferenceIndex, ReferenceResult
from flyover.pipeline.sources import code_of
from flyover.pipeline.stage import run_stage

INSTANCES = layout.index(layout.INSTANCES)
OUT = layout.REFERENCE
CACHE = layout.REFERENCE_CACHE


def cache_file(instance, params: StudyParams, code: str, cache: Path = CACHE) -> Path:
    settings = policy_settings(params.reference)
    content = key(instance=instance_digest(instance), reference=settings, code=code, constants=DEFAULT.as_dict())
    return cache / f"{instance.name}-{content}.json"


def computed(instance, params: StudyParams) -> ReferenceResult:
    """One instance's cache record: its index entry (without the file) and its front file."""
    from flyover.solvers.exact.dijkstra import reference_box
    from flyover.solvers.exact.policy import reference_front

    t0 = time.perf_counter()
    ideal, payoff_nadir = reference_box(instance)
    front, note = reference_front(instance, **policy_settings(params.reference))
    supported, optima = None, None
    if not front.exact:  # the tuner's fixed IGD+ reference starts from these (its own sweep)
        from flyover.solvers.exact.front import with_points
        from flyover.tuning.reference import supported_sweep

        sweep = supported_sweep(instance)
        supported = sweep.points().tolist()
        # half-spaces that bound the true front's HV (reports.scoring.hv_true_factor)
        front = with_points(front, sweep)  # feasible points too: the HV sandwich's lower end rises
        optima = sweep.stats["weighted_optima"] + front.stats.get("weighted_optima", [])
    entry = ReferenceEntry(
        exact=bool(front.exact),
        method=front.method,
        eps=front.eps,
        note=note,
        points=len(front.solutions),
        ideal=tuple(ideal.tolist()),
        payoff_nadir=tuple(payoff_nadir.tolist()),
        seconds=time.perf_counter() - t0,
        bound=None if optima is None else tuple(map(tuple, optima)),
    )
    return ReferenceResult(entry, front.to_json(instance), None if supported is None else tuple(map(tuple, supported)))


# The sources a reference front depends on, read from computed's imports (a change there
# recomputes it).
REFERENCE_CODE = code_of(computed)


def policy_settings(reference) -> dict:
    """The ``reference`` parameters the exact solvers' policy reads (not n_jobs: how, not what;
    not published: a published reference is what these settings compute)."""
    return {k: v for k, v in asdict(reference).items() if k not in ("n_jobs", "published")}


def build(params: StudyParams, out: Path = OUT, cache: Path = CACHE) -> dict[str, ReferenceEntry]:
    """Every instance's record from the cache (each verified: a damaged one is named and
    recomputed) or computed; ``out`` is rebuilt only once all of them are in hand."""
    started = time.perf_counter()
    index, code = {}, code_digest(REFERENCE_CODE)
    items = InstanceIndex.read(INSTANCES).instances
    instances = [load(item.file) for item in items]
    stored = [cache_file(instance, params, code, cache) for instance in instances]
    records = {}
    for i, file in enumerate(stored):
        if file.exists() or file.is_symlink():
            try:
                records[i] = ReferenceResult.verified(file, instances[i])
            except InputError as error:  # never trusted: computed again
                print(f"reference: {error} (damaged: recomputed)", flush=True)
                continue
            if records[i].entry.published and not params.reference.published:
                del records[i]  # asked to compute what was taken from the published set
    was_cached = [i in records for i in range(len(items))]
    if params.reference.published:
        for i in (i for i, hit in enumerate(was_cached) if not hit):
            taken = published(instances[i], params)
            if taken is not None:
                records[i] = taken
                taken.write(stored[i])
    with stage_progress(params, "reference", len(items)) as progress:
        progress.advance(len(records))
        for i in compute_missing(params, [i for i in range(len(items)) if i not in records], instances, cache):
            records[i] = ReferenceResult.read(stored[i])
            progress.advance()
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    for i, (item, hit) in enumerate(zip(items, was_cached)):
        record = records[i]
        front_file = write_json(out / f"{item.name}.json", record.front, indent=None)
        supported_file = None
        if record.supported is not None:
            # as computed (the tuner filters the union it makes of them): read_points' format
            supported = {"instance": item.name, "points": [list(p) for p in record.supported]}
            supported_file = str(write_json(out / f"{item.name}.supported.json", supported, indent=None))
        entry = index[item.name] = replace(record.entry, file=str(front_file), cached=hit, supported=supported_file)
        print(
            f"reference: {item.label:>10}  {entry.points:5d} points  "
            f"{entry.seconds:6.1f} s{' (cached)' if hit else ' (published)' if entry.published else ''}  {entry.note}"
        )
    ReferenceIndex(index, time.perf_counter() - started).write(out)
    return index


def published(instance, params: StudyParams) -> ReferenceResult | None:
    """The instance's published reference (``references/``) when it is what the settings compute,
    verified; a damaged one is named in one line and computed instead (or, for a front that takes
    long, refused with the way out: ``flyover.pipeline.references.published_result``)."""
    from flyover.pipeline.references import LongRecompute, published_result

    try:
        return published_result(instance, params.reference)
    except LongRecompute:
        raise
    except InputError as error:
        print(f"reference: {error} (damaged: computed instead)", flush=True)
        return None


def compute_missing(params: StudyParams, todo: list[int], instances: list, cache: Path = CACHE):
    """Compute and cache the records of ``instances[i]`` for i in ``todo``, yielding each i once
    its record is stored (atomically: a killed stage keeps it): one after another here, or on the
    Dask cluster of ``tuning.dask_scheduler``."""
    from flyover.core.guarded import local_processes

    code, n_jobs = code_digest(REFERENCE_CODE), local_processes(params.reference.n_jobs, len(todo))
    if params.tuning.dask_scheduler is None and n_jobs < 2:
        done = ((i, computed(instances[i], params)) for i in todo)
    elif params.tuning.dask_scheduler is None:
        from joblib import Parallel, delayed

        from flyover.core.guarded import start_workers_deaf_to_interrupts

        todo = sorted(todo, key=lambda i: -instances[i].n_cells)  # the largest first: the workers end together
        start_workers_deaf_to_interrupts(n_jobs)
        arrived = Parallel(n_jobs=n_jobs, return_as="generator_unordered")(
            delayed(_indexed)(i, instances[i], params, os.getpid()) for i in todo
        )
        done = ((i, record) for i, record in arrived)
    else:
        arrived = map_unordered(_computed, [(instances[i], params) for i in todo], params.tuning.dask_scheduler)
        done = ((todo[position], record) for position, record in arrived)
    for i, record in done:
        record.write(cache_file(instances[i], params, code, cache))
        yield i


def _computed(job):
    return computed(*job)


def _indexed(i, instance, params, stage_pid):
    from flyover.core.guarded import as_stage_worker

    as_stage_worker(stage_pid)
    return i, computed(instance, params)


def main(params: StudyParams, argv) -> None:
    from flyover.pipeline.references import RECOMPUTE_REFERENCES

    if os.environ.get(RECOMPUTE_REFERENCES):
        params = replace(params, reference=replace(params.reference, published=False))
    build(params)


if __name__ == "__main__":
    sys.exit(run_stage("reference", main))
