"""Speed of one evolutionary run, split into operators, evaluation and survival.

    python benchmarks/bench_emo.py [--evaluations 20000] [--seed 1] [--algorithm nsga2]
                                   [--instance FILE.mat ...] [--generated 250] [--no-elementwise]

For each instance (default: TestCase1_1 if available, and a generated 250 x 250 instance): the exact
box is computed first (timed apart), then one run with the batch evaluator is timed with every part
instrumented, then the same run through pymoo's element-wise evaluation (one individual per call)
for the ratio. Wall-clock and CPU seconds are printed; on a shared machine trust CPU seconds.
"""

from __future__ import annotations

import argparse
import time
from collections import defaultdict
from contextlib import contextmanager
from pathlib import Path

from pymoo.core.problem import Problem
from pymoo.core.selection import Selection
from pymoo.core.survival import Survival

import flyover.solvers.emo.run as run_module
from flyover.instances import load
from flyover.instances.generator import generate
from flyover.solvers.emo.operators import ChromosomeDuplicates, OffspringMutation, PairCrossover, RandomWalkSampling
from flyover.solvers.emo.run import default_config, solve
from flyover.solvers.indicators import box_for

PUBLIC = Path(__file__).resolve().parents[1].parent / "shared" / "instances" / "public"

# (label, owner class, method) of every part timed
PARTS = [
    ("sampling", RandomWalkSampling, "_do"),
    ("selection", Selection, "do"),
    ("crossover", PairCrossover, "_do"),  # the mating loop of ShiftCrossover (and RelinkCrossover)
    ("mutation", OffspringMutation, "_do"),  # the loop of LevelMutation (and SearchMutation)
    ("duplicates", ChromosomeDuplicates, "_do"),
    ("evaluation", Problem, "evaluate"),
    ("survival", Survival, "do"),
]


@contextmanager
def instrumented(totals):
    """Add wall and CPU seconds of each part to ``totals[label]`` while the block runs."""
    saved = []

    def wrap(label, function):
        def timed(*args, **kwargs):
            wall, cpu = time.perf_counter(), time.process_time()
            try:
                return function(*args, **kwargs)
            finally:
                totals[label][0] += time.perf_counter() - wall
                totals[label][1] += time.process_time() - cpu

        return timed

    for label, owner, name in PARTS:
        saved.append((owner, name, owner.__dict__[name]))
        setattr(owner, name, wrap(label, owner.__dict__[name]))
    saved.append((run_module, "nondominated_front", run_module.nondominated_front))
    run_module.nondominated_front = wrap("history (front, HV)", run_module.nondominated_front)
    saved.append((run_module, "hypervolume", run_module.hypervolume))
    run_module.hypervolume = wrap("history (front, HV)", run_module.hypervolume)
    try:
        yield
    finally:
        for owner, name, original in saved:
            setattr(owner, name, original)


def timed_run(instance, config, evaluations, seed, box, elementwise=False):
    wall, cpu = time.perf_counter(), time.process_time()
    result = solve(instance, config, evaluations, seed, exact_box=box, elementwise=elementwise)
    return result, time.perf_counter() - wall, time.process_time() - cpu


def bench(instance, args):
    config = default_config(args.algorithm)
    wall = time.perf_counter()
    box = box_for(instance)
    box_seconds = time.perf_counter() - wall
    print(f"\n## {instance.name} ({instance.shape[0]} x {instance.shape[1]}, {instance.n_levels} levels)")
    print(f"exact box (3 lexicographic Dijkstra optima, not part of the run): {box_seconds:.1f} s")
    solve(instance, config, config.pop_size * 2, args.seed, exact_box=box)  # warm-up: numba kernels, imports
    totals = defaultdict(lambda: [0.0, 0.0])
    with instrumented(totals):
        result, wall, cpu = timed_run(instance, config, args.evaluations, args.seed, box)
    generations = result.counters.generations
    steps = sum(len(p) - 1 for p in result.paths) / max(1, len(result.paths))
    print(
        f"{args.algorithm}, {args.evaluations} evaluations, seed {args.seed}: {wall:.2f} s wall, {cpu:.2f} s CPU "
        f"(instrumented), {generations} generations, final front {len(result.paths)} paths of ~{steps:.0f} steps"
    )
    print("part                     wall s   CPU s   ms/generation (CPU)")
    for label in [p[0] for p in PARTS] + ["history (front, HV)"]:
        w, c = totals[label]
        print(f"{label:24s} {w:7.2f} {c:7.2f}   {1000 * c / max(1, generations):8.2f}")
    mating = sum(totals[k][1] for k in ("selection", "crossover", "mutation", "duplicates"))
    print(f"{'operators (sel+x+mut+dup)':24s} {'':7s} {mating:7.2f}   {1000 * mating / max(1, generations):8.2f}")
    other = cpu - mating - sum(totals[k][1] for k in ("sampling", "evaluation", "survival", "history (front, HV)"))
    print(f"{'pymoo bookkeeping, rest':24s} {'':7s} {other:7.2f}   {1000 * other / max(1, generations):8.2f}")
    _, wall_plain, cpu_plain = timed_run(instance, config, args.evaluations, args.seed, box)
    print(f"uninstrumented: {wall_plain:.2f} s wall, {cpu_plain:.2f} s CPU")
    if not args.no_elementwise:
        totals_e = defaultdict(lambda: [0.0, 0.0])
        with instrumented(totals_e):
            same, wall_e, cpu_e = timed_run(instance, config, args.evaluations, args.seed, box, elementwise=True)
        assert same.to_json(instance, timing=False) == result.to_json(instance, timing=False)
        eval_batch, eval_elem = totals["evaluation"][1], totals_e["evaluation"][1]
        print(
            f"element-wise evaluation (pymoo, one individual per call): run {wall_e:.2f} s wall, {cpu_e:.2f} s CPU; "
            f"evaluation {eval_elem:.2f} s CPU vs {eval_batch:.2f} s batched: "
            f"x{eval_elem / max(eval_batch, 1e-9):.1f} "
            f"(whole run x{cpu_e / max(cpu, 1e-9):.2f}); same front: yes"
        )


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--evaluations", type=int, default=20000)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--algorithm", default="nsga2")
    parser.add_argument("--instance", nargs="*", help=".mat files (default: TestCase1_1 if present)")
    parser.add_argument("--generated", type=int, nargs="*", default=[250], help="generated n x n sizes")
    parser.add_argument("--no-elementwise", action="store_true")
    args = parser.parse_args()
    files = args.instance if args.instance is not None else [p for p in [PUBLIC / "TestCase1_1.mat"] if p.exists()]
    instances = [load(f) for f in files] + [generate(n, 1, 0) for n in args.generated]
    for instance in instances:
        bench(instance, args)


if __name__ == "__main__":
    main()
