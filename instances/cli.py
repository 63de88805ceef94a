"""``flyover instances``: generate test cases, describe them, draw them."""

from __future__ import annotations

import json
import os
from functools import partial
from pathlib import Path

from flyover.core.errors import InputError
from flyover.core.io import atomic_path
from flyover.instances.constants import DEFAULT
from flyover.instances.generator import MAX_RISK_VALUES, MAX_SIDE, PAPER_LEVELS, PAPER_SIZES, SOURCES, generate
from flyover.instances.matfile import load, save
from flyover.instances.published import SOURCE as PUBLISHED_SOURCE
from flyover.instances.stats import as_dict, instance_stats

FIGURE_SUFFIXES = (".png", ".pdf", ".svg")


def register(subparsers):
    group = subparsers.add_parser(
        "instances",
        help="generate, describe and draw test cases",
        description="Test cases: generate look-alikes of the public dataset, describe a .mat file, draw it.",
    )
    commands = group.add_subparsers(
        dest="instances_command", required=True, metavar="COMMAND", parser_class=type(group)
    )
    _register_generate(commands)
    _register_dataset(commands)
    _register_info(commands)
    _register_show(commands)


# -- generate -------------------------------------------------------------------------------


def _register_generate(commands):
    cmd = commands.add_parser(
        "generate",
        help="write a generated test case as a .mat file",
        description=f"Draw a test case with the dataset's model and write it in the dataset's .mat "
        f"layout. The paper's sizes are {', '.join(map(str, PAPER_SIZES))} with versions "
        f"1-4; any size, version and level count work. The same arguments give the same file.",
    )
    cmd.add_argument("--size", type=int, required=True, help="n: the grid is n x n cells")
    cmd.add_argument("--cols", type=int, default=None, help="columns, for an n x cols grid (default n)")
    cmd.add_argument("--version", type=int, default=1, help="version number, >= 1 (default 1)")
    cmd.add_argument("--seed", type=int, default=0, help="seed, >= 0 (default 0)")
    cmd.add_argument("--levels", type=int, default=PAPER_LEVELS, help=f"altitude levels (default {PAPER_LEVELS})")
    cmd.add_argument(
        "--source",
        choices=SOURCES,
        default="numpy",
        help="numpy: draw from a seeded numpy Generator (default); dataset: replay the "
        "public dataset's MATLAB stream for the fields (paper sizes, versions 1-4)",
    )
    cmd.add_argument("--out", required=True, help="output file, ending in .mat")
    cmd.set_defaults(run=run_generate)


def run_generate(args):
    out = Path(args.out)
    if out.suffix != ".mat":
        raise InputError("output file must end in .mat", str(out))
    for flag, value in (("--size", args.size), ("--cols", args.cols)):
        if value is not None and not 1 <= value <= MAX_SIDE:
            raise InputError(f"{flag} must be from 1 to {MAX_SIDE} cells, got {value}")
    if not 2 <= args.levels <= DEFAULT.max_levels():
        raise InputError(
            f"--levels must be from 2 to {DEFAULT.max_levels()} "
            f"(above that the top level has no air), got {args.levels}"
        )
    cells = args.size * (args.size if args.cols is None else args.cols)
    if cells * args.levels > MAX_RISK_VALUES:
        raise InputError(
            f"--size/--cols and --levels give {cells} cells at {args.levels} levels, too "
            f"large: the risk table may hold at most {MAX_RISK_VALUES} values"
        )
    size = args.size if args.cols is None else (args.size, args.cols)
    instance = generate(size, args.version, args.seed, levels=args.levels, source=args.source)
    _write(out, lambda: save(instance, out))
    stats = instance_stats(instance)
    print(
        f"wrote {out}: {instance.shape[0]}x{instance.shape[1]}, {instance.n_levels} levels, "
        f"obstacle share {stats.obstacle_share:.3f}, start {stats.placement.start}, goal {stats.placement.goal}"
    )


# -- dataset ----------------------------------------------------------------------------------


def _register_dataset(commands):
    cmd = commands.add_parser(
        "dataset",
        help="rebuild the published dataset (TestCase1_1 ... TestCase2_4)",
        description="Write the paper's published test cases TestCase1_1.mat ... TestCase2_4.mat, "
        "rebuilt from the dataset's random stream and the committed start/goal/rho facts "
        f"(source: {PUBLISHED_SOURCE}); "
        "each loads to the same model as the published file, every field the model reads bit for bit. "
        "With --with-reconstructed, also T3-T5 (150-250 cells, never published) as "
        "TestCase{3,4,5}_{1..4}_reconstructed.mat: the stream's fields, start and goal "
        "placed by the rule fitted to the published files (docs/instances.md).",
    )
    # dest out_dir: a folder, so not the file check every command's --out gets
    cmd.add_argument(
        "--out",
        dest="out_dir",
        required=True,
        help="output folder (created if missing; files already in it are replaced)",
    )
    cmd.add_argument(
        "--with-reconstructed",
        action="store_true",
        help="also write the reconstructed T3-T5 files (0.25 GB with the published ones)",
    )
    cmd.set_defaults(run=run_dataset)


def run_dataset(args):
    from flyover.instances import dataset

    out = Path(args.out_dir)
    if out.exists() and not out.is_dir():
        raise InputError("is not a folder", str(out))
    _check_data_folder(out)
    for name in dataset.dataset(args.with_reconstructed):
        target = out / f"{name}.mat"
        _write(target, partial(dataset.write, out, [name]))
        print(f"wrote {target}")


def _check_data_folder(out: Path) -> None:
    """Refuse a folder no data belongs in: the file system's root, or a Python package or a folder
    inside one (a code folder: it holds ``__init__.py``)."""
    folder = Path(os.path.abspath(out))
    if folder == Path(folder.anchor):
        raise InputError("is the file system's root: name a folder for the data", str(out))
    for place in (folder, *folder.parents):
        if (place / "__init__.py").is_file():
            problem = f"is inside the Python package {place} (a code folder): name a folder for the data"
            raise InputError(problem, str(out))


# -- info -------------------------------------------------------------------------------------


def _register_info(commands):
    cmd = commands.add_parser(
        "info",
        help="size, levels, obstacle share, start, goal of a .mat file",
        description="Describe a test case (1-based rows, columns and levels). With --json, print "
        "the summary and the full structure statistics as JSON.",
    )
    cmd.add_argument("file", help="test case .mat file")
    cmd.add_argument("--json", action="store_true", help="print JSON")
    cmd.set_defaults(run=run_info)


def info(instance) -> dict:
    stats = instance_stats(instance)
    return {
        "name": instance.name,
        "rows": instance.shape[0],
        "cols": instance.shape[1],
        "levels": instance.n_levels,
        "obstacle_share": stats.obstacle_share,
        "start": list(stats.placement.start),
        "goal": list(stats.placement.goal),
        "start_level": instance.start_level + 1,
        "goal_reachable": instance.goal_reachable(),
        "stats": as_dict(stats),
    }


def run_info(args):
    summary = info(load(args.file))
    if args.json:
        print(json.dumps(summary, indent=1))
        return
    stats = summary["stats"]
    print(f"{summary['name']}: {summary['rows']}x{summary['cols']} cells, {summary['levels']} levels")
    print(
        f"obstacle share {summary['obstacle_share']:.3f}; ceiling = obstacle in "
        f"{stats['ceiling_equals_obstacle']:.3f} of cells; risk mean {stats['risk']['mean']:.3f}"
    )
    print(
        f"start {tuple(summary['start'])} at level {summary['start_level']}, goal {tuple(summary['goal'])}; "
        f"goal reachable: {'yes' if summary['goal_reachable'] else 'no'}"
    )


# -- show -------------------------------------------------------------------------------------


def _register_show(commands):
    cmd = commands.add_parser(
        "show",
        help="draw the obstacle and ceiling maps, optionally with paths",
        description="Draw two maps: obstacle levels and ceilings as colour, start (triangle) and "
        "goal (star) marked, unused columns grey; --path draws a path or every path "
        "of a front JSON file, markers coloured by the level flown.",
    )
    cmd.add_argument("file", help="test case .mat file")
    cmd.add_argument("--out", required=True, help=f"figure file ({', '.join(FIGURE_SUFFIXES)})")
    cmd.add_argument("--path", default=None, help='path {"cells", "levels"} or front {"solutions"} JSON')
    cmd.set_defaults(run=run_show)


def run_show(args):
    from flyover.instances.paths import read_paths
    from flyover.instances.show import save_figure  # matplotlib only when drawing

    out = Path(args.out)
    if out.suffix.lower() not in FIGURE_SUFFIXES:
        raise InputError(f"figure file must end in {', '.join(FIGURE_SUFFIXES)}", str(out))
    instance = load(args.file)
    paths = None
    if args.path is not None:
        parsed = read_paths(args.path, instance)
        outside = [problems for path, problems in parsed if path is None]
        if outside:
            raise InputError(outside[0][0], args.path)
        paths = [path for path, _ in parsed if path is not None]  # none is None: refused above
        for number, path in enumerate(paths):
            if len(path.cells) != len(path.levels):
                what = "the path" if len(paths) == 1 else f"solution {number}"
                raise InputError(
                    f"{what} has {len(path.cells)} cells but {len(path.levels)} levels: cannot draw it", args.path
                )
    _write(out, lambda: _save_figure_atomic(save_figure, instance, out, paths))
    print(f"wrote {out}")


def _save_figure_atomic(save_figure, instance, out: Path, paths):
    with atomic_path(out) as tmp:
        save_figure(instance, tmp, paths)


# -- output -----------------------------------------------------------------------------------


def _write(out: Path, write):
    """Run a writer; a file-system failure becomes a one-line error naming the file."""
    if out.is_dir():
        raise InputError("is a directory", str(out))
    try:
        write()
    except OSError as error:
        raise InputError(f"cannot write: {error.strerror or error}", str(out)) from None
