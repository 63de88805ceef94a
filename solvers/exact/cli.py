"""``flyover exact``: the exact front, the supported points or a MILP optimum of an instance."""

from __future__ import annotations

import sys
import time
from collections.abc import Mapping
from typing import Any

import numpy as np

from flyover.core.errors import InputError
from flyover.core.io import write_json
from flyover.instances import load
from flyover.solvers.exact.front import Front
from flyover.solvers.objectives import OBJECTIVES

METHODS = ("front", "approx", "supported", "milp")
SEARCHES = ("auto", "boba*", "boa*", "namoa*dr")
DEFAULT_EPS = 0.01
# More weighted sums than this find no more supported points on any grid the study uses, and the
# lattice of directions alone would need gigabytes long before (99999999999 ran out of memory).
MAX_WEIGHTS = 100_000


def register(subparsers):
    cmd = subparsers.add_parser(
        "exact",
        help="exact Pareto front, supported points or a MILP optimum",
        description="Write a front file {instance, objectives, exact, method, seconds, solutions} "
        "sorted by the first objective. front: exact unless the budget is reached, by the search "
        "--search names (default auto: for 2 objectives BOBA* on graphs of 5 M search edges or more, "
        "else BOA*; NAMOA*dr for 3). approx (with "
        "--eps E, default 0.01): a (1+E)-approximate front: every Pareto-optimal point is "
        "(1+E)-dominated by a point of the file; the file says "
        '"exact": false, "eps": E (NAMOA*dr over apex-path pairs as in A*pex; every point a '
        "feasible path, not necessarily Pareto-optimal). Cut "
        "off by the budget, front and approx write the points found and stats.open_bound (no "
        "Pareto-optimal point is missing below its first coordinate, nor, for boba*, below its "
        "second). supported: weighted-sum "
        "optima only (every point Pareto-optimal, the front incomplete). milp: the paper's model in "
        "HiGHS, tiny "
        "instances only, one weighted-sum optimum.",
    )
    cmd.add_argument("--instance", required=True, help="instance .mat file")
    cmd.add_argument(
        "--objectives",
        default="length,risk",
        help=f"comma-separated, from {','.join(OBJECTIVES)} (default length,risk)",
    )
    cmd.add_argument("--method", default="front", choices=METHODS)
    cmd.add_argument(
        "--search",
        default="auto",
        choices=SEARCHES,
        help="front: the exact search. boba*: bidirectional BOA* (a forward search in the order "
        "(f1, f2) and a backward one in (f2, f1) bounding each other, on two threads; 2 objectives); "
        "boa*: BOA* from the start (2 objectives); namoa*dr: NAMOA*dr (3 objectives); "
        "auto (default): for 2 objectives boba* from 5 M search edges on (about 70x70 cells), "
        "else boa*; namoa*dr for 3",
    )
    cmd.add_argument(
        "--eps", type=float, help=f"approx: the approximation factor is 1 + eps (default {DEFAULT_EPS}; 0.01 = 1 %%)"
    )
    cmd.add_argument("--weights", help="milp: one weight per objective, comma-separated (default all 1)")
    cmd.add_argument(
        "--n-weights", type=int, default=50, help=f"supported: number of weight vectors (1 to {MAX_WEIGHTS})"
    )
    cmd.add_argument(
        "--no-timing", action="store_true", help="write the times as null, so that the file depends only on the inputs"
    )
    cmd.add_argument("--time-limit", type=float, help="seconds; past it the front is marked exact: false")
    cmd.add_argument("--max-labels", type=int, help="front, approx: label budget; past it exact: false")
    cmd.add_argument("--out", required=True, help="front JSON file to write")
    cmd.add_argument("--quiet", action="store_true", help="no progress display")
    cmd.set_defaults(run=run_exact)


def _weights(text, objectives) -> np.ndarray:
    weights = np.zeros(3)
    if text is None:
        values = [1.0] * len(objectives)
    else:
        try:
            values = [float(v) for v in text.split(",")]
        except ValueError:
            raise InputError(f"--weights must be numbers separated by commas, got {text!r}") from None
    if len(values) != len(objectives):
        raise InputError(f"--weights needs {len(objectives)} numbers (one per objective), got {len(values)}")
    if any(v < 0 or not np.isfinite(v) for v in values) or not any(v > 0 for v in values):
        raise InputError("--weights must be non-negative and not all zero")
    weights[[OBJECTIVES.index(o) for o in objectives]] = values
    return weights


def run_exact(args):
    from flyover.solvers.exact.pareto import pareto_front, parse_objectives

    objectives = parse_objectives(args.objectives, least=1 if args.method == "milp" else 2)
    if args.time_limit is not None and not (np.isfinite(args.time_limit) and args.time_limit > 0):
        raise InputError(f"--time-limit must be a finite positive number of seconds, got {args.time_limit}")
    if args.weights is not None and args.method != "milp":
        raise InputError(f"--weights applies to --method milp only, not --method {args.method}")
    if args.search != "auto" and args.method != "front":
        raise InputError(f"--search applies to --method front only, not --method {args.method}")
    if args.eps is not None and args.method != "approx":
        raise InputError(f"--eps applies to --method approx only, not --method {args.method}")
    eps = DEFAULT_EPS if args.eps is None else args.eps
    if args.method == "approx" and not (np.isfinite(eps) and eps > 0):
        raise InputError(f"--eps must be a finite positive number, got {args.eps}")
    if args.max_labels is not None and args.max_labels <= 0:
        raise InputError("--max-labels must be positive")
    if not 1 <= args.n_weights <= MAX_WEIGHTS:
        raise InputError(f"--n-weights must be between 1 and {MAX_WEIGHTS}, not {args.n_weights}")
    weights = _weights(args.weights, objectives) if args.method == "milp" else None
    instance = load(args.instance)
    progress = not args.quiet
    if args.method in ("front", "approx"):
        front = pareto_front(
            instance,
            objectives,
            time_limit=args.time_limit,
            max_labels=args.max_labels,
            progress=progress,
            eps=eps if args.method == "approx" else 0.0,
            method=args.search,
        )
    elif args.method == "supported":
        from flyover.solvers.exact.supported import supported_front

        front = supported_front(instance, objectives, args.n_weights, progress=progress)
    else:
        front = _milp_front(instance, objectives, weights, args.time_limit)
    write_json(args.out, _without_timing(front.to_json(instance)) if args.no_timing else front.to_json(instance))
    state = "exact" if front.exact else (f"(1+{front.eps:g})-approximate" if front.eps else "NOT exact")
    bound = front.stats.get("open_bound")
    if bound and bound["open_labels"]:
        state += f"; nothing missing below {objectives[0]} = {bound['least_f'][0]:.6g}"
        if front.method == "boba*":
            state += f" or below {objectives[1]} = {bound['least_f'][1]:.6g}"
    print(
        f"{instance.name}: {len(front.solutions)} points ({front.method}, {state}) in {front.seconds:.2f} s "
        f"-> {args.out}",
        file=sys.stderr,
    )
    return 0


def _without_timing(obj: Mapping[str, Any]) -> dict:
    """The front file with every time (``seconds``, ``stats.*_seconds``) as null."""
    stats = {k: None if k.endswith("seconds") else v for k, v in obj.get("stats", {}).items()}
    return dict(obj, seconds=None, **({"stats": stats} if "stats" in obj else {}))


def _milp_front(instance, objectives, weights, time_limit) -> Front:
    from flyover.solvers.exact.milp import solve_milp

    began = time.perf_counter()
    try:
        result = solve_milp(instance, weights, time_limit=time_limit or 60.0)
    except InputError as error:
        raise error.at(instance.name) from None
    solutions = [result.solution] if result.solution is not None else []
    size = result.size
    note = f"weighted-sum optimum of the paper's MILP, weights {weights.tolist()} (length, energy, risk)"
    # One weighted-sum optimum is never the whole front: the file says whether it is optimal.
    return Front(
        instance.name,
        objectives,
        False,
        "milp",
        time.perf_counter() - began,
        solutions,
        note,
        {
            "status": result.status,
            "optimal": result.solution is not None,
            "variables": size.variables,
            "binaries": size.binaries,
            "constraints": size.constraints,
        },
    )
