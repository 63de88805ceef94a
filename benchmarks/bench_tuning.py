"""Cost of the tuner and what tuning buys, on a T1 public instance.

    python benchmarks/bench_tuning.py [--instance TestCase1_1.mat] [--trials 100] [--evaluations 5000]
                                      [--workers 2] [--out-dir runs/bench_tuning]
                                      [--challengers 1000] [--local-searches 5]
    python benchmarks/bench_tuning.py --holdout [--seeds 10] [--tuned TUNED.json] ...

Default: one MAC-style tuning of NSGA-II (HV, IGD+, count with ParEGO) on the instance with a
budget of ``--trials`` target runs of ``--evaluations`` function evaluations each, on a local Dask
cluster of ``--workers`` workers. Prints the wall-clock, the mean target-run time, and SMAC3's own
time per trial (ask + tell in the main process: surrogate fit, acquisition search, run-history
bookkeeping and saving), with the ratio of the two. The exact tri-objective front (computed once
and kept in the output folder) is the IGD+ reference and sets the box.

``--holdout``: the tuned configuration (``--tuned``, else the one the tuning above wrote) against
SPEC §6's default, each run with the first ``--seeds`` evaluation seeds (disjoint from the tuning
seeds) under the same budget. Prints per variant: HV in the exact box (% of the exact front's),
IGD+ to the exact front, Table I's study-box HV (2-D combined space, box over all runs of both
variants and the exact front) with the paired Wilcoxon test (scipy) on the seeds.
The rerun of a finished tuning only rewrites TUNED.json (SMAC3's run folder is reused).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

SHARED = Path(__file__).resolve().parents[2] / "shared" / "instances" / "public"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--instance", default=str(SHARED / "TestCase1_1.mat"))
    parser.add_argument("--algorithm", default="nsga2")
    parser.add_argument("--trials", type=int, default=100)
    parser.add_argument("--evaluations", type=int, default=5000)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--objectives", default="hv,igd+,count")
    parser.add_argument("--out-dir", default="runs/bench_tuning")
    parser.add_argument(
        "--challengers",
        type=int,
        default=1000,
        help="SMAC3 acquisition: random configurations per ask (the tuner's default; SMAC3's own is 5000)",
    )
    parser.add_argument(
        "--local-searches",
        type=int,
        default=5,
        help="SMAC3 acquisition: local-search starts per ask (the tuner's default; SMAC3's own is 10)",
    )
    parser.add_argument("--holdout", action="store_true")
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--tuned", help="TUNED.json to compare with the default (default: tune first)")
    args = parser.parse_args(argv)
    out_dir = Path(args.out_dir).resolve()
    front = exact_front(Path(args.instance), out_dir)
    tuned_file = (
        Path(args.tuned)
        if args.tuned
        else out_dir
        / (
            f"{args.algorithm}-{args.evaluations}"
            + (
                ""
                if (args.challengers, args.local_searches) == (1000, 5)
                else f"-c{args.challengers}-l{args.local_searches}"
            )
            + ".json"
        )
    )
    if not args.tuned:
        bench_tuning(args, front, tuned_file, out_dir)
    if args.holdout:
        holdout(args, front, tuned_file)
    return 0


# ---- the exact reference ------------------------------------------------------------------------


def exact_front(instance_file: Path, out_dir: Path) -> Path:
    from flyover.core.io import write_json
    from flyover.instances.matfile import load
    from flyover.solvers.exact.pareto import pareto_front
    from flyover.solvers.objectives import OBJECTIVES

    path = out_dir / f"{instance_file.stem}.front.json"
    if not path.exists():
        instance = load(instance_file)
        started = time.perf_counter()
        front = pareto_front(instance, OBJECTIVES)
        assert front.exact
        write_json(path, front.to_json(instance), indent=None)
        print(f"exact front of {instance.name}: {len(front.solutions)} points in {time.perf_counter() - started:.1f} s")
    return path


# ---- tuning cost --------------------------------------------------------------------------------


def bench_tuning(args, front: Path, tuned_file: Path, out_dir: Path) -> dict:
    from flyover.tuning.seeds import tuning_seeds
    from flyover.tuning.tuner import TuningSettings, tune

    settings = TuningSettings(
        algorithm=args.algorithm,
        instances=(str(Path(args.instance).resolve()),),
        evaluations=args.evaluations,
        run_dir=str(tuned_file.with_suffix(".run")),
        trials=args.trials,
        objectives=tuple(args.objectives.split(",")),
        seeds=tuple(tuning_seeds(5)),
        per="instance",
        references=(str(front),),
        workers=args.workers,
        challengers=args.challengers,
        local_searches=args.local_searches,
    )
    started = time.perf_counter()
    result = tune(settings, out=tuned_file, progress=True)
    wall = time.perf_counter() - started
    history = json.loads(
        (Path(settings.run_dir) / "smac" / str(settings.resolved_smac_seed) / "runhistory.json").read_text()
    )
    target = np.array([e["time"] for e in history["data"]])
    smac_seconds = result.smac["ask_seconds"] + result.smac["tell_seconds"]
    trials_run = max(len(target), 1)
    print(
        f"\ntuning {args.algorithm} on {Path(args.instance).stem}: {result.trials} trials x "
        f"{args.evaluations} evaluations, {args.workers} workers, objectives {args.objectives}, "
        f"acquisition search {args.challengers} challengers / {args.local_searches} local searches"
    )
    print(f"  wall-clock this call          {wall:8.1f} s   (SMAC3's used walltime {result.seconds:.1f} s)")
    print(f"  target run, mean (min-max)    {target.mean():8.2f} s   ({target.min():.2f}-{target.max():.2f})")
    print(f"  target time / workers         {target.sum() / args.workers:8.1f} s   (ideal wall-clock)")
    print(
        f"  SMAC3 ask+tell per trial      {smac_seconds / trials_run:8.3f} s   "
        f"(ask {result.smac['ask_seconds']:.1f} s, tell {result.smac['tell_seconds']:.1f} s)"
    )
    print(f"  SMAC3 / target per trial      {smac_seconds / max(target.sum(), 1e-9):8.2%}")
    print(f"  configurations tried          {result.smac['configurations']:8d}")
    print(f"  failed trials                 {len(result.failed):8d}")
    inc = result.incumbent
    print(
        f"  incumbent {inc.config} over {inc.trials} trials: HV {100 * inc.indicators['hv_ratio']:.2f} %, "
        f"IGD+ {inc.indicators['igd_plus']:.4f}, {inc.indicators['count']:.1f} points"
    )
    if result.default_indicators:
        d = result.default_indicators
        print(
            f"  default over {d['trials']} trials: HV {100 * d['hv_ratio']:.2f} %, IGD+ {d['igd_plus']:.4f}, "
            f"{d['count']:.1f} points"
        )
    print(f"  -> {tuned_file}")
    return result.to_json()


# ---- held-out comparison ------------------------------------------------------------------------


def holdout(args, front: Path, tuned_file: Path) -> None:
    from scipy.stats import wilcoxon

    from flyover.reports.scoring import study_box, study_hv
    from flyover.solvers.exact.dijkstra import reference_box
    from flyover.solvers.exact.front import read_front
    from flyover.tuning.runner import instance_setup, scored_run
    from flyover.tuning.seeds import evaluation_seeds

    tuned = json.loads(tuned_file.read_text())
    variants = {"tuned": tuned["incumbent"], "default": tuned["default"]}
    seeds = evaluation_seeds(args.seeds)
    assert not set(seeds) & set(tuned["seeds"]), "held-out seeds must not be tuning seeds"
    instance_file = str(Path(args.instance).resolve())
    setup = instance_setup(instance_file, str(front))
    runs = {name: [] for name in variants}
    started = time.perf_counter()
    for name, config in variants.items():
        for seed in seeds:
            indicators, result = scored_run(
                config, instance_file, seed, evaluations=args.evaluations, exact_front=str(front)
            )
            runs[name].append((indicators, result.F))
    exact_points = read_front(front).points
    ideal, _ = reference_box(setup.instance)
    box = study_box(ideal, [F for name in runs for _, F in runs[name]] + [exact_points])
    print(
        f"\nheld-out comparison on {setup.instance.name}: {len(seeds)} evaluation seeds {seeds[0]}..{seeds[-1]}, "
        f"{args.evaluations} evaluations per run ({time.perf_counter() - started:.0f} s)"
    )
    print(f"  tuned   = {variants['tuned']}")
    print(f"  default = {variants['default']}")
    table = {}
    for name in variants:
        hv_exact = np.array([100 * i["hv_ratio"] for i, _ in runs[name]])
        igd = np.array([i["igd_plus"] for i, _ in runs[name]])
        hv_study = np.array([study_hv(F, box) for _, F in runs[name]])
        count = np.array([i["count"] for i, _ in runs[name]])
        table[name] = (hv_exact, igd, hv_study, count)
        print(
            f"  {name:8s} exact-box HV {np.median(hv_exact):6.2f} % (median) | IGD+ median {np.median(igd):.4f} "
            f"mean {igd.mean():.4f} | study-box HV median {np.median(hv_study):.4f} mean {hv_study.mean():.4f} "
            f"| points {count.mean():.1f}"
        )
    reference_hv = study_hv(exact_points, box)
    for label, index, better in (("IGD+", 1, "lower"), ("study-box HV", 2, "higher")):
        a, b = table["tuned"][index], table["default"][index]
        p = wilcoxon(a, b).pvalue if np.any(a != b) else 1.0
        print(
            f"  {label}: tuned {'better' if (a.mean() < b.mean()) == (better == 'lower') else 'worse'} "
            f"on average ({better} is better); tuned wins on {int(np.sum(a < b if better == 'lower' else a > b))}"
            f"/{len(a)} seeds; Wilcoxon signed-rank p = {p:.3g}"
        )
    tuned_hv, default_hv = table["tuned"][2].mean(), table["default"][2].mean()
    print(
        "  study-box HV as % of the better variant (Table I style): "
        f"tuned {100 * tuned_hv / max(tuned_hv, default_hv):.1f} %, "
        f"default {100 * default_hv / max(tuned_hv, default_hv):.1f} %; exact front {reference_hv:.4f}"
    )


if __name__ == "__main__":
    sys.exit(main())
