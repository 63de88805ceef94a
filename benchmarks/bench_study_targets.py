"""The operator targets read off a finished study: how close each variant's evaluation runs end
to the exact front, in the three objectives and in the length-risk projection.

    cd STUDY_FOLDER && python BENCHMARKS/bench_study_targets.py [--targets T1=99,T2=97]

Run from the folder of a study whose evaluation stage is done (its ``params.yaml`` and ``data/``).
For every instance with an exact reference front and every algorithm and variant (tuned and
default, each operator set), over the stored evaluation runs (the study's seeds, disjoint from
its tuning seeds): the median [min, max] of HV as a percentage of the exact front's HV in
Table II's exact box (ideal and the exact front's nadir, reference point 1.1), and of HV in the
length-risk projection against the exact length-risk front (the run's points projected and
filtered, box: the same ideal and that front's nadir; as benchmarks/bench_quality.py). A
variant meets its test case's target when both medians reach it. The exact length-risk front
comes from ../shared/vectors when it holds the instance, else from solvers.exact. Each row also
gives the runs' median CPU seconds, and the end the flyover set's CPU over the paper set's, run by
run (same instance and seed, default parameters).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_quality import SHARED, summary  # noqa: E402

from flyover.instances import load  # noqa: E402
from flyover.pipeline import layout  # noqa: E402
from flyover.pipeline.params import load as load_params  # noqa: E402
from flyover.pipeline.study import load_study, read_json  # noqa: E402
from flyover.reports import scoring  # noqa: E402
from flyover.solvers.indicators import Box, hypervolume_normalised, nondominated  # noqa: E402


def length_risk_front(name: str, file: str) -> np.ndarray:
    vectors = SHARED / "vectors" / f"{name}.json"
    if vectors.exists():
        return np.array(read_json(vectors)["fronts"]["length_risk"])
    from flyover.solvers.exact.pareto import pareto_front

    return pareto_front(load(file), ("length", "risk")).points(("length", "risk"))


def projected_hv_percent(F: np.ndarray, pair: np.ndarray, box2: Box) -> float:
    projected = box2.normalise(F[:, [0, 2]])
    projected = projected[nondominated(projected)]
    return 100 * hypervolume_normalised(projected) / hypervolume_normalised(box2.normalise(pair))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--targets", default="T1=99,T2=97", help="test case=least median HV %%, comma-separated")
    args = parser.parse_args()
    targets = {k: float(v) for k, v in (item.split("=") for item in args.targets.split(","))}
    study = load_study(load_params())
    files = {i["name"]: i["file"] for i in read_json(layout.index(layout.INSTANCES))["instances"]}
    print("| instance | algorithm | variant | runs | HV % of exact (3 obj) | HV % (length-risk) | CPU s | target |")
    print("|---|---|---|---:|---|---|---|---|")
    met, total, cpu = 0, 0, {}
    for item in study.instances:
        name, ref = item["name"], study.reference[item["name"]]
        if not ref["exact"]:
            continue
        reference_F = study.reference_F[name]
        box3 = scoring.exact_box(ref["ideal"], ref["payoff_nadir"], reference_F, True)
        pair = length_risk_front(name, files[name])
        box2 = Box(box3.ideal[[0, 2]], pair.max(axis=0))
        by_column: dict = {}
        for run in study.runs.get(name, []):
            by_column.setdefault((run.algorithm, run.variant), []).append(run.F)
            cpu.setdefault((run.algorithm, run.variant), {})[name, run.seed] = final_cpu(run)
        target = targets.get(item["group"])
        for (algorithm, variant), fronts in sorted(by_column.items()):
            hv3 = [scoring.hv_percent(F, reference_F, box3) for F in fronts]
            hv2 = [projected_hv_percent(F, pair, box2) for F in fronts]
            verdict = "–"
            if target is not None:
                reached = min(np.median(hv3), np.median(hv2)) >= target
                met, total = met + reached, total + 1
                verdict = f"{'yes' if reached else 'no'} (≥ {target:g})"
            print(
                f"| {item['label']} ({name}) | {algorithm} | {variant} | {len(fronts)} | "
                f"{summary(hv3)} | {summary(hv2)} | {median_cpu(cpu[algorithm, variant], name):.2f} | "
                f"{verdict} |",
                flush=True,
            )
    print(f"\n{met} of {total} (instance, algorithm, variant) medians reach their test case's target")
    print_cpu_ratios(cpu)


def median_cpu(cpu_by_run: dict, instance: str) -> float:
    """The median CPU seconds of a column's runs on ``instance``."""
    return float(np.median([seconds for (name, _), seconds in cpu_by_run.items() if name == instance]))


def final_cpu(run) -> float:
    """The run's process CPU seconds at its last evaluation (NaN where the run did not record them)."""
    return float(run.cpu_seconds_at([run.evaluations])[0])


def print_cpu_ratios(cpu: dict) -> None:
    """Per algorithm: the flyover set's CPU seconds over the paper set's, run by run (same instance
    and seed, both with the algorithm's default parameters: the same evaluations and population)."""
    for algorithm in sorted({a for a, _ in cpu}):
        paper, flyover = cpu.get((algorithm, "default"), {}), cpu.get((algorithm, "flyover_default"), {})
        ratios = [flyover[key] / paper[key] for key in paper.keys() & flyover.keys() if paper[key] > 0]
        if ratios:
            print(
                f"{algorithm}: flyover / paper CPU seconds, default parameters, {len(ratios)} runs: {summary(ratios)}"
            )


if __name__ == "__main__":
    main()
