"""Pipeline stage ``evaluate@ALGORITHM``: the study's runs of one algorithm, tuned and default.

Reads params.yaml's ``evaluation`` section. For every instance, the tuned configuration (from the
tuning stage's file for the instance's test case) and the default one (SPEC §6) each run with
the K evaluation seeds of ``tuning.seeds.evaluation_seeds`` — disjoint from the tuning seeds —
through the one runner ``tuning.runner.evaluate``, ``n_jobs`` at a time (joblib), or on the Dask
cluster of ``tuning.dask_scheduler`` when it is set (the same files either way).

Each finished run is a file ``data/runs/ALGORITHM/INSTANCE/VARIANT-sSEED.json`` (the solver's
front file plus its indicators and a content key). The folder is a persistent DVC output: an
interrupted stage reruns only the runs whose file is missing or whose key no longer matches. A
run that fails is recorded as failed in ``data/evaluation/ALGORITHM.json`` and the study goes on.

With each operator set of params.yaml's ``operators``: the paper's as the variants ``tuned`` and
``default`` (their files and keys are what they were before operator sets existed), another set as
``SET_tuned`` and ``SET_default`` (reports.variants), from the tuning stage's ``GROUP.SET.json``.
"""

from __future__ import annotations

import json
import signal
import sys
import time
from dataclasses import dataclass, replace
from pathlib import Path

from joblib import Parallel, delayed

from flyover.errors import InputError
from flyover.io import write_json
from flyover.pipeline import layout
from flyover.pipeline.cache import code_digest, instance_digest, key
from flyover.pipeline.cluster import absolute, map_unordered
from flyover.pipeline.params import TUNED_PARAMETERS, StudyParams, run_stage
from flyover.pipeline.progress import stage_progress
from flyover.reports.variants import variant

INSTANCES = layout.index(layout.INSTANCES)
REFERENCE = layout.index(layout.REFERENCE)
TUNING = layout.TUNING
RUNS = layout.RUNS
OUT = layout.EVALUATION
# The sources a run's result depends on (a change there invalidates the cached runs).
RUN_CODE = (
    "solvers/emo",
    "solvers/objectives.py",
    "solvers/indicators.py",
    "solvers/paths.py",
    "solvers/exact/dijkstra.py",
    "solvers/exact/graph.py",
    "solvers/exact/front.py",
    "tuning/runner.py",
    "tuning/reference.py",
    "tuning/seeds.py",
    "tuning/space.py",
    "instances/model.py",
    "instances/paths.py",
    "instances/constants.py",
)


@dataclass(frozen=True)
class RunSpec:
    algorithm: str
    variant: str
    instance: str
    instance_file: str
    seed: int
    evaluations: int
    config: dict  # RunConfig fields
    exact_front: str | None
    key: str
    known_box: tuple | None = None  # (ideal, payoff nadir) from the reference stage: not recomputed per process

    @property
    def file(self) -> Path:
        return RUNS / self.algorithm / self.instance / f"{self.variant}-s{self.seed}.json"


# ---- what to run --------------------------------------------------------------------------------


def tuned_config(algorithm: str, group: str, mode: str, operators: str = "paper") -> dict:
    from flyover.pipeline.stages.tune import tuned_file

    file = tuned_file(algorithm, group, operators)
    try:
        incumbent = json.loads(file.read_text())["incumbent"]
    except (OSError, ValueError, KeyError):
        raise InputError("no tuned configuration (run the tuning stage first)", str(file)) from None
    if operators == "paper":
        config = {name: incumbent[name] for name in TUNED_PARAMETERS if name in incumbent}
    else:  # the components and their active parameters too, as the tuner recorded them
        config = {name: value for name, value in incumbent.items() if name not in ("algorithm", "mode")}
    return {"algorithm": algorithm, "mode": mode, **config}


def tuning_groups(algorithm: str, operators: str = "paper") -> dict[str, str]:
    """Instance name -> the training set (test case or instance) its tuned configuration is from."""
    file = TUNING / algorithm / "index.json"
    try:
        index = json.loads(file.read_text())["operators"][operators]
    except (OSError, ValueError, KeyError):
        raise InputError(f"no tuning of the {operators} operators (run the tuning stage first)", str(file)) from None
    return {name: group for group, entry in index.items() for name in entry["instances"]}


def default_config(algorithm: str, mode: str, operators: str = "paper") -> dict:
    from flyover.solvers.emo.run import default_config as solver_default

    return solver_default(algorithm, mode, operators).to_json()


def plan(params: StudyParams, algorithm: str) -> list[RunSpec]:
    from flyover.instances.constants import DEFAULT
    from flyover.instances.matfile import load
    from flyover.tuning.seeds import evaluation_seeds

    evaluation = params.evaluation
    reference = json.loads(REFERENCE.read_text())["instances"]
    specs = []
    code = code_digest(RUN_CODE)
    groups = {operators: tuning_groups(algorithm, operators) for operators in params.operators}
    for item in json.loads(INSTANCES.read_text())["instances"]:
        if not item.get("studied", True):
            continue  # only a training instance of its test case's tuning
        digest = instance_digest(load(item["file"]))
        ref = reference[item["name"]]
        exact_front = ref["file"] if ref["exact"] else None
        configs = {}
        for operators in params.operators:
            group = groups[operators].get(item["name"])
            if group is None:
                raise InputError(
                    f"{item['name']} has no tuned configuration (rerun the tuning stage)",
                    str(TUNING / algorithm / "index.json"),
                )
            configs[variant(operators, "tuned")] = tuned_config(algorithm, group, params.mode, operators)
            configs[variant(operators, "default")] = default_config(algorithm, params.mode, operators)
        for name in configs:
            for seed in evaluation_seeds(evaluation.seeds):
                run_key = key(
                    instance=digest,
                    code=code,
                    config=configs[name],
                    seed=seed,
                    evaluations=evaluation.evaluations,
                    reference=exact_front is not None,
                    constants=DEFAULT.as_dict(),
                )
                specs.append(
                    RunSpec(
                        algorithm,
                        name,
                        item["name"],
                        item["file"],
                        seed,
                        evaluation.evaluations,
                        configs[name],
                        exact_front,
                        run_key,
                        (tuple(ref["ideal"]), tuple(ref["payoff_nadir"])),
                    )
                )
    return specs


# ---- running ------------------------------------------------------------------------------------


def cached(spec: RunSpec) -> bool:
    try:
        return json.loads(spec.file.read_text()).get("key") == spec.key
    except (OSError, ValueError):
        return False


def execute(spec: RunSpec) -> dict:
    """Run one spec unless its result is cached; never raises (a failure is a record)."""
    if cached(spec):
        return dict(_record(spec), status="ok", cached=True, seconds=json.loads(spec.file.read_text())["seconds"])
    return finish(spec, compute(spec))


def compute(spec: RunSpec) -> dict:
    """The run's file content (``run``) or its error, with its seconds; writes nothing, so it may
    run on any Dask worker that sees the spec's files."""
    from flyover.tuning.runner import evaluate, instance_setup

    started = time.perf_counter()
    try:
        # IGD+ only against an exact front (None otherwise): the report recomputes every indicator
        # from the stored fronts against the fixed references, so no run's file depends on others
        indicators, result = evaluate(
            spec.config,
            spec.instance_file,
            spec.seed,
            evaluations=spec.evaluations,
            exact_front=spec.exact_front,
            known_box=spec.known_box,
        )
        instance = instance_setup(spec.instance_file, spec.exact_front, spec.known_box).instance
        run = dict(result.to_json(instance), key=spec.key, variant=spec.variant, indicators=indicators)
    except Exception as error:  # noqa: BLE001 - a failed run is recorded, the study goes on
        message = " ".join(f"{type(error).__name__}: {error}".split())
        return {"error": message, "seconds": time.perf_counter() - started}
    return {"run": run, "seconds": time.perf_counter() - started}


def finish(spec: RunSpec, outcome: dict) -> dict:
    """Store a computed run's file (atomically) and return its record."""
    if "error" in outcome:
        return dict(_record(spec), status="failed", error=outcome["error"], seconds=outcome["seconds"])
    write_json(spec.file, outcome["run"], indent=None)
    return dict(_record(spec), status="ok", cached=False, seconds=outcome["seconds"])


def _record(spec: RunSpec) -> dict:
    return {
        "instance": spec.instance,
        "variant": spec.variant,
        "seed": spec.seed,
        "config": spec.config,
        "file": str(spec.file),
        "key": spec.key,
    }


def _portable(spec: RunSpec) -> RunSpec:
    """The spec with absolute file paths, for a worker whose folder is not the study's."""
    return replace(spec, instance_file=absolute(spec.instance_file), exact_front=absolute(spec.exact_front))


def records_in_order(params: StudyParams, specs: list[RunSpec], progress) -> list[dict]:
    """Every spec's record, in the specs' order. The runs not cached are computed by ``n_jobs``
    local processes (joblib) or on the Dask cluster of ``tuning.dask_scheduler``; this process
    writes each run's file as it arrives (an interrupted stage keeps every finished run)."""
    records = [execute(s) if cached(s) else None for s in specs]
    progress.advance(sum(r is not None for r in records))
    todo = [i for i, r in enumerate(records) if r is None]
    portable = [_portable(specs[i]) for i in todo]
    if params.tuning.dask_scheduler is None:
        outcomes = Parallel(n_jobs=params.evaluation.n_jobs, return_as="generator_unordered")(
            delayed(_numbered)(position, spec) for position, spec in enumerate(portable)
        )
    else:
        outcomes = map_unordered(compute, portable, params.tuning.dask_scheduler)
    for position, outcome in outcomes:
        records[todo[position]] = finish(specs[todo[position]], outcome)
        progress.advance()
    return records


def _numbered(position: int, spec: RunSpec) -> tuple[int, dict]:
    # a Ctrl-C reaches every process of the terminal: the stage's own process stops the study
    # (and its workers); a worker interrupted mid-compilation would print a traceback instead
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    return position, compute(spec)


def run_all(params: StudyParams, algorithm: str) -> dict:
    started = time.perf_counter()
    specs = plan(params, algorithm)
    todo = sum(not cached(s) for s in specs)
    where = (
        f"the Dask scheduler {params.tuning.dask_scheduler}"
        if params.tuning.dask_scheduler
        else f"{params.evaluation.n_jobs} workers"
    )
    print(f"evaluate@{algorithm}: {len(specs)} runs, {len(specs) - todo} cached, {todo} to run on {where}", flush=True)
    with stage_progress(params, f"evaluate@{algorithm}", len(specs)) as progress:
        records = records_in_order(params, specs, progress)
    failed = [r for r in records if r["status"] != "ok"]
    for r in failed:
        print(f"evaluate@{algorithm}: FAILED {r['instance']} {r['variant']} seed {r['seed']}: {r['error']}")
    summary = {
        "algorithm": algorithm,
        "evaluations": params.evaluation.evaluations,
        "seeds": params.evaluation.seeds,
        "mode": params.mode,
        "runs": records,
        "failed": len(failed),
        "run_seconds": sum(r["seconds"] for r in records if r["status"] == "ok"),
        "seconds": time.perf_counter() - started,
    }
    write_json(OUT / f"{algorithm}.json", summary)
    return summary


def main(params: StudyParams, argv) -> None:
    if len(argv) != 1 or argv[0] not in params.algorithms:
        raise InputError(
            f"usage: python -m flyover.pipeline.stages.evaluate ALGORITHM (one of {', '.join(params.algorithms)})"
        )
    summary = run_all(params, argv[0])
    print(f"evaluate@{argv[0]}: {len(summary['runs']) - summary['failed']} runs ok, {summary['failed']} failed")


if __name__ == "__main__":
    sys.exit(run_stage("evaluate", main))
