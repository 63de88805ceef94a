"""``flyover study`` (run the pipeline with a profile) and ``flyover plan`` (what it will run)."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from dataclasses import asdict
from pathlib import Path

from flyover.errors import InputError
from flyover.pipeline import layout

PROFILE_LINE = re.compile(r"^profile:\s*\S+.*$", re.MULTILINE)


def register(subparsers) -> None:
    study = subparsers.add_parser("study", help="run the whole study (dvc repro) with a profile",
                                  description="Check params.yaml, say what will run, then `dvc repro`. "
                                              "Only what changed since the last run is redone.")
    study.add_argument("--profile", help="profile of params.yaml to use (written into its "
                                         "`profile:` line); default: the file's")
    study.add_argument("--force", action="store_true", help="rerun every stage (cached runs are still reused)")
    study.add_argument("--dry", action="store_true", help="only print the plan and what dvc would run")
    study.set_defaults(run=run_study)
    plan = subparsers.add_parser("plan", help="how many runs a profile makes and roughly how long",
                                 description="Check params.yaml and estimate the study's runs and time.")
    plan.add_argument("--profile", help="profile to plan (default: params.yaml's)")
    plan.add_argument("--json", action="store_true", help="print the plan as JSON")
    plan.set_defaults(run=run_plan)


def project_root() -> Path:
    """The folder holding dvc.yaml and params.yaml: the current one or a parent."""
    here = Path.cwd()
    for folder in (here, *here.parents):
        if (folder / "dvc.yaml").exists() and (folder / "params.yaml").exists():
            return folder
    raise InputError("no dvc.yaml and params.yaml here or above: run inside the flyover repository")


def run_plan(args) -> int:
    from flyover.pipeline.params import load  # here, not at the top: `flyover plan --help` answers at once
    from flyover.pipeline.plan import describe, make_plan

    root = project_root()
    os.chdir(root)
    params = load(root / "params.yaml", args.profile)
    plan = make_plan(params)
    if args.json:
        out = asdict(plan)
        out["total_seconds"] = plan.total_seconds
        print(json.dumps(out, indent=1))
    else:
        print(describe(params, plan))
    return 0


def selected_profile(params_file: Path) -> str | None:
    match = PROFILE_LINE.search(params_file.read_text())
    return match.group(0).split(":", 1)[1].split("#", 1)[0].strip() if match else None


def select_profile(params_file: Path, profile: str) -> None:
    """Write ``profile: NAME`` into params.yaml (atomically), leaving every other line as it is."""
    from flyover.io import atomic_path

    text = params_file.read_text()
    updated, count = PROFILE_LINE.subn(f"profile: {profile}", text, count=1)
    if not count:
        updated = f"profile: {profile}\n" + text
    if updated != text:
        with atomic_path(params_file) as partial:
            partial.write_text(updated)
        print(f"flyover study: params.yaml now selects profile {profile}")


def run_study(args) -> int:
    from flyover.pipeline.params import load
    from flyover.pipeline.plan import describe, make_plan

    root = project_root()
    os.chdir(root)
    params = load(root / "params.yaml", args.profile)  # a bad file stops here, before any work
    if args.profile and not args.dry:
        select_profile(root / "params.yaml", params.profile)
    print(describe(params, make_plan(params)), flush=True)
    if args.dry and params.profile != selected_profile(root / "params.yaml"):
        # a dry run changes nothing, and DVC's own dry run reads the profile params.yaml selects
        print(f"flyover study: dry run: params.yaml left as it is (it selects "
              f"{selected_profile(root / 'params.yaml')}); rerun without --dry to switch to {params.profile}")
        return 0
    command = [sys.executable, "-m", "dvc", "repro"]
    if args.force:
        command.append("--force")
    if args.dry:
        command.append("--dry")
    env = dict(os.environ, PATH=os.pathsep.join([str(Path(sys.executable).parent), os.environ.get("PATH", "")]))
    returncode = _run_dvc(command, env)
    if returncode:
        print(f"flyover study: dvc repro failed (exit {returncode}); rerun to continue "
              "where it stopped", file=sys.stderr)
        return 1
    if not args.dry:
        print(f"flyover study: report in {layout.README} (tables in {layout.REPORT_OUT}/, figures in "
              f"{layout.FIGURES}/)")
    return 0


def _run_dvc(command, env) -> int:
    """dvc repro's exit status. On Ctrl-C (which reaches dvc and its stage too) wait for dvc to
    finish: the stage stops, and dvc records what finished and releases its locks."""
    process = subprocess.Popen(command, env=env)
    try:
        return process.wait()
    except KeyboardInterrupt:
        try:
            process.wait(timeout=60)
        except subprocess.TimeoutExpired:
            process.kill()
        raise
