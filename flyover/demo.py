"""``flyover demo``: a first thing to run. Generates (or loads) a small instance, draws random
feasible paths by the paper's initialisation, evaluates and validates them, compares them with
the exact single-objective optima, and draws the best of them on the obstacle map."""

from __future__ import annotations

import json
from pathlib import Path as FilePath

import numpy as np

from flyover.io import atomic_path, write_json
from instances import load
from instances.generator import generate
from instances.show import save_figure
from solvers.emo.chromosome import MoveTable
from solvers.emo.operators import random_chromosome
from solvers.exact.dijkstra import single_objective_optima
from solvers.objectives import OBJECTIVES, Objectives, violations
from solvers.paths import Path


def register(subparsers):
    cmd = subparsers.add_parser("demo", help="a first run: random feasible paths on a small instance, drawn",
                                description=__doc__)
    cmd.add_argument("--instance", help="a .mat test case (default: a generated 50x50 instance)")
    cmd.add_argument("--paths", type=int, default=5, help="random paths to draw (default 5)")
    cmd.add_argument("--seed", type=int, default=0)
    cmd.add_argument("--out-dir", default="runs/demo", help="where the figure and paths go")
    cmd.set_defaults(run=run_demo)


def _row(label: str, values) -> str:
    return f"{label:<24}" + "".join(f"{v:>14.2f}" for v in values)


def run_demo(args):
    instance = load(args.instance) if args.instance else generate(50, version=1, seed=args.seed)
    rng = np.random.default_rng(args.seed)
    table = MoveTable.build(instance)
    walks = [random_chromosome(table, rng) for _ in range(max(1, args.paths))]
    paths = [Path(w.cells, w.levels) for w in walks]
    objectives = Objectives(instance)
    values = objectives.evaluate(paths)
    optima = single_objective_optima(instance)

    rows, cols = instance.shape
    print(f"instance {instance.name}: {rows}x{cols} cells, {instance.n_levels} levels, "
          f"start {_one_based(instance.start)}, goal {_one_based(instance.goal)}")
    print(f"{'':<24}" + "".join(f"{name:>14}" for name in OBJECTIVES))
    for i, (path, value) in enumerate(zip(paths, values)):
        status = "feasible" if not violations(instance, path) else "INFEASIBLE"
        print(_row(f"random walk {i + 1} ({status})", value))
    for name, optimum in zip(OBJECTIVES, optima):
        print(_row(f"exact least {name}", optimum.objectives))

    out = FilePath(args.out_dir)
    best = int(np.argmin(values[:, 0]))
    with atomic_path(out / "demo.png") as tmp:
        save_figure(instance, tmp, path=[paths[best], optima[0].path])
    write_json(out / "demo-paths.json",
               {"instance": instance.name, "solutions": [p.to_json(instance) | dict(zip(OBJECTIVES, map(float, v)))
                                                         for p, v in zip(paths, values)]})
    print(f"drew random walk {best + 1} and the shortest path on {out / 'demo.png'}; "
          f"paths in {out / 'demo-paths.json'} (check them: flyover evaluate --instance ... --path ...)")
    return 0


def _one_based(rc) -> str:
    return json.dumps([rc[0] + 1, rc[1] + 1])
