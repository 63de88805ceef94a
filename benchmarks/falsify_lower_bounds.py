"""Try to beat the published lower-bound sets: every final front of fresh EMO runs (both operator
sets, three algorithms, default parameters) and, with ``--coarse EPS``, a coarser (1 + EPS)-approximate
front, must be no better than some row of the instance's lower-bound set. Then the same points
against the bound raised by 2 %, which they must beat (a test that can fail).

    OMP_NUM_THREADS=1 python benchmarks/falsify_lower_bounds.py [LABEL ...] [--evaluations N]
        [--seeds S] [--coarse EPS]

One line per instance: points tried, points the bound does not cover (must be 0), points the
raised bound does not cover (must be > 0), seconds. Exit 1 if any bound is beaten.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from flyover.pipeline import references
from flyover.solvers.emo.run import default_config, solve
from flyover.solvers.exact.pareto import pareto_front
from flyover.solvers.objectives import OBJECTIVES


def uncovered(points: np.ndarray, lower: np.ndarray) -> int:
    """How many points are better than every row of ``lower`` somewhere (1e-9 relative slack)."""
    return int((~references.lower_bounded(points, lower)).sum())


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("labels", nargs="*", help="default: T3-1 ... T5-4")
    parser.add_argument("--evaluations", type=int, default=20_000)
    parser.add_argument("--seeds", type=int, default=1)
    parser.add_argument("--coarse", type=float, help="also a (1 + EPS)-approximate front")
    args = parser.parse_args(argv)
    beaten = 0
    for label in args.labels or [x for x in references.labels() if x[:2] in ("T3", "T4", "T5")]:
        began = time.perf_counter()
        record = references.verified(references.file_of(label))
        instance = references.instance_of(label)
        lower = np.array(record["certificate"]["lower_bound"])
        found = []
        for operators in ("paper", "flyover"):
            for algorithm in ("nsga2", "nsga3", "spea2"):
                config = default_config(algorithm, operators=operators)
                found += [solve(instance, config, args.evaluations, seed).F for seed in range(1, args.seeds + 1)]
        if args.coarse:
            found.append(pareto_front(instance, OBJECTIVES, eps=args.coarse).points(OBJECTIVES))
        points = np.vstack(found)
        misses, raised = uncovered(points, lower), uncovered(points, lower * 1.02)
        beaten += misses
        print(
            f"{label}: {len(points)} points, {misses} not covered by the lower bound, "
            f"{raised} not covered by it raised 2 %, {time.perf_counter() - began:.0f} s",
            flush=True,
        )
    return 1 if beaten else 0


if __name__ == "__main__":
    sys.exit(main())
