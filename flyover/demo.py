"""``flyover demo``: a first thing to run. Generates (or loads) a small instance, draws random
feasible paths by the paper's initialisation, evaluates and validates them, compares them with
the exact single-objective optima, and draws the best of them on the obstacle map."""

from __future__ import annotations

import json
from pathlib import Path

from flyover.core.errors import InputError
from flyover.core.io import atomic_path, check_output, write_json

DESCRIPTION = (
    "A first thing to run. Generates (or loads) a small instance, draws random feasible paths by "
    "the paper's initialisation, evaluates and validates them, compares them with the exact "
    "single-objective optima, and draws the best of them on the obstacle map."
)


def register(subparsers):
    cmd = subparsers.add_parser(
        "demo", help="a first run: random feasible paths on a small instance, drawn", description=DESCRIPTION
    )
    cmd.add_argument("--instance", help="a .mat test case (default: a generated 50x50 instance)")
    cmd.add_argument("--paths", type=int, default=5, help="random paths to draw (default 5)")
    cmd.add_argument("--seed", type=int, default=0)
    cmd.add_argument("--out-dir", default="runs/demo", help="where the figure and paths go")
    cmd.set_defaults(run=run_demo)


def _row(label: str, values) -> str:
    return f"{label:<24}" + "".join(f"{v:>14.2f}" for v in values)


# A first run draws a handful; ten thousand paths already take a minute and a crowded figure.
MAX_PATHS = 10_000


def run_demo(args):
    # here, not at the top: `flyover demo --help` answers without numpy, numba and matplotlib
    import numpy as np

    from flyover.instances import load, save
    from flyover.instances.generator import generate
    from flyover.instances.paths import FlightPath
    from flyover.instances.show import save_figure
    from flyover.solvers.emo.chromosome import MoveTable
    from flyover.solvers.emo.operators import random_chromosome
    from flyover.solvers.exact.dijkstra import single_objective_optima
    from flyover.solvers.objectives import OBJECTIVES, Objectives, violations

    if not 1 <= args.paths <= MAX_PATHS:
        raise InputError(f"--paths must be between 1 and {MAX_PATHS}, got {args.paths}")
    if not 0 <= args.seed < 2**32:
        raise InputError(f"--seed must be between 0 and 2**32 - 1, got {args.seed}")
    out = Path(args.out_dir)
    figure_file, paths_file = check_output(out / "demo.png"), check_output(out / "demo-paths.json")
    if args.instance:
        instance_file = Path(args.instance)
        instance = load(instance_file)
    else:
        instance = generate(50, version=1, seed=args.seed)
        instance_file = save(instance, check_output(out / "demo.mat"))
    rng = np.random.default_rng(args.seed)
    table = MoveTable.build(instance)
    walks = [random_chromosome(table, rng) for _ in range(args.paths)]
    paths = [FlightPath(w.cells, w.levels) for w in walks]
    objectives = Objectives(instance)
    values = objectives.evaluate(paths)
    optima = single_objective_optima(instance)

    rows, cols = instance.shape
    print(
        f"instance {instance.name}: {rows}x{cols} cells, {instance.n_levels} levels, "
        f"start {_one_based(instance.start)}, goal {_one_based(instance.goal)}"
    )
    print(f"{'':<24}" + "".join(f"{name:>14}" for name in OBJECTIVES))
    for i, (path, value) in enumerate(zip(paths, values)):
        status = "feasible" if not violations(instance, path) else "INFEASIBLE"
        print(_row(f"random walk {i + 1} ({status})", value))
    for name, optimum in zip(OBJECTIVES, optima):
        print(_row(f"exact least {name}", optimum.objectives))

    best = int(np.argmin(values[:, 0]))
    with atomic_path(figure_file) as tmp:
        save_figure(instance, tmp, path=[paths[best], optima[0].path])
    write_json(
        paths_file,
        {
            "instance": instance.name,
            "solutions": [p.to_json(instance) | dict(zip(OBJECTIVES, map(float, v))) for p, v in zip(paths, values)],
        },
    )
    print(f"drew random walk {best + 1} (black) and the shortest path on {figure_file}")
    print(f"check the walks yourself: flyover evaluate --instance {instance_file} --path {paths_file}")
    return 0


def _one_based(rc) -> str:
    return json.dumps([rc[0] + 1, rc[1] + 1])
