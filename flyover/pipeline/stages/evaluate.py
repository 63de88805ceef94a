"""Pipeline stage ``evaluate@ALGORITHM``: the study's runs of one algorithm, tuned and default.

Reads params.yaml's ``evaluation`` section. For every instance, each variant of params.yaml's
operator sets (``reports.variants``: tuned, from the tuning stage's file for the instance's test
case, and default, SPEC §6) runs with the K evaluation seeds of ``tuning.seeds.evaluation_seeds``
— disjoint from the tuning seeds — through the one runner ``tuning.runner.scored_run``, ``n_jobs``
at a time (joblib), or on the Dask cluster of ``tuning.dask_scheduler`` when it is set (the same
files either way). What to run and which runs are cached: ``flyover.pipeline.runs``.

Each finished run is a file ``data/runs/ALGORITHM/INSTANCE/VARIANT-sSEED.json`` (the solver's
front file plus its indicators and a content key). The folder is a persistent DVC output: an
interrupted stage reruns only the runs whose file is missing or whose key no longer matches. A
run that fails is recorded as failed in ``data/evaluation/ALGORITHM.json`` and the study goes on.
"""

from __future__ import annotations

import sys
import time

from flyover.core.errors import InputError
from flyover.core.guarded import local_processes
from flyover.pipeline.params import StudyParams
from flyover.pipeline.progress import stage_progress
from flyover.pipeline.records import EvaluationSummary
from flyover.pipeline.runs import plan, records_in_order, stored
from flyover.pipeline.stage import run_stage


def run_all(params: StudyParams, algorithm: str) -> EvaluationSummary:
    started = time.perf_counter()
    specs = plan(params, algorithm)
    found = [stored(s) for s in specs]
    for f in found:
        if f.damage is not None:  # never trusted: run again
            print(f"evaluate@{algorithm}: {f.damage} (damaged: recomputed)", flush=True)
    todo = sum(not f.ok for f in found)
    where = (
        f"the Dask scheduler {params.tuning.dask_scheduler}"
        if params.tuning.dask_scheduler
        else f"{local_processes(params.evaluation.n_jobs, todo)} workers"
    )
    print(f"evaluate@{algorithm}: {len(specs)} runs, {len(specs) - todo} cached, {todo} to run on {where}", flush=True)
    with stage_progress(params, f"evaluate@{algorithm}", len(specs)) as progress:
        records = records_in_order(params, specs, progress, found)
    for r in records:
        if not r.ok:
            print(f"evaluate@{algorithm}: FAILED {r.instance} {r.variant} seed {r.seed}: {r.error}")
    evaluation = params.evaluation
    summary = EvaluationSummary(
        algorithm, evaluation.evaluations, evaluation.seeds, params.mode, tuple(records), time.perf_counter() - started
    )
    summary.write()
    return summary


def main(params: StudyParams, argv) -> None:
    if len(argv) != 1 or argv[0] not in params.algorithms:
        raise InputError(
            f"usage: python -m flyover.pipeline.stages.evaluate ALGORITHM (one of {', '.join(params.algorithms)})"
        )
    summary = run_all(params, argv[0])
    print(f"evaluate@{argv[0]}: {len(summary.runs) - len(summary.failed)} runs ok, {len(summary.failed)} failed")


if __name__ == "__main__":
    sys.exit(run_stage("evaluate", main))
