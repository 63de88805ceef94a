"""What one process of the study pays on one instance: the exact box (graph and three exact
single-objective optima, SPEC §7) and then the target runs, for the evaluation stage (an
evaluation run) and the tuning stage (a trial's target run, IGD+ against the fixed supported
points), each at the paper profile's 20,000 evaluations by default.

    python benchmarks/bench_study_run.py [--size 250] [--evaluations 20000] [--algorithm nsga2]
                                         [--profile FILE.prof]

Each figure is wall time and CPU time of this one process (``time.process_time``). With
``--profile`` the whole is run under cProfile and the statistics are written to FILE.prof
(``python -m pstats FILE.prof``). The study passes the reference stage's box to every run, so
since then a process pays only the runs ("box known" below).
"""

from __future__ import annotations

import argparse
import cProfile
import tempfile
import time
from pathlib import Path


def timed(label: str, work):
    wall, cpu = time.perf_counter(), time.process_time()
    value = work()
    print(f"{label:<44} {time.perf_counter() - wall:8.2f} s wall {time.process_time() - cpu:8.2f} s CPU", flush=True)
    return value


def main(size: int, evaluations: int, algorithm: str) -> None:
    from flyover.instances.generator import generate
    from flyover.instances.matfile import save
    from flyover.solvers.emo.run import default_config
    from flyover.solvers.exact.dijkstra import reference_box
    from flyover.tuning.reference import supported_points, write_points
    from flyover.tuning.runner import evaluate, instance_setup, target

    folder = Path(tempfile.mkdtemp(prefix="flyover-bench-"))
    instance = generate(size, 1, 2021)
    file = str(save(instance, folder / f"{instance.name}.mat"))
    config = default_config(algorithm).to_json()
    ideal, payoff_nadir = timed(f"box of {size}x{size} (reference_box)", lambda: reference_box(instance))
    known = (ideal.tolist(), payoff_nadir.tolist())
    timed("instance set-up, box known", lambda: instance_setup(file, None, known))
    indicators = timed(
        f"evaluation run, {evaluations} evaluations",
        lambda: evaluate(config, file, 0, evaluations=evaluations, known_box=known)[0],
    )
    setup = instance_setup(file, None, known)
    points = timed("fixed reference (supported points)", lambda: supported_points(setup.instance))
    reference = str(write_points(folder / "reference.json", instance.name, points))
    timed(
        f"tuning target run, {evaluations} evaluations",
        lambda: target(config, file, 2**31, evaluations=evaluations, reference=reference, known_box=known),
    )
    print(f"(evaluation run: HV {indicators['hv']:.4f} in the exact box, {indicators['count']} points)")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=250)
    parser.add_argument("--evaluations", type=int, default=20000)
    parser.add_argument("--algorithm", default="nsga2")
    parser.add_argument("--profile", help="write cProfile statistics to this file")
    args = parser.parse_args()
    if args.profile:
        cProfile.run("main(args.size, args.evaluations, args.algorithm)", args.profile)
    else:
        main(args.size, args.evaluations, args.algorithm)
