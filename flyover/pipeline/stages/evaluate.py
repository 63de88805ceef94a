"""Pipeline stage ``evaluate@ALGORITHM``: the study's runs of one algorithm, tuned and default.

Reads params.yaml's ``evaluation`` section. For every instance, the tuned configuration (from the
tuning stage's file for the instance's test case) and the default one (SPEC §6) each run with
the K evaluation seeds of ``tuning.seeds.evaluation_seeds`` — disjoint from the tuning seeds —
through the one runner ``tuning.runner.evaluate``, ``n_jobs`` at a time (joblib).

Each finished run is a file ``data/runs/ALGORITHM/INSTANCE/VARIANT-sSEED.json`` (the solver's
front file plus its indicators and a content key). The folder is a persistent DVC output: an
interrupted stage reruns only the runs whose file is missing or whose key no longer matches. A
run that fails is recorded as failed in ``data/evaluation/ALGORITHM.json`` and the study goes on.
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from joblib import Parallel, delayed

from flyover.errors import InputError
from flyover.io import write_json
from flyover.pipeline import layout
from flyover.pipeline.cache import code_digest, instance_digest, key
from flyover.pipeline.params import TUNED_PARAMETERS, StudyParams, run_stage

INSTANCES = layout.index(layout.INSTANCES)
REFERENCE = layout.index(layout.REFERENCE)
TUNING = layout.TUNING
RUNS = layout.RUNS
OUT = layout.EVALUATION
VARIANTS = ("tuned", "default")
# The sources a run's result depends on (a change there invalidates the cached runs).
RUN_CODE = ("solvers/emo", "solvers/objectives.py", "solvers/indicators.py", "solvers/paths.py",
            "solvers/exact/dijkstra.py", "solvers/exact/graph.py", "solvers/exact/front.py",
            "tuning/runner.py", "tuning/reference.py", "tuning/seeds.py", "tuning/space.py",
            "instances/model.py", "instances/paths.py", "instances/constants.py")


@dataclass(frozen=True)
class RunSpec:
    algorithm: str
    variant: str
    instance: str
    instance_file: str
    seed: int
    evaluations: int
    config: dict        # RunConfig fields
    exact_front: str | None
    key: str

    @property
    def file(self) -> Path:
        return RUNS / self.algorithm / self.instance / f"{self.variant}-s{self.seed}.json"


# ---- what to run --------------------------------------------------------------------------------

def tuned_config(algorithm: str, group: str, mode: str) -> dict:
    file = TUNING / algorithm / f"{group}.json"
    try:
        incumbent = json.loads(file.read_text())["incumbent"]
    except (OSError, ValueError, KeyError):
        raise InputError("no tuned configuration (run the tuning stage first)", str(file)) from None
    config = {name: incumbent[name] for name in TUNED_PARAMETERS if name in incumbent}
    return {"algorithm": algorithm, "mode": mode, **config}


def tuning_groups(algorithm: str) -> dict[str, str]:
    """Instance name -> the training set (test case or instance) its tuned configuration is from."""
    file = TUNING / algorithm / "index.json"
    try:
        index = json.loads(file.read_text())["groups"]
    except (OSError, ValueError, KeyError):
        raise InputError("no tuning index (run the tuning stage first)", str(file)) from None
    return {name: group for group, entry in index.items() for name in entry["instances"]}


def default_config(algorithm: str, mode: str) -> dict:
    from flyover.solvers.emo.run import default_config as solver_default

    return solver_default(algorithm, mode).to_json()


def plan(params: StudyParams, algorithm: str) -> list[RunSpec]:
    from flyover.instances.constants import DEFAULT
    from flyover.instances.matfile import load
    from flyover.tuning.seeds import evaluation_seeds

    evaluation = params.evaluation
    reference = json.loads(REFERENCE.read_text())["instances"]
    specs = []
    code = code_digest(RUN_CODE)
    groups = tuning_groups(algorithm)
    for item in json.loads(INSTANCES.read_text())["instances"]:
        digest = instance_digest(load(item["file"]))
        group = groups.get(item["name"])
        if group is None:
            raise InputError(f"{item['name']} has no tuned configuration (rerun the tuning stage)",
                             str(TUNING / algorithm / "index.json"))
        ref = reference[item["name"]]
        exact_front = ref["file"] if ref["exact"] else None
        configs = {"tuned": tuned_config(algorithm, group, params.mode),
                   "default": default_config(algorithm, params.mode)}
        for variant in VARIANTS:
            for seed in evaluation_seeds(evaluation.seeds):
                run_key = key(instance=digest, code=code, config=configs[variant], seed=seed,
                              evaluations=evaluation.evaluations, reference=exact_front is not None,
                              constants=DEFAULT.as_dict())
                specs.append(RunSpec(algorithm, variant, item["name"], item["file"], seed,
                                     evaluation.evaluations, configs[variant], exact_front, run_key))
    return specs


# ---- running ------------------------------------------------------------------------------------

def cached(spec: RunSpec) -> bool:
    try:
        return json.loads(spec.file.read_text()).get("key") == spec.key
    except (OSError, ValueError):
        return False


def execute(spec: RunSpec) -> dict:
    """Run one spec unless its result is cached; never raises (a failure is a record)."""
    record = {"instance": spec.instance, "variant": spec.variant, "seed": spec.seed,
              "config": spec.config, "file": str(spec.file), "key": spec.key}
    if cached(spec):
        return dict(record, status="ok", cached=True, seconds=json.loads(spec.file.read_text())["seconds"])
    from flyover.tuning.runner import evaluate, instance_setup

    started = time.perf_counter()
    try:
        # IGD+ only against an exact front (None otherwise): the report recomputes every indicator
        # from the stored fronts against the fixed references, so no run's file depends on others
        indicators, result = evaluate(spec.config, spec.instance_file, spec.seed,
                                      evaluations=spec.evaluations, exact_front=spec.exact_front)
        instance = instance_setup(spec.instance_file, spec.exact_front).instance
        run = dict(result.to_json(instance), key=spec.key, variant=spec.variant, indicators=indicators)
        write_json(spec.file, run, indent=None)
    except Exception as error:  # noqa: BLE001 - a failed run is recorded, the study goes on
        message = " ".join(f"{type(error).__name__}: {error}".split())
        return dict(record, status="failed", error=message, seconds=time.perf_counter() - started)
    return dict(record, status="ok", cached=False, seconds=time.perf_counter() - started)


def run_all(params: StudyParams, algorithm: str) -> dict:
    started = time.perf_counter()
    specs = plan(params, algorithm)
    todo = sum(not cached(s) for s in specs)
    print(f"evaluate@{algorithm}: {len(specs)} runs, {len(specs) - todo} cached, {todo} to run "
          f"on {params.evaluation.n_jobs} workers")
    records = Parallel(n_jobs=params.evaluation.n_jobs, verbose=0)(delayed(execute)(s) for s in specs)
    failed = [r for r in records if r["status"] != "ok"]
    for r in failed:
        print(f"evaluate@{algorithm}: FAILED {r['instance']} {r['variant']} seed {r['seed']}: {r['error']}")
    summary = {"algorithm": algorithm, "evaluations": params.evaluation.evaluations,
               "seeds": params.evaluation.seeds, "mode": params.mode,
               "runs": records, "failed": len(failed),
               "run_seconds": sum(r["seconds"] for r in records if r["status"] == "ok"),
               "seconds": time.perf_counter() - started}
    write_json(OUT / f"{algorithm}.json", summary)
    return summary


def main(params: StudyParams, argv) -> None:
    if len(argv) != 1 or argv[0] not in params.algorithms:
        raise InputError(f"usage: python -m flyover.pipeline.stages.evaluate ALGORITHM (one of "
                         f"{', '.join(params.algorithms)})")
    summary = run_all(params, argv[0])
    print(f"evaluate@{argv[0]}: {len(summary['runs']) - summary['failed']} runs ok, "
          f"{summary['failed']} failed")


if __name__ == "__main__":
    sys.exit(run_stage("evaluate", main))

