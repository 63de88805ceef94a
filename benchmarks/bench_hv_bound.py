"""How tight the weighted-sum HV bound is, on public test cases (exact fronts from ../shared/vectors, else
solvers.exact).

    python benchmarks/bench_hv_bound.py [--instances TestCase1_1 TestCase2_1] [--weights 10 21 66]

For each instance and sweep size n (the supported-points sweep: n Das-Dennis weight vectors plus
the six lexicographic optima), in the box the study uses for a non-exact reference (ideal to the
payoff-table nadir, reference point 1.1): HV of the supported points S and the volume of the
polytope U their weighted optima cut from the box, both as a share of the exact front's HV P
(S <= P <= U must hold), and rho = S / U, the factor by which an HV % measured against S is
bounded from below. Also the sweep's seconds.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_quality import SHARED, exact_fronts  # noqa: E402

from flyover.instances import load  # noqa: E402
from flyover.solvers.exact.dijkstra import reference_box  # noqa: E402
from flyover.solvers.exact.supported import supported_front  # noqa: E402
from flyover.solvers.indicators import Box, hypervolume, hypervolume_upper_bound  # noqa: E402
from flyover.solvers.objectives import OBJECTIVES  # noqa: E402


def bound_row(name: str, n_weights: int) -> str:
    instance = load(SHARED / "instances" / "public" / f"{name}.mat")
    exact_F = exact_fronts(name, instance)[0]
    began = time.perf_counter()
    sweep = supported_front(instance, OBJECTIVES, n_weights)
    seconds = time.perf_counter() - began
    box = Box(*reference_box(instance))
    P = hypervolume(exact_F, box)
    S = hypervolume(sweep.points(), box)
    U = hypervolume_upper_bound(sweep.stats["weighted_optima"], box)
    assert S <= P * (1 + 1e-9) and P <= U * (1 + 1e-9), (name, n_weights, S, P, U)
    return (
        f"| {name} | {n_weights} | {len(sweep.solutions)} | {len(exact_F)} | {S / P:.3f} | {U / P:.3f} | "
        f"{S / U:.3f} | {seconds:.1f} |"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--instances", nargs="+", default=["TestCase1_1", "TestCase1_3", "TestCase2_1", "TestCase2_3"])
    parser.add_argument("--weights", nargs="+", type=int, default=[10, 21, 66])
    args = parser.parse_args()
    print("| instance | weights | supported pts | exact pts | HV(S)/HV(P) | vol(U)/HV(P) | rho | sweep s |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for name in args.instances:
        for n_weights in args.weights:
            print(bound_row(name, n_weights), flush=True)


if __name__ == "__main__":
    main()
