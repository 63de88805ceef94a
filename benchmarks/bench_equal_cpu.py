"""The flyover operators against the exact solver given the same CPU time, where no exact front is
affordable (issue target: a 250x250 grid).

    python benchmarks/bench_equal_cpu.py [--size 250] [--seeds 3] [--evaluations 20000] [--algorithm nsga2]

On ``generate(size, 1, 0)``: NSGA-II with the flyover set (defaults, seeds 0..N-1) from a fresh
process state (the flyover search graph built inside the run and counted); then the exact
tri-objective solver (NAMOA*dr, graph build included) cut off after the longest of those runs'
CPU seconds, its points being what it had proved Pareto-optimal by then. The exact solver's time
limit is wall-clock, so it is given as much wall time as it needs for the same CPU seconds:
one thread, on a machine with a free core its wall time and CPU time agree (the script prints
both; run it on an otherwise idle machine). HV in the box of the ideal and the payoff nadir (SPEC
§7, reference point 1.1), and in the box whose nadir is the worst of every point compared.
"""

from __future__ import annotations

import argparse
import copy
import time

import numpy as np

from flyover.instances.generator import generate
from flyover.solvers.emo.run import default_config, solve
from flyover.solvers.exact.dijkstra import reference_box
from flyover.solvers.exact.pareto import pareto_front
from flyover.solvers.indicators import Box, hypervolume
from flyover.solvers.objectives import OBJECTIVES


def flyover_runs(instance, box, algorithm, evaluations, seeds):
    config = default_config(algorithm, operators="flyover").validate()
    solve(generate(20, 1, 0), config, 400, 0)  # numba's kernels loaded before anything is timed
    runs = []
    for seed in range(seeds):
        clone = copy.deepcopy(instance)  # a fresh state: the run builds its search graph
        started = time.process_time()
        result = solve(clone, config, evaluations, seed, payoff=Box(*box))
        runs.append((np.asarray(result.F), time.process_time() - started))
        print(f"flyover {algorithm} seed {seed}: {runs[-1][1]:.2f} CPU s, {len(result.F)} points", flush=True)
    return runs


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=250)
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--evaluations", type=int, default=20000)
    parser.add_argument("--algorithm", default="nsga2")
    args = parser.parse_args()
    print(f"load {open('/proc/loadavg').read().split()[:3]}", flush=True)
    instance = generate(args.size, 1, 0)
    ideal, payoff_nadir = reference_box(instance)  # not counted: the study hands every run the box
    runs = flyover_runs(instance, (ideal, payoff_nadir), args.algorithm, args.evaluations, args.seeds)
    budget = max(cpu for _, cpu in runs)
    wall, cpu = time.perf_counter(), time.process_time()
    front = pareto_front(copy.deepcopy(instance), OBJECTIVES, time_limit=budget)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    exact_F = front.points(OBJECTIVES)
    print(
        f"exact (NAMOA*dr) cut at {budget:.2f} s: {cpu:.2f} CPU s, {wall:.2f} s wall, {len(exact_F)} points, "
        f"exact={front.exact}",
        flush=True,
    )
    union = np.vstack([F for F, _ in runs] + [exact_F.reshape(-1, 3)])
    for label, box in (("ideal-payoff nadir", Box(ideal, payoff_nadir)), ("union nadir", Box(ideal, union.max(0)))):
        exact_hv = hypervolume(exact_F, box) if len(exact_F) else 0.0
        flyover_hv = [hypervolume(F, box) for F, _ in runs]
        print(
            f"HV ({label} box): flyover median {np.median(flyover_hv):.4f} [{min(flyover_hv):.4f}, "
            f"{max(flyover_hv):.4f}], exact cut at equal CPU {exact_hv:.4f}"
        )
    print(f"load {open('/proc/loadavg').read().split()[:3]}", flush=True)


if __name__ == "__main__":
    main()
