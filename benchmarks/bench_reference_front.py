"""One reconstructed instance's (1+eps)-approximate tri-objective front as the reference stage
makes it, and the bound rho it gives the true HV %: points, labels popped, CPU seconds of the
front (graph and heuristics included), peak resident memory, and rho from eps alone and from
every bound (the lower-bound set, the weighted optima and supported points of the tuner's sweep,
as ``reports.scoring.hv_true_factor`` takes them in the reference stage).

    OMP_NUM_THREADS=1 python benchmarks/bench_reference_front.py SIZE VERSION EPS [--time-limit S]

e.g. ``200 1 0.003`` for T4-1 (TestCase4_1_reconstructed). One JSON line.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import time

import numpy as np

from flyover.instances import dataset
from flyover.reports import scoring
from flyover.solvers.exact.dijkstra import reference_box
from flyover.solvers.exact.pareto import pareto_front
from flyover.solvers.objectives import OBJECTIVES
from flyover.tuning.reference import supported_sweep


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("size", type=int)
    parser.add_argument("version", type=int)
    parser.add_argument("eps", type=float)
    parser.add_argument("--time-limit", type=float)
    args = parser.parse_args(argv)
    instance = dataset.reconstructed(args.size, args.version)
    cpu, began = time.process_time(), time.perf_counter()
    front = pareto_front(instance, OBJECTIVES, eps=args.eps, time_limit=args.time_limit)
    cpu, wall = time.process_time() - cpu, time.perf_counter() - began
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20
    row = {
        "instance": instance.name,
        "eps": args.eps,
        "complete": front.eps is not None,
        "points": len(front.solutions),
        "labels_popped": front.stats["labels_popped"],
        "cpu_s": round(cpu, 1),
        "wall_s": round(wall, 1),
        "peak_GB": round(peak, 2),
        "load": round(os.getloadavg()[0], 2),
    }
    if front.eps is not None:
        A = front.points(OBJECTIVES)
        ideal, payoff_nadir = reference_box(instance)
        sweep = supported_sweep(instance)
        with_sweep = np.vstack([A, sweep.points()])
        box = scoring.exact_box(ideal, payoff_nadir, with_sweep, False)
        row["rho_eps"] = round(scoring.hv_true_factor(A, args.eps, box, None, None), 4)
        optima = sweep.stats["weighted_optima"]
        row["rho"] = round(scoring.hv_true_factor(with_sweep, args.eps, box, optima, front.lower), 4)
    print(json.dumps(row), flush=True)


if __name__ == "__main__":
    main()
