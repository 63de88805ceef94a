"""``flyover study`` (run the pipeline with a profile) and ``flyover plan`` (what it will run)."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import threading
from dataclasses import asdict
from pathlib import Path

from flyover.core.errors import InputError
from flyover.core.guarded import EXIT_INPUT, EXIT_INTERRUPTED
from flyover.pipeline import layout
from flyover.pipeline.dvc import project_root

PROFILE_LINE = re.compile(r"^profile:\s*\S+.*$", re.MULTILINE)
ONLY_LINE = re.compile(r"^only:.*$", re.MULTILINE)
ONLY_HELP = (
    "a part of the study: test cases or instances, comma-separated (T1,T2 or TestCase1_1), or "
    "all; written into params.yaml's `only:` line. Parts reuse each other's runs, so the "
    "parts run one after another add up to the whole study"
)


LONG_STUDY_SECONDS = 24 * 3600  # a plan beyond this starts only with --yes


def register(subparsers) -> None:
    study = subparsers.add_parser(
        "study",
        help="run the whole study (dvc repro) with a profile",
        description="Check params.yaml, say what will run, then `dvc repro`. "
        "Only what changed since the last run is redone.",
    )
    study.add_argument(
        "--profile", help="profile of params.yaml to use (written into its `profile:` line); default: the file's"
    )
    study.add_argument("--only", metavar="NAMES", help=ONLY_HELP)
    study.add_argument("--force", action="store_true", help="rerun every stage (cached runs are still reused)")
    study.add_argument("--dry", action="store_true", help="only print the plan and what dvc would run")
    study.add_argument(
        "--recompute-references",
        action="store_true",
        help="compute every reference front instead of taking the published ones (references/; a T5 front "
        "takes about 35 min of CPU)",
    )
    study.add_argument("--yes", action="store_true", help="start a study whose plan says more than a day")
    study.set_defaults(run=run_study)
    plan = subparsers.add_parser(
        "plan",
        help="how many runs a profile makes and roughly how long",
        description="Check params.yaml and estimate the study's runs and time.",
    )
    plan.add_argument("--profile", help="profile to plan (default: params.yaml's)")
    plan.add_argument("--only", metavar="NAMES", help="plan a part of the study: test cases or instances (T1,T2)")
    plan.add_argument("--json", action="store_true", help="print the plan as JSON")
    plan.set_defaults(run=run_plan)


def planned(params, only: str | None, params_file: Path):
    """The plan; an unknown name in ``only`` is located in params.yaml unless --only gave it."""
    from flyover.pipeline.plan import make_plan

    try:
        return make_plan(params)
    except InputError as error:
        raise (error if only is not None else error.at(params_file)) from None


def run_plan(args) -> int:
    from flyover.pipeline.params import load  # here, not at the top: `flyover plan --help` answers at once
    from flyover.pipeline.plan import describe

    root = project_root()
    os.chdir(root)
    params = with_only(load(root / "params.yaml", args.profile), args.only)
    plan = planned(params, args.only, root / "params.yaml")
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
    from flyover.core.io import atomic_path

    text = params_file.read_text()
    updated, count = PROFILE_LINE.subn(f"profile: {profile}", text, count=1)
    if not count:
        updated = f"profile: {profile}\n" + text
    if updated != text:
        with atomic_path(params_file) as partial:
            partial.write_text(updated)
        print(f"flyover study: params.yaml now selects profile {profile}")


def with_only(params, only: str | None):
    """``params`` with the ``--only`` of the command line, if given (checked like the file's)."""
    if only is None:
        return params
    from dataclasses import replace

    from flyover.pipeline.params import parse_only

    try:
        return replace(params, only=parse_only(only))
    except InputError as error:
        raise InputError(f"--only: {error.problem}") from None


def select_only(params_file: Path, only: tuple[str, ...]) -> None:
    """Write ``only: ...`` into params.yaml (atomically), leaving every other line as it is."""
    from flyover.core.io import atomic_path

    text = params_file.read_text()
    line = f"only: [{', '.join(only)}]" if only else "only: all"
    updated, count = ONLY_LINE.subn(line, text, count=1)
    if not count:
        updated = PROFILE_LINE.sub(lambda m: f"{m.group(0)}\n{line}", text, count=1)
    if updated != text:
        with atomic_path(params_file) as partial:
            partial.write_text(updated)
        print(f"flyover study: params.yaml now studies {', '.join(only) if only else 'every instance'}")


def run_study(args) -> int:
    from flyover.pipeline.params import load

    root = project_root()
    os.chdir(root)
    params = with_only(load(root / "params.yaml", args.profile), args.only)  # a bad file stops here
    plan = planned(params, args.only, root / "params.yaml")  # so does an unknown name in only
    if args.dry:
        return _dry_study(args, params, plan, root)
    if plan.total_seconds > LONG_STUDY_SECONDS and not args.yes:
        raise InputError(
            f"the plan says about {plan.total_seconds / 3600:,.0f} h of this machine, more than a day: "
            "check tuning.trials, the seeds and the evaluations in params.yaml, or add --yes to start it"
        )
    from flyover.core.io import locked_folder
    from flyover.pipeline.dvc import check_lock, release_killed_locks
    from flyover.pipeline.plan import describe

    with locked_folder(root / layout.DATA):  # a second study here is refused before it writes anything
        if args.profile:
            select_profile(root / "params.yaml", params.profile)
        if args.only is not None:
            select_only(root / "params.yaml", params.only)
        print(describe(params, plan), flush=True)
        check_lock(root)  # a damaged dvc.lock: its own one line, not dvc's error and a rerun hint
        killed = ", ".join(map(str, release_killed_locks(root)))
        if killed:
            print(f"flyover study: the last run was stopped (process {killed}); going on from its finished work")
        return _repro(args, params, plan)


def _dry_study(args, params, plan, root: Path) -> int:
    """What ``--dry`` prints, changing nothing: the plan, and the stages DVC would run."""
    from flyover.pipeline.dvc import check_lock
    from flyover.pipeline.plan import describe

    print(describe(params, plan), flush=True)
    if params.profile != selected_profile(root / "params.yaml"):
        # a dry run changes nothing, and DVC's own dry run reads the profile params.yaml selects
        print(
            f"flyover study: dry run: params.yaml left as it is (it selects "
            f"{selected_profile(root / 'params.yaml')}); rerun without --dry to switch to {params.profile}"
        )
        return 0
    check_lock(root)
    return _dry_run(args.force)


def _repro(args, params, plan) -> int:
    from flyover.pipeline import progress

    progress.start(params, plan)
    command = [sys.executable, "-m", "dvc", "repro"]
    if args.force:
        command.append("--force")
    env = dict(os.environ, PATH=os.pathsep.join([str(Path(sys.executable).parent), os.environ.get("PATH", "")]))
    returncode, said = 0, False
    if args.recompute_references:  # the reference stage (and the instances it reads) run again first
        from flyover.pipeline.references import RECOMPUTE_REFERENCES

        returncode, said = _run_dvc([*command[:4], "--force", "reference"], dict(env, **{RECOMPUTE_REFERENCES: "1"}))
    if not returncode:
        returncode, said = _run_dvc(command, env)
    if said:  # the stage's own line said what happened
        return returncode
    if returncode:
        print(
            f"flyover study: dvc repro failed (exit {returncode}); rerun to continue where it stopped", file=sys.stderr
        )
        return 1
    print(f"flyover study: report in {layout.README} (tables in {layout.REPORT_OUT}/, figures in {layout.FIGURES}/)")
    return 0


def _dry_run(force: bool) -> int:
    """Name the stages `dvc repro` would run. ``dvc status`` answers from what is on disk, so a
    fresh clone (no stage inputs yet) gets an answer too, where ``dvc repro --dry`` fails."""
    result = subprocess.run([sys.executable, "-m", "dvc", "status", "--json"], capture_output=True, text=True)
    if result.returncode:
        print(f"flyover study: dry run: dvc status failed: {_last_line(result.stderr)}", file=sys.stderr)
        return 1
    changed = list(json.loads(result.stdout or "{}"))
    if force:
        changed = _stage_names()
    print("flyover study: dry run: would run " + (", ".join(changed) if changed else "nothing (all up to date)"))
    return 0


def _stage_names() -> list[str]:
    result = subprocess.run(
        [sys.executable, "-m", "dvc", "stage", "list", "--name-only"], capture_output=True, text=True
    )
    return result.stdout.split()


def _last_line(text: str) -> str:
    from flyover.pipeline.dvc import dvc_problem

    return dvc_problem(text)


def _run_dvc(command, env) -> tuple[int, bool]:
    """(exit status, whether a stage said why in its own line): dvc repro's status, or the status
    of the stage that stopped it when the stage said why (an input it refused: 2, an interrupt:
    130), whose line is then the only one: DVC's "failed to reproduce" line after it is dropped.
    On Ctrl-C (which reaches dvc and its stage too) wait for dvc to finish: the stage stops, and
    dvc records what finished and releases its locks; an interrupt the stage did not say is raised
    (the study says it)."""
    process = subprocess.Popen(command, env=env, stderr=subprocess.PIPE)
    relay = StageErrors(process.stderr, getattr(sys.stderr, "buffer", None) or _TextSink(sys.stderr))
    relay.start()
    try:
        code = process.wait()
    except KeyboardInterrupt:
        try:
            process.wait(timeout=60)
        except subprocess.TimeoutExpired:
            process.kill()
        relay.join(timeout=10)
        if relay.stage_said == EXIT_INTERRUPTED:
            return EXIT_INTERRUPTED, True
        raise
    relay.join(timeout=10)
    if code and relay.stage_said is not None:
        return relay.stage_said, True
    return code, False


class _TextSink:
    """Bytes written to a text stream without a byte buffer (an embedding that replaced stderr)."""

    def __init__(self, stream):
        self.stream = stream

    def write(self, data: bytes) -> None:
        self.stream.write(data.decode(errors="replace"))

    def flush(self) -> None:
        self.stream.flush()


class StageErrors(threading.Thread):
    """Copies DVC's standard error (the stages' progress and messages included) as it comes,
    except DVC's own line about a stage that exited with a status of the project's (2 or 130:
    the stage has said what happened in one line), whose status it keeps in ``stage_said``."""

    FAILED = re.compile(rb"^ERROR: failed to reproduce .*exited with (-?\d+)\s*$")
    PREFIX = b"ERROR: failed to reproduce"

    def __init__(self, source, sink):
        super().__init__(daemon=True)
        self.source, self.sink = source, sink
        self.stage_said: int | None = None

    def run(self) -> None:
        pending = b""
        for chunk in iter(lambda: os.read(self.source.fileno(), 65536), b""):
            pending = self._lines(pending + chunk)
        if pending:
            self._write(pending)

    def _lines(self, text: bytes) -> bytes:
        """Write the complete lines of ``text`` (but the one dropped) and what cannot begin DVC's
        line (a progress bar's update); return what is held back."""
        *lines, rest = text.split(b"\n")
        for line in lines:
            said = self.FAILED.match(line)
            if said and int(said.group(1)) in (EXIT_INPUT, EXIT_INTERRUPTED):
                self.stage_said = int(said.group(1))
                continue
            self._write(line + b"\n")
        if rest and not (rest.startswith(self.PREFIX) or self.PREFIX.startswith(rest)):
            self._write(rest)
            return b""
        return rest

    def _write(self, data: bytes) -> None:
        try:
            self.sink.write(data)
            self.sink.flush()
        except (OSError, ValueError):  # the terminal went away: the study goes on
            pass
