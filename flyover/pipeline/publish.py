"""``flyover publish DIR``: the study's current report as a folder to commit beside the code.

The pipeline's report (results/README.md, results/out/, results/metrics.json) is generated and
never committed; a published result is a copy of it made once the study is up to date, headed by
what a reader needs to trust it: the commit of the code that produced it, the command, the
measured wall time beside the plan's estimate and the machine's load while it ran. Tables come
as Markdown, CSV and LaTeX, figures as PNG (the PDFs stay in results/out/). The folder is
written whole or not at all.
"""

from __future__ import annotations

import datetime as dt
import json
import os
import shutil
import subprocess
import tempfile
from dataclasses import replace
from pathlib import Path

from flyover.core.errors import InputError
from flyover.pipeline import layout
from flyover.pipeline.dvc import out_of_date_stages, project_root

TABLE_SUFFIXES = (".md", ".csv", ".tex")
FIGURE_SUFFIXES = (".png",)
# What a study run changes in the work tree besides its outputs: not a change of the code.
RUN_FILES = ("params.yaml", "dvc.lock")
# The file that marks a folder as one `flyover publish` wrote, so that it may replace it whole.
MARKER = ".flyover-publish"  # its manifest: a head line, then every file it wrote, one a line
MANIFEST_HEAD = "written by `flyover publish`, which replaces these files (and refuses a folder holding others):"
# Folders of the project a published study never goes into: the code, the tests, git's and DVC's own.
CODE_FOLDERS = ("flyover", "instances", "solvers", "tuning", "reports", "tests", "benchmarks", ".git", ".dvc")
NAME_ROOM = 200  # bytes of the folder's name kept in its temporary siblings' names (limit 255)


def register(subparsers) -> None:
    publish = subparsers.add_parser(
        "publish",
        help="copy the study's up-to-date report into a folder to commit",
        description="Copy results/README.md, its tables (md, csv, tex), figures (PNG) and metrics into "
        "DIR, headed by the commit, the command, the measured wall time beside the plan's and the "
        "machine's load. Refused while `dvc status` says a stage is out of date.",
    )
    publish.add_argument("folder", metavar="DIR", help="folder to write (replaced whole), e.g. docs/results/paper")
    publish.set_defaults(run=run_publish)


def run_publish(args) -> int:
    root = project_root()
    target = check_target(root, args.folder)
    header = published_header(root)
    written = publish(root, target, header)
    print(f"flyover publish: wrote {written} ({sum(1 for _ in written.rglob('*') if _.is_file())} files)")
    return 0


def check_target(root: Path, folder) -> Path:
    """The folder to publish into, resolved, or an InputError: ``publish`` replaces the files it
    wrote there, so it writes only a new or empty folder or one holding nothing but what it wrote
    (:func:`not_written_by_publish`), never a symbolic link, the project, a folder above it, or one
    inside the code or ``.git``."""
    where = str(folder)
    given = Path(os.path.abspath(folder))
    if given.is_symlink():
        raise InputError("is a symbolic link: name the folder itself", where=where)
    target = given.resolve()
    if target == root or root.is_relative_to(target):
        raise InputError("is the project folder or above it: name a folder inside it", where=where)
    if target.is_relative_to(root) and target.relative_to(root).parts[0] in CODE_FOLDERS:
        inside = target.relative_to(root).parts[0]
        raise InputError(
            f"is inside the project's {inside}/: name a folder of its own, e.g. docs/results/NAME", where=where
        )
    if target.exists() or target.is_symlink():
        if not target.is_dir():
            raise InputError("is not a folder", where=where)
        foreign = not_written_by_publish(target)
        if foreign:
            more = f" and {len(foreign) - 1} more" if len(foreign) > 1 else ""
            raise InputError(
                f"holds {foreign[0]}{more}, which `flyover publish` did not write: move it out, or name a new "
                "or empty folder",
                where=where,
            )
    return target


def not_written_by_publish(folder: Path) -> list[str]:
    """The files in ``folder`` (paths relative to it) that ``publish`` did not write there: those
    its manifest (``MARKER``) does not list; for a folder published before the manifest, those its
    layout does not hold (README.md headed as it heads it, tables in out/, figures in out/figures/);
    for any other folder, all of them."""
    files = sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*") if p.is_file() or p.is_symlink())
    marker = folder / MARKER
    if marker.is_file() and not marker.is_symlink():
        listed = set(marker.read_text(errors="replace").splitlines()[1:])
        if listed:
            return [name for name in files if name not in listed | {MARKER} or (folder / name).is_symlink()]
        return [name for name in files if name != MARKER and not _in_publish_layout(folder, name)]
    readme = folder / "README.md"
    try:
        headed = not readme.is_symlink() and readme.read_text(errors="replace").startswith("# Published study:")
    except OSError:
        headed = False
    return [name for name in files if not headed or not _in_publish_layout(folder, name)]


def _in_publish_layout(folder: Path, name: str) -> bool:
    path = folder / name
    if path.is_symlink():
        return False
    if name in ("README.md", "metrics.json", "params.yaml"):
        return True
    parent, _, _ = name.rpartition("/")
    suffixes = FIGURE_SUFFIXES if parent == "out/figures" else TABLE_SUFFIXES if parent == "out" else ()
    return path.suffix in suffixes


def published_header(root: Path) -> str:
    """The lines above the copied report: source, command, time, load."""
    from flyover.pipeline.params import load
    from flyover.pipeline.plan import make_plan
    from flyover.pipeline.progress import duration

    readme = root / layout.README
    if not readme.exists():
        raise InputError("no report yet: run `flyover study` first", where=layout.README)
    stale = out_of_date_stages(root)
    if stale:
        raise InputError(f"the report is out of date ({', '.join(stale)}): run `flyover study` first")
    params = load(root / "params.yaml")
    state = finished_study(root / layout.PROGRESS, params)
    whole = make_plan(replace(params, only=()))
    part = f", part {', '.join(params.only)}" if params.only else ""
    studied = len(make_plan(params).instances)
    command = f"flyover study --profile {params.profile}" + (f" --only {','.join(params.only)}" if params.only else "")
    operators = f"operator sets: {', '.join(params.operators)}"
    commit, changed = source_commit(root)
    source = f"commit `{commit}`" + (
        f" with uncommitted changes in {', '.join(changed)}" if changed else " (no uncommitted change in the code)"
    )
    wall = state["finished_at"] - state["started"]
    planned = sum(stage["seconds"] for stage in state["stages"].values())
    load_avg = state.get("load") or {}
    load_text = (
        f"; the machine's 1-minute load average during the run: mean {load_avg['sum'] / load_avg['samples']:.1f}, "
        f"max {load_avg['max']:.1f} ({load_avg['samples']} samples)"
        if load_avg.get("samples")
        else ""
    )
    return "\n".join(
        [
            f"# Published study: profile `{params.profile}`{part} ({studied} of {len(whole.instances)} instances)",
            "",
            f"- Produced by `{command}` ({operators}) from {source}; published "
            f"{dt.datetime.now(dt.UTC):%Y-%m-%d %H:%M UTC} by `flyover publish`.",
            f"- Wall time from the first stage to the report: **{duration(wall)}** measured "
            f"({wall:.0f} s); the plan (`flyover plan`) said {duration(planned)} ({planned:.0f} s){load_text}.",
            "- Below: the pipeline's report as generated (results/README.md); tables in `out/` "
            "(md, csv, tex), figures in `out/figures/` (PNG), metrics in `metrics.json`, the parameters "
            "in `params.yaml`.",
            "",
            "---",
            "",
        ]
    )


def finished_study(state_file: Path, params) -> dict:
    from flyover.pipeline.progress import fingerprint

    try:
        state = json.loads(state_file.read_text())
    except (OSError, ValueError):
        raise InputError("no record of a finished `flyover study` run: run it first", where=state_file) from None
    if state.get("study") != fingerprint(params) or not state.get("finished"):
        raise InputError(
            "records another or an unfinished study than params.yaml selects: run `flyover study` first",
            where=state_file,
        )
    # A study recorded before the file kept its end: the report stage's close wrote the file last.
    state.setdefault("finished_at", state_file.stat().st_mtime)
    return state


def source_commit(root: Path) -> tuple[str, list[str]]:
    """HEAD's commit and the tracked files changed since it (besides what a study run writes)."""

    def git(*words):
        result = subprocess.run(["git", *words], cwd=root, capture_output=True, text=True, check=False)
        return result.stdout if result.returncode == 0 else None

    commit = (git("rev-parse", "HEAD") or "").strip()
    if not commit:
        raise InputError("is not a git work tree: a published study names the commit of its code", where=root)
    status = git("status", "--porcelain", "--untracked-files=no") or ""
    changed = [line[3:] for line in status.splitlines() if line[3:] not in RUN_FILES]
    return commit, changed


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def publish(root: Path, target: Path, header: str) -> Path:
    """Write ``target`` whole: a temporary folder beside it, renamed into place once complete."""
    target = check_target(root, target)
    out = root / layout.REPORT_OUT
    target.parent.mkdir(parents=True, exist_ok=True)
    short = (
        os.fsdecode(os.fsencode(target.name)[:NAME_ROOM]) if len(os.fsencode(target.name)) > NAME_ROOM else target.name
    )
    partial = Path(tempfile.mkdtemp(prefix=f".{short}.", dir=target.parent))
    try:
        partial.chmod(0o777 & ~_umask())  # mkdtemp makes it private; a published folder is not

        readme = (root / layout.README).read_text()
        (partial / "README.md").write_text(header + readme)
        (partial / "out" / "figures").mkdir(parents=True)
        for file in sorted(out.glob("*")):
            if file.suffix in TABLE_SUFFIXES:
                shutil.copy2(file, partial / "out" / file.name)
        for file in sorted((root / layout.FIGURES).glob("*")):
            if file.suffix in FIGURE_SUFFIXES:
                shutil.copy2(file, partial / "out" / "figures" / file.name)
        if (root / layout.METRICS).exists():
            shutil.copy2(root / layout.METRICS, partial / "metrics.json")
        shutil.copy2(root / "params.yaml", partial / "params.yaml")
        written = sorted(p.relative_to(partial).as_posix() for p in partial.rglob("*") if p.is_file())
        (partial / MARKER).write_text(MANIFEST_HEAD + "\n" + "\n".join(written) + "\n")
        old = None
        if target.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{short}.old.", dir=target.parent))
            target.rename(old)  # onto the empty folder just made: a name nothing else holds
        partial.rename(target)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    except BaseException:
        shutil.rmtree(partial, ignore_errors=True)
        raise
    return target
