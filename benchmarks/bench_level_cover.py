"""The tri-objective searches with and without the cover across levels (docs/exact.md, "Cover
across levels"), side by side in one process on the same prepared graph: points, labels popped
and expanded, the search's CPU seconds (heuristics and offsets included, graph built before), and
the peak resident memory growth.

    python benchmarks/bench_level_cover.py [--instances TestCase1_1,TestCase2_1,150,200/1]
        [--eps 0] [--reps 2] [--time-limit S]

"without" gives every state offsets of inf: NAMOA*dr (or the apex search) as it was before the
cover, except that the heading-0 twin test compares all three objectives (part of the same change).
Without the cover and with it alternate, so a change of the machine's speed affects both.
"""

from __future__ import annotations

import argparse
import os
import resource
import time

import numpy as np

from flyover.instances import dataset
from flyover.instances.generator import generate
from flyover.solvers.exact import pareto
from flyover.solvers.exact import search_state as L
from flyover.solvers.exact.dijkstra import search_for
from flyover.solvers.exact.graph import LEVEL_OFFSET_DEPTH, level_offsets


def no_offsets(indptr, state_cell, costs, depth=LEVEL_OFFSET_DEPTH):
    return np.full((len(indptr) - 1, 2 * depth, costs.shape[1]), np.inf)


def run(search, eps: float, cover: bool, time_limit):
    pareto.level_offsets = level_offsets if cover else no_offsets
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    cpu, began = time.process_time(), time.perf_counter()
    heuristics = np.ascontiguousarray(search.heuristics([0, 1, 2]))
    state, complete = pareto.label_search(search, [0, 1, 2], heuristics, began, time_limit, eps_scale=1.0 + eps)
    cpu = time.process_time() - cpu
    grown = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) / 2**20
    c = state.counters
    return (
        f"cover={'yes' if cover else 'no ':3} complete={complete} points={state.n_solutions} "
        f"popped={int(c[L.POPS])} expanded={state.n_closed} cpu_s={cpu:.2f} wall_s={time.perf_counter() - began:.2f} "
        f"peak_growth_GB={grown:.2f} load={os.getloadavg()[0]:.2f}"
    )


def instance_of(name: str):
    """TestCase1_1 (rebuilt from the dataset's stream), 150 (generated, version 1, seed 0) or
    150/2 (the reconstructed TestCase3_2)."""
    if name.isdigit():
        return f"generated_{name}", generate(int(name), version=1, seed=0)
    if "/" in name:
        size, version = map(int, name.split("/"))
        return dataset.reconstructed_name(size, version), dataset.reconstructed(size, version)
    return name, dataset.rebuild(name)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--instances", default="TestCase1_1,TestCase2_1", help=instance_of.__doc__)
    parser.add_argument("--eps", type=float, default=0.0)
    parser.add_argument("--reps", type=int, default=2)
    parser.add_argument("--time-limit", type=float)
    args = parser.parse_args(argv)
    names = [n for n in args.instances.split(",") if n]
    for name in names:
        label, instance = instance_of(name)
        search = search_for(instance)
        for _ in range(args.reps):
            for cover in (False, True):
                print(f"{label:>14} eps={args.eps:g} {run(search, args.eps, cover, args.time_limit)}", flush=True)


if __name__ == "__main__":
    main()
