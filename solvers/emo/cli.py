"""``flyover solve``: one evolutionary run, written as a front file with its history.

Only the algorithm table is imported at the top: numpy, pymoo and the solvers load when a run
starts, so that ``flyover solve --help`` answers at once.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from flyover.core.errors import InputError
from flyover.solvers.emo.components import CROSSOVERS, FLYOVER, INITS, MUTATIONS, OPERATOR_SETS, PAPER, SETS
from flyover.solvers.emo.components import PARAMETERS as COMPONENT_PARAMETERS
from flyover.solvers.emo.table import ALGORITHMS, MODES, algorithm, check_mode, spelled_out

if TYPE_CHECKING:
    import numpy as np

    from flyover.instances.model import Instance


def register(subparsers):
    cmd = subparsers.add_parser(
        "solve",
        help=f"run {spelled_out()} with the paper's or flyover's operators, or chosen components",
        description="Run one evolutionary algorithm (pop, CR, MP, mu) with an operator set (the "
        "paper's operators, or flyover's initialisation, mutation and crossover components, "
        "each of which can be chosen and parameterised) for a budget of function evaluations "
        "and write the non-dominated paths with the run's history, checkpoints and counters as JSON.",
    )
    cmd.add_argument("--instance", required=True, help="instance .mat file")
    cmd.add_argument("--algorithm", required=True, help="|".join(ALGORITHMS))
    cmd.add_argument("--evaluations", required=True, type=int, help="budget in function evaluations")
    cmd.add_argument("--seed", required=True, type=int)
    cmd.add_argument("--pop", type=int, help="population size (default per algorithm, SPEC §6)")
    cmd.add_argument("--cr", type=float, help="crossover probability CR")
    cmd.add_argument("--mp", type=float, help="probability that an offspring is mutated, MP")
    cmd.add_argument("--mu", type=float, help="probability that a level gene is redrawn (default 1/path length)")
    cmd.add_argument("--mode", default="three", help="|".join(MODES) + " (default three)")
    cmd.add_argument(
        "--operators",
        default=PAPER,
        help=f"{'|'.join(OPERATOR_SETS)}: the paper's operators (default) or flyover's "
        f"({SETS[FLYOVER]['init']}, {SETS[FLYOVER]['mutation']}, {SETS[FLYOVER]['crossover']})",
    )
    cmd.add_argument("--init", help="|".join(INITS) + " (default: the operator set's)")
    cmd.add_argument("--mutation", help="|".join(MUTATIONS) + " (default: the operator set's)")
    cmd.add_argument("--crossover", help="|".join(CROSSOVERS) + " (default: the operator set's)")
    for name, (default, (slot, owners), kind, _) in COMPONENT_PARAMETERS.items():
        cmd.add_argument(
            f"--{name.replace('_', '-')}",
            type=kind,
            dest=name,
            help=f"with {slot} {'|'.join(owners)} (default {default})",
        )
    cmd.add_argument(
        "--reference",
        help="front JSON of the same instance with length, energy and risk (exact or not): IGD+ in "
        "the history; only an exact front also gives the box's nadir (else the payoff nadir)",
    )
    cmd.add_argument(
        "--no-timing",
        action="store_true",
        help='write "seconds": null so that the file depends only on the inputs and the seed',
    )
    cmd.add_argument("--quiet", action="store_true", help="no progress bar")
    cmd.add_argument("--out", required=True, help="output front JSON")
    cmd.set_defaults(run=run_solve)


def _config(args):
    algorithm(args.algorithm)
    check_mode(args.mode)
    if not 0 <= args.seed < 2**32:
        raise InputError(f"--seed must be between 0 and 2**32 - 1, got {args.seed}")
    from flyover.solvers.emo.run import default_config

    config = default_config(args.algorithm, args.mode)
    changes = {
        name: value
        for name, value in (("pop_size", args.pop), ("cr", args.cr), ("mp", args.mp), ("mu", args.mu))
        if value is not None
    }
    changes.update(
        {name: getattr(args, name) for name in ("operators", "init", "mutation", "crossover", *COMPONENT_PARAMETERS)}
    )
    fields: dict[str, Any] = {**config.to_json(), **changes}
    return type(config)(**fields).validate()


def read_reference(file, instance: Instance) -> tuple[np.ndarray, bool]:
    """The (length, energy, risk) rows of a front file of ``instance`` and whether the file says it
    is exact. Any front file of the three objectives is accepted (an earlier run's front too)."""
    from flyover.solvers.exact.front import read_front
    from flyover.solvers.objectives import OBJECTIVES

    front = read_front(file, instance.name)
    if sorted(front.objectives) != sorted(OBJECTIVES):
        raise InputError(f"is a front of {list(front.objectives)}, not of {', '.join(OBJECTIVES)}", str(file))
    if len(front.points) == 0:
        raise InputError("the reference front has no solutions", str(file))
    return front.points, front.exact


def check_reference_ideal(file, points: np.ndarray, ideal: np.ndarray) -> None:
    """Refuse a reference front with a point better than the instance's ideal point (the exact
    single-objective optima) by more than FRONT_RTOL in some objective: no path reaches it."""
    import numpy as np

    from flyover.solvers.exact.front import FRONT_RTOL
    from flyover.solvers.objectives import OBJECTIVES

    ideal = np.asarray(ideal, dtype=float)
    below = points < ideal - FRONT_RTOL * np.maximum(np.abs(ideal), 1e-300)
    if below.any():
        i, j = np.argwhere(below)[0]
        raise InputError(
            f"solution {i} has {OBJECTIVES[j]} {float(points[i, j])!r}, below the least "
            f"{OBJECTIVES[j]} of any path of the instance ({ideal[j]!r})",
            str(file),
        )


def run_solve(args):
    from flyover.core.io import write_json
    from flyover.instances import load
    from flyover.solvers.emo.run import check_budget, solve
    from flyover.solvers.indicators import box_for, payoff_box

    config = _config(args)
    check_budget(args.evaluations, config)
    instance = load(args.instance)
    reference_front, exact = read_reference(args.reference, instance) if args.reference else (None, False)
    payoff = payoff_box(instance)
    box = box_for(instance, reference_front if exact else None, payoff=payoff)  # a non-exact front's nadir is no ruler
    if reference_front is not None:
        check_reference_ideal(args.reference, reference_front, box.ideal)
    result = solve(
        instance,
        config,
        args.evaluations,
        args.seed,
        exact_box=box,
        reference_front=reference_front,
        progress=not args.quiet,
        payoff=payoff,
    )
    record = {"file": str(args.reference), "exact": exact} if args.reference else None
    write_json(args.out, dict(result.to_json(instance, timing=not args.no_timing), reference=record))
