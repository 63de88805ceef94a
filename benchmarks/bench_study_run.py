"""What one process of the study pays on one instance, per grid size and operator set: the run
of an evaluation (or tuning) process with the instance's exact box known, as the study does since
the reference stage hands the box to every run, and the stage overheads around it.

    python benchmarks/bench_study_run.py [--sizes 50 100 150 200 250] [--operators paper flyover]
                                         [--evaluations 20000] [--algorithm nsga2] [--runs 3] [--reference]
                                         [--folder /tmp/flyover-bench] [--profile FILE.prof]
                                         [--against DIR ...]

For each size (a generated instance, version 1, seed 2021; saved in ``--folder``) the box
(graph and three exact single-objective optima, ``reference_box``) is computed once in a process
of its own and kept in the folder (a rerun reuses it). Then each operator set's run is a fresh
``python`` process running ``--runs`` runs (seeds 0, 1, ...) one after another, as a joblib or
Dask worker does: the line shows the process's start (interpreter and imports), the instance's
load and set-up with the box known, the first run (it builds the instance's tables and compiles
what numba has not cached) and the mean of the later ones (``tuning.runner.scored_run``: the run
and its final HV; wall and CPU, ``time.process_time``), the last run's HV, and the process's
peak resident memory. ``--reference`` also times, in a process of its own
as in the reference stage, the box and then the tuner's supported points (its fixed IGD+
reference: 16 Dijkstra runs on the graph the box has built).
``--against DIR`` repeats each run with the code of the checkout DIR (``git archive COMMIT | tar -x
-C DIR``; the line after, named by the folder): two versions of the code side by side, under the
same load. ``--profile`` runs one size's run under cProfile in this process (box from the folder) and writes
the statistics to FILE.prof (``python -m pstats FILE.prof``).
"""

from __future__ import annotations

import argparse
import cProfile
import json
import resource
import subprocess
import sys
import time
from pathlib import Path

STARTED = time.perf_counter()


def instance_file(folder: Path, size: int) -> Path:
    from flyover.instances.generator import generate
    from flyover.instances.matfile import save

    instance = generate(size, 1, 2021)
    file = folder / f"{instance.name}.mat"
    if not file.exists():
        save(instance, file)
    return file


def box_of(folder: Path, size: int) -> dict:
    """The instance's box, computed once (a process of its own) and kept in the folder."""
    stored = folder / f"box-{size}.json"
    if not stored.exists():
        subprocess.run(
            [sys.executable, __file__, "--child", "box", "--sizes", str(size), "--folder", str(folder)], check=True
        )
    return json.loads(stored.read_text())


def child_box(folder: Path, size: int) -> None:
    from flyover.instances.matfile import load
    from flyover.solvers.exact.dijkstra import reference_box

    instance = load(instance_file(folder, size))
    wall, cpu = time.perf_counter(), time.process_time()
    ideal, payoff_nadir = reference_box(instance)
    record = {
        "ideal": ideal.tolist(),
        "payoff_nadir": payoff_nadir.tolist(),
        "wall": time.perf_counter() - wall,
        "cpu": time.process_time() - cpu,
        "rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    }
    (folder / f"box-{size}.json").write_text(json.dumps(record))


def child_run(folder: Path, size: int, operators: str, evaluations: int, algorithm: str, runs: int) -> None:
    from flyover.solvers.emo.run import default_config
    from flyover.tuning.runner import instance_setup, scored_run

    box = json.loads((folder / f"box-{size}.json").read_text())
    known = (box["ideal"], box["payoff_nadir"])
    file = str(instance_file(folder, size))
    imported = time.perf_counter()
    instance_setup(file, None, known)
    loaded = time.perf_counter()
    config = default_config(algorithm, operators=operators).to_json()
    walls, cpus, indicator_cpus = [], [], []
    for seed in range(runs):
        wall, cpu = time.perf_counter(), time.process_time()
        indicators, result = scored_run(config, file, seed, evaluations=evaluations, known_payoff=known)
        walls.append(time.perf_counter() - wall)
        cpus.append(time.process_time() - cpu)
        indicator_cpus.append(cpus[-1] - result.cpu_seconds)
    record = {
        "start": imported - STARTED,
        "load": loaded - imported,
        "first_wall": walls[0],
        "first_cpu": cpus[0],
        "wall": sum(walls[1:]) / max(1, runs - 1) if runs > 1 else walls[0],
        "cpu": sum(cpus[1:]) / max(1, runs - 1) if runs > 1 else cpus[0],
        "final_indicators_cpu": max(indicator_cpus),
        "hv": indicators["hv"],
        "count": indicators["count"],
        "rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    }
    print(json.dumps(record))


def child_reference(folder: Path, size: int) -> None:
    """As the reference stage: the box (which builds the graph), then the tuner's supported points."""
    from flyover.instances.matfile import load
    from flyover.solvers.exact.dijkstra import reference_box
    from flyover.tuning.reference import supported_points

    instance = load(instance_file(folder, size))
    wall, cpu = time.perf_counter(), time.process_time()
    reference_box(instance)
    box_wall, box_cpu = time.perf_counter() - wall, time.process_time() - cpu
    wall, cpu = time.perf_counter(), time.process_time()
    points = supported_points(instance)
    record = {
        "box_wall": box_wall,
        "box_cpu": box_cpu,
        "wall": time.perf_counter() - wall,
        "cpu": time.process_time() - cpu,
        "points": len(points),
        "rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    }
    print(json.dumps(record))


def use_code(root: str) -> None:
    """Import ``flyover`` from the checkout ``root`` (e.g. ``git archive COMMIT | tar -x -C DIR``)
    instead of the editable install's: the same benchmark on two versions of the code."""
    import importlib

    finder = next(m for name, m in sys.modules.items() if name.startswith("__editable__") and hasattr(m, "MAPPING"))
    home = Path(finder.MAPPING["flyover"]).parent
    for name, folder in list(finder.MAPPING.items()):
        finder.MAPPING[name] = str(Path(root) / Path(folder).relative_to(home))
    importlib.invalidate_caches()


def in_child(*args) -> tuple[dict, float]:
    wall = time.perf_counter()
    out = subprocess.run(
        [sys.executable, __file__, "--child", *map(str, args)], check=True, capture_output=True, text=True
    )
    return json.loads(out.stdout.strip().splitlines()[-1]), time.perf_counter() - wall


def main(args) -> None:
    folder = Path(args.folder)
    folder.mkdir(parents=True, exist_ok=True)
    print(f"load before: {Path('/proc/loadavg').read_text().split()[:3]}", flush=True)
    print(
        f"{'size':>4} {'operators':<9} {'box CPU':>8} {'process':>8} {'start':>6} {'load':>5} "
        f"{'1st wall':>8} {'1st CPU':>8} {'run wall':>8} {'run CPU':>8} {'HV':>7} {'RSS MB':>7}"
    )
    for size in args.sizes:
        instance_file(folder, size)
        box = box_of(folder, size)
        for operators, code in [(o, c) for o in args.operators for c in [None, *args.against]]:
            r, process = in_child(
                "run",
                "--sizes",
                size,
                "--folder",
                folder,
                "--operators",
                operators,
                "--evaluations",
                args.evaluations,
                "--algorithm",
                args.algorithm,
                "--runs",
                args.runs,
                *(["--code", code] if code else []),
            )
            print(
                (f"{'':>4} {'(' + Path(code).name + ')':<9} " if code else f"{size:>4} {operators:<9} ")
                + f"{box['cpu']:8.2f} {process:8.2f} {r['start']:6.2f} {r['load']:5.2f} "
                f"{r['first_wall']:8.2f} {r['first_cpu']:8.2f} {r['wall']:8.2f} {r['cpu']:8.2f} {r['hv']:7.4f} "
                f"{r['rss_mb']:7.0f}",
                flush=True,
            )
        if args.reference:
            r, process = in_child("reference", "--sizes", size, "--folder", folder)
            print(
                f"{size:>4} reference stage: box {r['box_wall']:.2f} s wall {r['box_cpu']:.2f} s CPU, then the "
                f"tuner's supported points {r['wall']:.2f} s wall {r['cpu']:.2f} s CPU ({r['points']} points), "
                f"{r['rss_mb']:.0f} MB",
                flush=True,
            )
    print(f"load after: {Path('/proc/loadavg').read_text().split()[:3]}")


def profiled(args) -> None:
    from flyover.solvers.emo.run import default_config
    from flyover.tuning.runner import scored_run

    folder, size = Path(args.folder), args.sizes[0]
    folder.mkdir(parents=True, exist_ok=True)
    box = box_of(folder, size)
    known = (box["ideal"], box["payoff_nadir"])
    file = str(instance_file(folder, size))
    config = default_config(args.algorithm, operators=args.operators[0]).to_json()
    scored_run(config, file, 1, evaluations=args.pop_warm, known_payoff=known)  # compilation and set-up
    cProfile.runctx(
        "scored_run(config, file, 0, evaluations=evaluations, known_payoff=known)",
        globals(),
        dict(scored_run=scored_run, config=config, file=file, evaluations=args.evaluations, known=known),
        args.profile,
    )


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[250])
    parser.add_argument("--operators", nargs="+", default=["paper"])
    parser.add_argument("--evaluations", type=int, default=20000)
    parser.add_argument("--algorithm", default="nsga2")
    parser.add_argument("--runs", type=int, default=3, help="runs per process (seeds 0, 1, ...)")
    parser.add_argument("--reference", action="store_true", help="also time the tuner's fixed IGD+ reference")
    parser.add_argument("--folder", default="/tmp/flyover-bench")
    parser.add_argument("--profile", help="profile one size's run and write cProfile statistics to this file")
    parser.add_argument("--pop-warm", type=int, default=200, help=argparse.SUPPRESS)
    parser.add_argument(
        "--against", nargs="*", default=[], metavar="DIR", help="also run each run with these checkouts' code"
    )
    parser.add_argument("--code", help=argparse.SUPPRESS)
    parser.add_argument("--child", choices=("box", "run", "reference"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.code:
        use_code(args.code)
    if args.child == "box":
        child_box(Path(args.folder), args.sizes[0])
    elif args.child == "run":
        child_run(Path(args.folder), args.sizes[0], args.operators[0], args.evaluations, args.algorithm, args.runs)
    elif args.child == "reference":
        child_reference(Path(args.folder), args.sizes[0])
    elif args.profile:
        profiled(args)
    else:
        main(args)
