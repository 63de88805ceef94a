"""The CPU of one EMO run, per algorithm, operator set and grid size, and where it goes.

    OMP_NUM_THREADS=1 python benchmarks/bench_run_cost.py [--sizes 50 100 150 200 250]
        [--algorithms nsga2 nsga3 spea2] [--operators paper flyover] [--evaluations 20000]
        [--seed 5] [--repeats 2] [--split] [--json]

Each run is what ``flyover solve`` runs (default parameters, the three objectives, the payoff box
known as the study gives it), on the dataset's instance of that size (version 1: the published
TestCase1_1 and TestCase2_1, the reconstructed T3-T5), after one short warm-up run per process.
One row per run: the process CPU seconds of the run alone (``RunResult.cpu_seconds``), the least
of ``--repeats`` runs of the same seed (a run's own CPU varies with what else the machine runs). With
``--split``, the run again under cProfile and its CPU by part (cumulative seconds of each part's
entry points, scaled to the unprofiled run's CPU; the parts nest in pymoo's loop, so they need
not add up to the whole): initialisation (sampling and its evaluation), mating (selection,
crossover and mutation: pymoo's mating calls the mutation), mutation alone, evaluation (the
objectives of the offspring), survival, recording (the history, checkpoints and HV per generation).
"""

from __future__ import annotations

import argparse
import cProfile
import json
import os
import pstats
import sys

from flyover.instances import dataset
from flyover.solvers.emo.run import default_config, solve
from flyover.solvers.exact.dijkstra import reference_box
from flyover.solvers.indicators import Box

# (part, the functions whose cumulative time it is: (file suffix, function name))
PARTS = {
    "initialisation": [("pymoo/core/initialization.py", "do")],
    "mating": [("pymoo/core/mating.py", "_do")],
    "mutation": [("solvers/emo/operators.py", "_do")],  # OffspringMutation._do (both sets)
    "evaluation": [("solvers/emo/problem.py", "_evaluate")],
    "survival": [("pymoo/core/survival.py", "do")],
    "recording": [("solvers/emo/run.py", "record")],
}


def instance_of(size: int):
    if size in dataset.PUBLISHED_SIZES:
        return dataset.rebuild(dataset.test_case_name(size, 1))
    return dataset.reconstructed(size, 1)


def split(profile: cProfile.Profile, cpu: float) -> dict[str, float]:
    stats = pstats.Stats(profile).stats  # (file, line, name) -> (cc, nc, tottime, cumtime, callers)
    total = max(sum(row[2] for row in stats.values()), 1e-12)
    out = {}
    for part, entries in PARTS.items():
        seconds = 0.0
        for (file, _, name), row in stats.items():
            if name in {n for suffix, n in entries if file.endswith(suffix)}:
                seconds = max(seconds, row[3])  # the outermost call: nested calls are inside it
        out[part] = round(seconds / total * cpu, 2)
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[50, 100, 150, 200, 250])
    parser.add_argument("--algorithms", nargs="+", default=["nsga2", "nsga3", "spea2"])
    parser.add_argument("--operators", nargs="+", default=["paper", "flyover"])
    parser.add_argument("--evaluations", type=int, default=20_000)
    parser.add_argument("--seed", type=int, default=5)
    parser.add_argument("--repeats", type=int, default=2, help="runs of the same seed; the least CPU counts")
    parser.add_argument("--split", action="store_true", help="also the CPU by part (a profiled run)")
    parser.add_argument("--json", action="store_true", help="one JSON object a line")
    args = parser.parse_args(argv)
    for size in args.sizes:
        instance = instance_of(size)
        payoff = Box(*reference_box(instance))
        for operators in args.operators:
            for algorithm in args.algorithms:
                config = default_config(algorithm, operators=operators)
                solve(instance, config, 600, 1, payoff=payoff)  # the kernels compiled, the tables built
                runs = [
                    solve(instance, config, args.evaluations, args.seed, payoff=payoff) for _ in range(args.repeats)
                ]
                run = min(runs, key=lambda r: r.cpu_seconds)
                row = {
                    "size": size,
                    "instance": instance.name,
                    "algorithm": algorithm,
                    "operators": operators,
                    "evaluations": run.evaluations,
                    "cpu_s": round(run.cpu_seconds, 2),
                    "load": round(os.getloadavg()[0], 2),
                }
                if args.split:
                    profile = cProfile.Profile()
                    profile.enable()
                    solve(instance, config, args.evaluations, args.seed, payoff=payoff)
                    profile.disable()
                    row["split"] = split(profile, run.cpu_seconds)
                if args.json:
                    print(json.dumps(row), flush=True)
                else:
                    parts = "".join(f"  {k} {v:5.2f}" for k, v in row.get("split", {}).items())
                    head = f"{size:4d} {algorithm:6s} {operators:8s} {row['cpu_s']:6.2f} s CPU"
                    print(f"{head}{parts}  (load {row['load']})", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
