"""``flyover tune``: automatic configuration of one algorithm with SMAC3 (MAC-style, or the random
baseline at the same budget)."""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

from flyover.core.errors import InputError
from flyover.core.io import FolderInUse
from flyover.solvers.emo.components import OPERATOR_SETS, ORIGINAL
from flyover.solvers.emo.table import ALGORITHMS
from flyover.tuning.configurators import CONFIGURATORS, DEFAULT_CONFIGURATOR
from flyover.tuning.configurators import help_text as configurators_help

HELP = "tune pop, CR, MP, mu (and flyover's operator components) with SMAC3, or at random as a baseline"


def register(subparsers):
    cmd = subparsers.add_parser(
        "tune",
        help=HELP,
        description="Automatic configuration with SMAC3 of one algorithm: its parameters (pop, CR, "
        "MP, mu) with the paper's operators, or with --operators flyover also its operator "
        "components and their parameters. HV (in a tuning box fixed by pilot runs of the "
        "default configuration before the first trial, Table I's space), IGD+ and the number "
        "of non-dominated points are separate objectives (ParEGO), racing over training "
        "instances and tuning seeds; --configurator mac (SMAC3's algorithm-configuration "
        "facade) or random (the baseline: random configurations, the same intensifier and "
        "budget). Writes the Pareto set of configurations, the incumbent picked from it and "
        "what the tuning did (configurations, seed, HV-0 share, tuning curve). Rerun with the "
        "same --run-dir to continue an interrupted tuning.",
    )
    cmd.add_argument("--algorithm", required=True, help="|".join(ALGORITHMS))
    cmd.add_argument("--instances", required=True, nargs="+", metavar="FILE", help="training instance .mat files")
    cmd.add_argument("--trials", type=int, default=100, help="budget in target runs (default 100)")
    cmd.add_argument("--evaluations", type=int, required=True, help="function evaluations per target run")
    cmd.add_argument("--objectives", default="hv,igd+,count", help="hv,igd+,count (MAC-style) or hv")
    cmd.add_argument("--workers", type=int, default=2, help="parallel target runs on a local Dask cluster")
    cmd.add_argument("--dask-scheduler", metavar="ADDRESS", help="use an existing Dask cluster instead")
    cmd.add_argument("--walltime", type=float, help="wall-clock budget in seconds (besides --trials)")
    cmd.add_argument("--seeds", type=int, default=5, help="tuning seeds per instance (default 5)")
    cmd.add_argument("--mode", default="three", help="three|weighted (default three)")
    cmd.add_argument(
        "--operators",
        default=ORIGINAL,
        help=f"{'|'.join(OPERATOR_SETS)}: pop, CR, MP and mu of the set's operators (default {ORIGINAL}); "
        "a set whose components are tuned also chooses the components and their parameters",
    )
    cmd.add_argument(
        "--configurator",
        default=DEFAULT_CONFIGURATOR,
        help=configurators_help(),
    )
    cmd.add_argument(
        "--pilot-runs",
        type=int,
        default=3,
        help="default-configuration runs per instance, on pilot seeds, that fix the tuning box (default 3)",
    )
    cmd.add_argument("--per", default="test_case", help="test_case|instance: the protocol, stated in the output")
    cmd.add_argument(
        "--references",
        nargs="*",
        default=[],
        metavar="FRONT",
        help="front files of the exact solvers; an exact tri-objective front is the IGD+ reference",
    )
    cmd.add_argument(
        "--params",
        help="params.yaml whose tuning.ranges bound the space "
        "(default ./params.yaml if present, else pop 20-300, CR 0.5-1, MP 0-1, mu 0-0.5)",
    )
    cmd.add_argument("--run-dir", help="SMAC3 run folder, journal and seen fronts (default: OUT without .json + .run)")
    cmd.add_argument(
        "--seen-fronts", metavar="DIR", help="folder of seen-front unions, a report only (default RUN_DIR/seen-fronts)"
    )
    cmd.add_argument(
        "--smac-seed",
        type=int,
        help="SMAC3's own seed (default: derived from the algorithm, operator set, instances, "
        "configurator and --tag, so different tunings never share one; recorded in the output)",
    )
    cmd.add_argument("--tag", default="", help="a name of the study or profile, part of the derived SMAC3 seed")
    cmd.add_argument("--quiet", action="store_true", help="no progress display")
    cmd.add_argument("--verbose", action="store_true", help="SMAC3's log on stderr")
    cmd.add_argument("--out", required=True, help="TUNED.json")
    cmd.set_defaults(run=run_tune)


def run_tune(args) -> int:
    from flyover.tuning.runner import hv_ratio
    from flyover.tuning.seeds import SMAC_SEED_RANGE, tuning_seeds
    from flyover.tuning.space import check_objectives
    from flyover.tuning.tuner import TuningSettings, tune

    try:
        objectives = check_objectives(tuple(args.objectives.split(",")))
    except InputError:
        raise InputError(f"--objectives must be hv,igd+,count or hv, not {args.objectives!r}") from None
    if args.seeds < 1:
        raise InputError(f"--seeds must be at least 1, not {args.seeds}")
    if args.smac_seed is not None and not 0 <= args.smac_seed < SMAC_SEED_RANGE:
        raise InputError(f"--smac-seed must be between 0 and {SMAC_SEED_RANGE - 1}, not {args.smac_seed}")
    if args.configurator not in CONFIGURATORS:
        raise InputError(f"--configurator must be {' or '.join(CONFIGURATORS)}, not {args.configurator!r}")
    if args.pilot_runs < 1:
        raise InputError(f"--pilot-runs must be at least 1, not {args.pilot_runs}")
    if args.dask_scheduler is not None and not args.dask_scheduler.strip():
        raise InputError("--dask-scheduler needs an address such as tcp://127.0.0.1:8786")
    out = Path(args.out)
    settings = TuningSettings(
        algorithm=args.algorithm,
        instances=tuple(str(Path(p).resolve()) for p in args.instances),
        evaluations=args.evaluations,
        run_dir=str(Path(args.run_dir or out.with_suffix("").as_posix() + ".run").resolve()),
        trials=args.trials,
        objectives=objectives,
        seeds=tuple(tuning_seeds(args.seeds)),
        mode=args.mode,
        ranges=read_ranges(args.params),
        per=args.per,
        walltime=args.walltime,
        references=tuple(str(Path(p).resolve()) for p in args.references),
        seen_fronts=str(Path(args.seen_fronts).resolve()) if args.seen_fronts else None,
        smac_seed=args.smac_seed,
        workers=args.workers,
        dask_scheduler=args.dask_scheduler,
        operators=args.operators,
        configurator=args.configurator,
        tag=args.tag,
        pilot_runs=args.pilot_runs,
    )
    new_folders = [Path(f) for f in (settings.run_dir, settings.seen_fronts) if f and not Path(f).exists()]
    try:
        result = tune(settings, out=out, progress=not args.quiet, verbose=args.verbose)
    except FolderInUse:  # another tuning's folder: not this one's to remove
        raise
    except InputError:
        _remove_unused(new_folders)  # refused input (a scheduler found unusable, say) leaves no folder behind
        raise
    if result.warning:
        print(f"flyover tune: warning: {result.warning}", file=sys.stderr)
    if not args.quiet:
        best = result.incumbent
        print(
            f"flyover tune: {result.trials} trials ({len(result.failed)} failed), incumbent "
            f"pop {best.config['pop_size']} CR {best.config['cr']:.3f} MP {best.config['mp']:.3f} "
            f"mu {'1/length' if best.config['mu'] is None else format(best.config['mu'], '.4f')} "
            f"(HV {100 * hv_ratio(best.indicators):.2f}% of the reference in the tuning box, "
            f"IGD+ {best.indicators['igd_plus']:.4f}); {result.configurator}, SMAC3 seed {result.smac_seed}, "
            f"{result.configurations} configurations, HV 0 in {100 * (result.hv_zero_share or 0):.1f} % of the "
            f"trials -> {out}"
        )
    return 0


def _remove_unused(folders) -> None:
    """Remove the folders this tuning made, unless one holds a finished trial worth resuming."""
    from flyover.tuning.resume import JOURNAL

    if any(journal.stat().st_size > 0 for folder in folders for journal in folder.rglob(JOURNAL)):
        return
    for folder in folders:
        shutil.rmtree(folder, ignore_errors=True)


def read_ranges(params: str | None) -> dict:
    """``tuning.ranges`` of a params.yaml (``--params``, else ./params.yaml), merged with its
    profile's overrides as the study reads it, and checked; else the task's ranges."""
    from flyover.core.paramsfile import read
    from flyover.tuning.space import TASK_RANGES, check_ranges

    path = Path(params) if params else Path("params.yaml")
    if not params and not path.exists():
        return dict(TASK_RANGES)
    profile, sections, _ = read(path)
    ranges = sections["tuning"].get("ranges")
    if ranges is None:
        if params:
            raise InputError("has no tuning.ranges" + (f" (profile {profile})" if profile else ""), where=str(path))
        return dict(TASK_RANGES)
    try:
        check_ranges(ranges)
    except InputError as error:
        raise InputError(f"tuning.ranges: {error.problem}", where=str(path)) from None
    return ranges
