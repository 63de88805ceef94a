"""CPU seconds of one run with each operator set, the instance's box known (as the study passes
it), so a run pays what a study process pays: the state graph (built on first use by the flyover
operators, and counted) and the run itself.

    python benchmarks/bench_operator_cpu.py [--instances TestCase1_1 gen250] [--seeds 1]
        [--evaluations 20000] [--algorithm nsga2] [--operators paper flyover] [--set segment=6 ...]
        [--profile FILE.prof] [--parts]

``genN`` is ``generate(N, 1, 0)`` (``flyover instances generate --size N --version 1 --source
dataset``); any other name is a public test case. Every run is a fresh process state for the
instance (the graph cache and the box are cleared and the box remembered again), and the ratio
column is flyover CPU over the paper run's CPU of the same seed. A short untimed run of each set
comes first (numba's kernels loaded or compiled). ``--parts`` adds the CPU seconds each flyover
operator function took in the run (process time around each call; nested calls are also in their
callers' totals)."""

from __future__ import annotations

import argparse
import cProfile
import dataclasses
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_operators import parse_changes  # noqa: E402

PUBLIC = Path(__file__).resolve().parents[1].parent / "shared" / "instances" / "public"


def load_instance(name: str):
    if name.startswith("gen"):
        from flyover.instances.generator import generate

        return generate(int(name[3:]), 1, 0)
    from flyover.instances.matfile import load

    return load(str(PUBLIC / f"{name}.mat"))


def fresh_copy(instance):
    """A new instance object equal to ``instance`` with nothing cached."""
    import copy

    return copy.deepcopy(instance)


PARTS = {
    "graph (state graph build)": ("flyover.solvers.emo.search_graph", "build"),
    "to_goal (bound sweep)": ("flyover.solvers.emo.search_operators", "Domain.to_goal"),
    "seeds (weighted_optimum)": ("flyover.solvers.emo.search_operators", "weighted_optimum"),
    "guided walks": ("flyover.solvers.emo.search_operators", "guided_chromosome"),
    "reroute": ("flyover.solvers.emo.search_operators", "reroute"),
    "altitude (level_profile)": ("flyover.solvers.emo.search_operators", "level_profile"),
    "relink": ("flyover.solvers.emo.search_operators", "relink_pair"),
}


def timed_parts() -> dict:
    """Wrap the functions of PARTS with process-time counters; returns the totals (by name)."""
    import importlib

    totals = dict.fromkeys(PARTS, 0.0)

    def wrap(label, function):
        def timed(*args, **kwargs):
            start = time.process_time()
            try:
                return function(*args, **kwargs)
            finally:
                totals[label] += time.process_time() - start

        return timed

    for label, (module_name, attribute) in PARTS.items():
        module = importlib.import_module(module_name)
        if "." in attribute:  # a cached property of a class
            owner, name = attribute.split(".")
            cls = getattr(module, owner)
            prop = cls.__dict__[name]
            prop.func = wrap(label, prop.func)
        else:
            setattr(module, attribute, wrap(label, getattr(module, attribute)))
    return totals


def warm_up(algorithm: str) -> None:
    """One short run of each set on a small generated grid, so that no timed run includes numba's
    loading (or, after an edit, compiling) of the kernels."""
    from flyover.instances.generator import generate
    from flyover.solvers.emo.run import default_config, solve

    instance = generate(20, 1, 0)
    for operators in ("paper", "flyover"):
        solve(instance, default_config(algorithm, operators=operators).validate(), 400, 0)


def main():
    from flyover.solvers.emo.run import default_config, solve
    from flyover.solvers.indicators import payoff_box

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--instances", nargs="*", default=["TestCase1_1", "gen250"])
    parser.add_argument("--seeds", type=int, default=1)
    parser.add_argument("--evaluations", type=int, default=20000)
    parser.add_argument("--algorithm", default="nsga2")
    parser.add_argument("--operators", nargs="*", default=["paper", "flyover"])
    parser.add_argument("--set", nargs="*", default=[], metavar="FIELD=VALUE")
    parser.add_argument("--profile", help="cProfile the flyover runs into this file")
    parser.add_argument("--parts", action="store_true", help="CPU seconds per flyover operator function")
    args = parser.parse_args()
    changes = dict(parse_changes(args.set))
    warm_up(args.algorithm)
    totals = timed_parts() if args.parts else None
    print(f"load {open('/proc/loadavg').read().split()[:3]}", flush=True)
    for name in args.instances:
        instance = load_instance(name)
        box = payoff_box(instance)  # computed once, not counted (the study passes it)
        cpu = {}
        for seed in range(args.seeds):
            for operators in args.operators:
                config = default_config(args.algorithm, operators=operators)
                if operators != "paper":
                    config = dataclasses.replace(config, **changes)
                config = config.validate()
                clone = fresh_copy(instance)
                if totals is not None:
                    totals.update(dict.fromkeys(totals, 0.0))
                profiler = cProfile.Profile() if args.profile and operators != "paper" else None
                wall, start = time.perf_counter(), time.process_time()
                if profiler:
                    profiler.enable()
                result = solve(clone, config, args.evaluations, seed, payoff=box)
                if profiler:
                    profiler.disable()
                    profiler.dump_stats(args.profile)
                seconds = time.process_time() - start
                cpu.setdefault(operators, []).append(seconds)
                ratio = seconds / cpu["paper"][-1] if "paper" in cpu and operators != "paper" else float("nan")
                print(
                    f"{name} seed {seed} {operators}: {seconds:.2f} s CPU ({time.perf_counter() - wall:.2f} s wall, "
                    f"run {result.cpu_seconds:.2f} s), x{ratio:.2f}, {len(result.F)} points",
                    flush=True,
                )
                if totals is not None and operators != "paper":
                    print("  " + ", ".join(f"{k} {v:.2f} s" for k, v in totals.items()), flush=True)
    print(f"load {open('/proc/loadavg').read().split()[:3]}", flush=True)


if __name__ == "__main__":
    main()
