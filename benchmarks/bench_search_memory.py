"""Memory of the tri-objective label searches (NAMOA*dr, and the apex-path search for eps > 0):
the search state's arrays at the end and the process's peak resident memory, after and before
the search, on the public files and generated instances.

    python benchmarks/bench_search_memory.py [--public TestCase2_1] [--sizes 150] [--labels T3-1]
        [--eps 0,0.01] [--time-limit S]

One line per (instance, eps): points, labels popped and expanded, CPU seconds of the search
(time.process_time, heuristics included, graph built before), the load average, the state's
array bytes when it ends (open pool, staircase pool, closed labels, all), and the peak resident
memory before and after the search (``ru_maxrss``: the growth is what the search added at its
peak, growth copies included).
"""

from __future__ import annotations

import argparse
import os
import resource
import time
from pathlib import Path

import numpy as np

from flyover.instances import load
from flyover.instances.generator import generate
from flyover.pipeline.references import instance_of
from flyover.solvers.exact import pareto
from flyover.solvers.exact import search_state as L
from flyover.solvers.exact.dijkstra import search_for

PUBLIC = Path(__file__).resolve().parents[1].parent / "shared" / "instances" / "public"


def peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def measure(name: str, instance, eps: float, time_limit: float | None) -> str:
    search = search_for(instance)
    columns = [0, 1, 2]
    before = peak_mb()
    cpu, began = time.process_time(), time.perf_counter()
    heuristics = np.ascontiguousarray(search.heuristics(columns))
    state, complete = pareto.label_search(search, columns, heuristics, began, time_limit, eps_scale=1.0 + eps)
    cpu = time.process_time() - cpu
    c = state.counters

    def mb(*arrays):
        return sum(a.nbytes for a in arrays) / 2**20

    everything = [a for a in vars(state).values() if isinstance(a, np.ndarray)]
    return (
        f"{name:>14} eps={eps:g} complete={complete} points={state.n_solutions} popped={int(c[L.POPS])} "
        f"expanded={state.n_closed} cpu_s={cpu:.2f} load={os.getloadavg()[0]:.2f} "
        f"open_MB={mb(state.opool, state.opar):.0f} staircase_MB={mb(state.pool):.0f} "
        f"closed_MB={mb(state.lnode, state.lparent):.0f} state_MB={mb(*everything):.0f} "
        f"peak_MB before={before:.0f} after={peak_mb():.0f}"
    )


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--public", default="TestCase2_1")
    parser.add_argument("--sizes", default="")
    parser.add_argument("--labels", default="", help="paper instances rebuilt from the dataset's stream (T3-1, ...)")
    parser.add_argument("--eps", default="0,0.01")
    parser.add_argument("--time-limit", type=float)
    args = parser.parse_args(argv)
    runs = [(n, lambda n=n: load(PUBLIC / f"{n}.mat")) for n in args.public.split(",") if n]
    runs += [(f"generated_{s}", lambda s=s: generate(int(s), version=1, seed=0)) for s in args.sizes.split(",") if s]
    runs += [(label, lambda label=label: instance_of(label)) for label in args.labels.split(",") if label]
    for name, make in runs:
        instance = make()
        for eps in [float(e) for e in args.eps.split(",")]:
            print(measure(name, instance, eps, args.time_limit), flush=True)


if __name__ == "__main__":
    main()
