"""How close the default-configured runs come to the exact Pareto front.

    python benchmarks/bench_quality.py [--instances TestCase1_1 TestCase2_1] [--seeds 10]
                                       [--evaluations 20000] [--mode three] [--jobs 1]

For each instance and algorithm (SPEC §6 defaults), runs seeds 0..N-1 and prints the median (and
range) of HV as a percentage of the exact front's HV and of IGD+ to the exact front, in SPEC §7's
exact box (ideal from the exact optima, nadir of the exact front, reference point 1.1):
- in the three objectives, against the exact tri-objective front;
- in the pair length-risk, against the exact length-risk front (the run's points projected,
  then filtered to the non-dominated ones).
Exact fronts come from ../shared/vectors (beside the repository) when present, else from solvers.exact.pareto.
"""

from __future__ import annotations

import argparse
import json
import time
from concurrent.futures import ProcessPoolExecutor
from functools import cache
from pathlib import Path

import numpy as np

from flyover.instances import load
from flyover.solvers.emo.run import default_config, solve
from flyover.solvers.indicators import (
    Box,
    box_for,
    hypervolume,
    hypervolume_normalised,
    igd_plus,
    igd_plus_normalised,
    nondominated,
)

SHARED = Path(__file__).resolve().parents[1].parent / "shared"


def exact_fronts(name: str, instance) -> tuple[np.ndarray, np.ndarray, str]:
    vectors = SHARED / "vectors" / f"{name}.json"
    if vectors.exists():
        fronts = json.loads(vectors.read_text())["fronts"]
        return np.array(fronts["length_energy_risk"]), np.array(fronts["length_risk"]), str(vectors)
    from flyover.solvers.exact.pareto import pareto_front

    tri = pareto_front(instance, ("length", "energy", "risk"))
    pair = pareto_front(instance, ("length", "risk"))
    return tri.points(("length", "energy", "risk")), pair.points(("length", "risk")), "solvers.exact.pareto"


def scores(F: np.ndarray, box3: Box, tri: np.ndarray, box2: Box, pair: np.ndarray) -> dict:
    projected = box2.normalise(F[:, [0, 2]])
    projected = projected[nondominated(projected)]
    pair_n = box2.normalise(pair)
    return {
        "hv3": 100 * hypervolume(F, box3) / hypervolume(tri, box3),
        "igd3": igd_plus(F, tri, box3),
        "hv2": 100 * hypervolume_normalised(projected) / hypervolume_normalised(pair_n),
        "igd2": igd_plus_normalised(projected, pair_n),
        "length": F[:, 0].min() / box3.ideal[0],
        "risk": F[:, 2].min() / box3.ideal[2],
    }


@cache
def setting(name: str):
    """Instance, exact fronts and boxes, once per worker process."""
    instance = load(SHARED / "instances" / "public" / f"{name}.mat")
    tri, pair, _ = exact_fronts(name, instance)
    box3 = box_for(instance, tri)
    box2 = Box(box3.ideal[[0, 2]], pair.max(axis=0))  # the pair's exact box: same ideal, its front's nadir
    return instance, tri, pair, box3, box2


def one_run(task):
    name, algorithm, mode, seed, evaluations = task
    instance, tri, pair, box3, box2 = setting(name)
    started = time.process_time()
    result = solve(instance, default_config(algorithm, mode), evaluations, seed, exact_box=box3, reference_front=tri)
    return name, algorithm, seed, scores(result.F, box3, tri, box2, pair), time.process_time() - started


def summary(values) -> str:
    values = np.asarray(values)
    return f"{np.median(values):.3f} [{values.min():.3f}, {values.max():.3f}]"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--instances", nargs="*", default=["TestCase1_1", "TestCase2_1"])
    parser.add_argument("--algorithms", nargs="*", default=["nsga2", "nsga3", "spea2"])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--evaluations", type=int, default=20000)
    parser.add_argument("--mode", default="three")
    parser.add_argument("--jobs", type=int, default=1)
    args = parser.parse_args()
    tasks = [
        (name, algorithm, args.mode, seed, args.evaluations)
        for name in args.instances
        for algorithm in args.algorithms
        for seed in range(args.seeds)
    ]
    with ProcessPoolExecutor(args.jobs) as pool:
        results = list(pool.map(one_run, tasks))
    print(
        f"{args.seeds} seeds, {args.evaluations} evaluations, mode {args.mode}, default settings (SPEC §6); "
        f"median [min, max]"
    )
    print(
        "| instance | algorithm | HV % of exact (3 obj) | IGD+ (3 obj) | HV % of exact (length-risk) | "
        "IGD+ (length-risk) | least length / optimum | least risk / optimum | CPU s/run |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for name in args.instances:
        for algorithm in args.algorithms:
            rows = [(s, t) for n, a, _, s, t in results if n == name and a == algorithm]
            col = lambda key, rows=rows: summary([s[key] for s, _ in rows])  # noqa: E731
            print(
                f"| {name} | {algorithm} | {col('hv3')} | {col('igd3')} | {col('hv2')} | {col('igd2')} | "
                f"{col('length')} | {col('risk')} | {np.median([t for _, t in rows]):.1f} |"
            )


if __name__ == "__main__":
    main()
