"""Throughput of the batch evaluator ``Objectives.evaluate_flat`` on random feasible paths.

    python benchmarks/bench_evaluator.py [--paths 10000] [--sizes 50 250] [--repeat 5]

Paths come from the evolutionary sampling (random walks, three-rule levels) on generated
instances; the time is the best of ``--repeat`` calls on one flattened batch (one core: numpy
only). Prints steps per second.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from flyover.instances.generator import generate
from flyover.solvers.emo.chromosome import MoveTable
from flyover.solvers.emo.operators import random_chromosome
from flyover.solvers.objectives import Objectives
from flyover.solvers.paths import flatten


def bench(size: int, n_paths: int, repeat: int, seed: int = 0):
    instance = generate(size, 1, seed)
    table, rng = MoveTable.build(instance), np.random.default_rng(seed)
    started = time.perf_counter()
    paths = [random_chromosome(table, rng).path for _ in range(n_paths)]
    sampling = time.perf_counter() - started
    objectives = Objectives(instance)
    cells, levels, offsets = flatten(paths)
    steps = len(cells) - n_paths
    objectives.evaluate_flat(cells[: offsets[10]], levels[: offsets[10]], offsets[:11])  # warm-up
    best = best_cpu = np.inf
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        F = objectives.evaluate_flat(cells, levels, offsets)
        best, best_cpu = min(best, time.perf_counter() - t), min(best_cpu, time.process_time() - c)
    t = time.perf_counter()
    flatten(paths)
    flattening = time.perf_counter() - t
    assert np.all(np.isfinite(F))
    print(
        f"{instance.name}: {n_paths} paths, {steps} steps (mean {steps / n_paths:.0f}/path); "
        f"evaluate_flat best of {repeat}: {best * 1000:.1f} ms wall = {steps / best / 1e6:.1f} M steps/s "
        f"({steps / best_cpu / 1e6:.1f} M steps/s by CPU time); "
        f"flatten {flattening * 1000:.1f} ms; sampling the paths {sampling:.1f} s"
    )


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--paths", type=int, default=10000)
    parser.add_argument("--sizes", type=int, nargs="*", default=[50, 250])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    print(f"threads: OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS', 'unset')}")
    for size in args.sizes:
        bench(size, args.paths, args.repeat)


if __name__ == "__main__":
    main()
