"""The paper's operators against the flyover set: how close each gets to the exact front.

    python benchmarks/bench_operators.py [--instances TestCase1_1 TestCase2_1] [--algorithms nsga2]
        [--seeds 10] [--evaluations 20000] [--operators paper flyover] [--jobs 2] [--set segment=6 ...]

Per instance, algorithm and operator set (SPEC §6's population and CR, the set's default
components unless --set overrides a RunConfig field), seeds 0..N-1: the median [min, max] of HV as
a percentage of the exact front's HV in the exact box (ideal and the exact front's nadir,
reference point 1.1), in the three objectives and in the length-risk projection (benchmarks/
bench_quality.py's scores), the least length over the optimum, the CPU seconds of a run, the
state-graph edges its operators relaxed and the points of its front (the final population's
distinct non-dominated objective vectors). The exact fronts are only rulers: the runs never see them
(``solve`` gets the box for its history; the operators normalise by the payoff box)."""

from __future__ import annotations

import argparse
import dataclasses
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_quality import scores, setting, summary  # noqa: E402

from flyover.solvers.emo.run import default_config, solve  # noqa: E402


def one_run(task):
    name, algorithm, operators, changes, seed, evaluations = task
    instance, tri, pair, box3, box2 = setting(name)
    config = dataclasses.replace(default_config(algorithm, operators=operators), **dict(changes)).validate()
    result = solve(instance, config, evaluations, seed, exact_box=box3)
    return (
        name,
        algorithm,
        operators,
        seed,
        scores(result.F, box3, tri, box2, pair),
        result.cpu_seconds,
        result.counters.extra.get("relaxed_edges", 0),
        len(result.F),
    )


def parse_changes(items) -> tuple:
    changes = []
    for item in items:
        key, value = item.split("=", 1)
        changes.append((key, None if value == "none" else type_of(key)(value)))
    return tuple(changes)


def type_of(key: str):
    return {"pop_size": int, "segment": int, "window": int}.get(
        key, lambda v: v if v.isalpha() or "+" in v else float(v)
    )


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--instances", nargs="*", default=["TestCase1_1", "TestCase2_1"])
    parser.add_argument("--algorithms", nargs="*", default=["nsga2"])
    parser.add_argument("--operators", nargs="*", default=["paper", "flyover"])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--evaluations", type=int, default=20000)
    parser.add_argument("--jobs", type=int, default=1)
    parser.add_argument(
        "--set",
        nargs="*",
        default=[],
        metavar="FIELD=VALUE",
        help="RunConfig fields for the flyover runs (e.g. segment=6 seed_share=0.1)",
    )
    args = parser.parse_args()
    changes = parse_changes(args.set)
    tasks = [
        (name, algorithm, operators, changes if operators != "paper" else (), seed, args.evaluations)
        for name in args.instances
        for algorithm in args.algorithms
        for operators in args.operators
        for seed in range(args.seeds)
    ]
    results = []
    with ProcessPoolExecutor(args.jobs) as pool:
        for result in pool.map(one_run, tasks):  # one line per run on stderr, as they come
            results.append(result)
            name, algorithm, operators, seed, score, cpu, edges, points = result
            print(
                f"{name} {algorithm} {operators} seed {seed}: HV3 {score['hv3']:.2f} % HV2 {score['hv2']:.2f} % "
                f"CPU {cpu:.2f} s, {edges} edges, {points} front points",
                file=sys.stderr,
                flush=True,
            )
    print(
        f"{args.seeds} seeds, {args.evaluations} evaluations; flyover changes {dict(changes) or 'none'}; "
        f"median [min, max]"
    )
    print(
        "| instance | algorithm | operators | HV % of exact (3 obj) | HV % of exact (length-risk) | "
        "least length / optimum | CPU s/run | relaxed edges/run | front points/run |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for name in args.instances:
        for algorithm in args.algorithms:
            for operators in args.operators:
                rows = [(s, t, e, p) for n, a, o, _, s, t, e, p in results if (n, a, o) == (name, algorithm, operators)]
                hv3, hv2, length = (summary([s[key] for s, _, _, _ in rows]) for key in ("hv3", "hv2", "length"))
                print(
                    f"| {name} | {algorithm} | {operators} | {hv3} | {hv2} | {length} | "
                    f"{summary([t for _, t, _, _ in rows])} | {np.median([e for _, _, e, _ in rows]):.3g} | "
                    f"{np.median([p for _, _, _, p in rows]):.0f} |"
                )


if __name__ == "__main__":
    main()
