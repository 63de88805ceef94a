"""The study's evaluation runs: which to make (:func:`plan`), which are already done (a content
key per run file), and making the others (:func:`records_in_order`).

Every instance runs with each variant of params.yaml's operator sets (``reports.variants``: the
tuned configuration from the tuning stage's file for the instance's training set, and the
default one, SPEC §6) and the K evaluation seeds of ``tuning.seeds.evaluation_seeds``, disjoint
from the tuning seeds, through the one runner ``tuning.runner.scored_run``. A finished run is a
file ``data/runs/ALGORITHM/INSTANCE/VARIANT-sSEED.json`` (the solver's front file plus its
indicators and key); a run whose file holds its key is not made again, and a run that fails is
a record, not an exception.
"""

from __future__ import annotations

import os
import time
from collections.abc import Iterable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, cast

from joblib import Parallel, delayed

from flyover.core.errors import InputError
from flyover.core.guarded import as_stage_worker, local_processes, start_workers_deaf_to_interrupts
from flyover.core.io import write_json
from flyover.pipeline import layout
from flyover.pipeline.cache import code_digest, instance_digest, key
from flyover.pipeline.cluster import absolute, map_unordered
from flyover.pipeline.params import TUNED_PARAMETERS, StudyParams
from flyover.pipeline.records import (
    InstanceIndex,
    ReferenceIndex,
    RunRecord,
    StoredRun,
    TunedConfiguration,
    TuningIndex,
    read_record,
)
from flyover.pipeline.sources import code_of
from flyover.reports import variants
from flyover.reports.variants import Variant
from flyover.solvers.emo.config import RunConfigJSON

INSTANCES = layout.index(layout.INSTANCES)
REFERENCE = layout.index(layout.REFERENCE)
RUNS = layout.RUNS


@dataclass(frozen=True)
class RunSpec:
    algorithm: str
    variant: str
    instance: str
    instance_file: str
    seed: int
    evaluations: int
    config: RunConfigJSON
    exact_front: str | None
    key: str
    known_payoff: tuple | None = None  # (ideal, payoff nadir) from the reference stage: not recomputed per process

    @property
    def file(self) -> Path:
        return RUNS / self.algorithm / self.instance / variants.named(self.variant).run_file(self.seed)

    def record(self, **outcome) -> RunRecord:
        return RunRecord(self.instance, self.variant, self.seed, self.config, str(self.file), self.key, **outcome)


# ---- what to run --------------------------------------------------------------------------------


def configuration(variant: Variant, algorithm: str, mode: str, tuned_file: str | None) -> RunConfigJSON:
    """The RunConfig fields of a variant: its tuning's incumbent or the algorithm's default."""
    if not variant.tuned:
        from flyover.solvers.emo.run import default_config

        return default_config(algorithm, mode, variant.operators.name).to_json()
    incumbent: dict[str, Any] = dict(TunedConfiguration.read(tuned_file).incumbent)
    if variant.operators.tuned_components:  # the components and their active parameters, as tuned
        config = {name: value for name, value in incumbent.items() if name not in ("algorithm", "mode")}
    else:
        config = {name: incumbent[name] for name in TUNED_PARAMETERS if name in incumbent}
        if not variant.operators.original:
            config["operators"] = variant.operators.name
    return cast(RunConfigJSON, {"algorithm": algorithm, "mode": mode, **config})


def tuned_files(algorithm: str, tuned: tuple[Variant, ...]) -> dict[str, dict[str, str]]:
    """Tuned variant's name -> instance name -> the tuned configuration's file of its training set."""
    index = TuningIndex.read(algorithm)
    out = {}
    for variant in tuned:
        operators, configurator = variant.operators.name, variant.source.name
        tunings = index.tunings(operators, configurator)
        out[variant.name] = {name: tunings[group].file for name, group in index.groups(operators, configurator).items()}
    return out


def plan(params: StudyParams, algorithm: str) -> list[RunSpec]:
    from flyover.instances.constants import DEFAULT
    from flyover.instances.matfile import load
    from flyover.tuning.seeds import evaluation_seeds

    evaluation = params.evaluation
    reference = ReferenceIndex.read(REFERENCE)
    code = code_digest(RUN_CODE)
    studied = variants.of_sets(params.operators, params.tuning.configurators)
    files = tuned_files(algorithm, tuple(v for v in studied if v.tuned))
    specs = []
    for item in InstanceIndex.read(INSTANCES).studied:  # not a training-only instance
        digest = instance_digest(load(item.file))
        ref = reference[item.name]
        configs = {}
        for variant in studied:
            tuned = files.get(variant.name, {}).get(item.name)
            if variant.tuned and tuned is None:
                raise InputError(
                    f"{item.name} has no tuned configuration (rerun the tuning stage)", str(TuningIndex.path(algorithm))
                )
            configs[variant.name] = configuration(variant, algorithm, params.mode, tuned)
        for name, config in configs.items():
            for seed in evaluation_seeds(evaluation.seeds):
                run_key = key(
                    instance=digest,
                    code=code,
                    config=config,
                    seed=seed,
                    evaluations=evaluation.evaluations,
                    reference=ref.exact_front is not None,
                    constants=DEFAULT.as_dict(),
                )
                specs.append(
                    RunSpec(
                        algorithm,
                        name,
                        item.name,
                        item.file,
                        seed,
                        evaluation.evaluations,
                        config,
                        ref.exact_front,
                        run_key,
                        ref.box,
                    )
                )
    return specs


# ---- running ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Stored:
    """What a run's file holds: the spec's finished run, read whole and verified (``ok``), or not,
    and then, for a file that claims to hold it or cannot be read, why it is not trusted."""

    ok: bool
    damage: str | None = None  # "FILE: problem"
    seconds: float | None = None


def stored(spec: RunSpec) -> Stored:
    """Whether the spec's run is cached: its file holds the spec's key and passes
    ``StoredRun.verified`` (schema, finite values, every solution's objectives recomputed from its
    path, nothing below the reference stage's ideal). A file of another key is another run's
    (stale, silently replaced); any other file that fails is damaged: recomputed, never trusted."""
    if not spec.file.exists() and not spec.file.is_symlink():
        return Stored(False)
    try:
        data = read_record(spec.file)
        if data.get("key") != spec.key:
            return Stored(False)
        run = StoredRun.verified(spec.file, _instance(spec.instance_file), spec.known_payoff and spec.known_payoff[0])
        problem = not_the_specs_run(data, run, spec)
        if problem is not None:
            raise InputError(problem, str(spec.file))
    except InputError as error:
        return Stored(False, str(error) if error.where else f"{spec.file}: {error}")
    return Stored(True, seconds=run.seconds)


def not_the_specs_run(data: dict, run: StoredRun, spec: RunSpec) -> str | None:
    """What in a run file of the spec's key is not the spec's run, or None: its seed, its
    configuration, and its budget (at most the spec's, and the one its history counted)."""
    if data.get("seed") != spec.seed:
        return f"holds the run of seed {data.get('seed')!r}, its key's is {spec.seed}"
    config = data.get("config")
    if not isinstance(config, dict) or any(config.get(name) != value for name, value in spec.config.items()):
        return "holds another configuration than its key's"
    counted = run.checkpoints[-1].evaluations if run.checkpoints else None  # the last one: at the end
    if run.evaluations > spec.evaluations or (counted is not None and run.evaluations != counted):
        return f"says {run.evaluations} evaluations: its key's budget is {spec.evaluations}, its history {counted}"
    return None


def _instance(file: str):
    from flyover.instances.matfile import load

    if file not in _INSTANCES:
        _INSTANCES.clear()  # the runs come instance by instance: keep one
        _INSTANCES[file] = load(file)
    return _INSTANCES[file]


_INSTANCES: dict = {}


def cached(spec: RunSpec) -> bool:
    return stored(spec).ok


def execute(spec: RunSpec) -> RunRecord:
    """Run one spec unless its result is cached; never raises (a failure is a record)."""
    found = stored(spec)
    if found.ok:
        return spec.record(status="ok", cached=True, seconds=found.seconds)
    return finish(spec, compute(spec))


def compute(spec: RunSpec) -> dict:
    """The run's file content (``run``) or its error, with its seconds; writes nothing, so it may
    run on any Dask worker that sees the spec's files."""
    from flyover.tuning.runner import instance_setup, scored_run

    started = time.perf_counter()
    try:
        # IGD+ only against an exact front (None otherwise): the report recomputes every indicator
        # from the stored fronts against the fixed references, so no run's file depends on others
        indicators, result = scored_run(
            spec.config,
            spec.instance_file,
            spec.seed,
            evaluations=spec.evaluations,
            exact_front=spec.exact_front,
            known_payoff=spec.known_payoff,
        )
        instance = instance_setup(spec.instance_file, spec.exact_front, spec.known_payoff).instance
        run = dict(result.to_json(instance), key=spec.key, variant=spec.variant, indicators=indicators)
    except Exception as error:  # noqa: BLE001 - a failed run is recorded, the study goes on
        message = " ".join(f"{type(error).__name__}: {error}".split())
        return {"error": message, "seconds": time.perf_counter() - started}
    return {"run": run, "seconds": time.perf_counter() - started}


# The sources a run's result depends on, read from compute's imports (a change there invalidates
# the cached runs).
RUN_CODE = code_of(compute)


def finish(spec: RunSpec, outcome: dict) -> RunRecord:
    """Store a computed run's file (atomically) and return its record."""
    if "error" in outcome:
        return spec.record(status="failed", error=outcome["error"], seconds=outcome["seconds"])
    write_json(spec.file, outcome["run"], indent=None)
    return spec.record(status="ok", cached=False, seconds=outcome["seconds"])


def _portable(spec: RunSpec) -> RunSpec:
    """The spec with absolute file paths, for a worker whose folder is not the study's."""
    return replace(spec, instance_file=absolute(spec.instance_file), exact_front=absolute(spec.exact_front))


def records_in_order(params: StudyParams, specs: list[RunSpec], progress, found=None) -> list[RunRecord]:
    """Every spec's record, in the specs' order. The runs not cached (``found``: each spec's
    :func:`stored`, checked here when not given) are computed by ``n_jobs`` local processes
    (joblib) or on the Dask cluster of ``tuning.dask_scheduler``; this process writes each run's
    file as it arrives (an interrupted stage keeps every finished run)."""
    found = [stored(s) for s in specs] if found is None else found
    records = [s.record(status="ok", cached=True, seconds=f.seconds) if f.ok else None for s, f in zip(specs, found)]
    progress.advance(sum(r is not None for r in records))
    todo = [i for i, r in enumerate(records) if r is None]
    portable = [_portable(specs[i]) for i in todo]
    n_jobs = local_processes(params.evaluation.n_jobs, len(todo))
    outcomes: Iterable[tuple[int, dict]]
    if not todo:
        outcomes = iter(())
    elif params.tuning.dask_scheduler is None:
        start_workers_deaf_to_interrupts(n_jobs)
        outcomes = Parallel(n_jobs=n_jobs, return_as="generator_unordered")(
            delayed(_numbered)(position, spec, os.getpid()) for position, spec in enumerate(portable)
        )
    else:
        outcomes = map_unordered(compute, portable, params.tuning.dask_scheduler)
    for position, outcome in outcomes:
        records[todo[position]] = finish(specs[todo[position]], outcome)
        progress.advance()
    return [r for r in records if r is not None]  # every spec's, once all outcomes are in


def _numbered(position: int, spec: RunSpec, stage_pid: int) -> tuple[int, dict]:
    as_stage_worker(stage_pid)
    return position, compute(spec)
