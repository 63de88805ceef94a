"""Replay of the reliability audit of issue 31 on the tiny profile, as a new user would run it.

A base state is made once (a copy of this clone after `flyover study --profile tiny`); each case
damages a fresh copy of it (links planted at cached files, edited numbers, cut files, signals,
plans that do not stop), runs the flyover CLI of this clone there, and checks what it printed,
whether the first rerun healed (exit 0, Table I and II CSVs equal to the base's) and whether any
file outside the copy changed (the planted links' targets, the base state, this clone's tree).

    taskset -c 1 .venv/bin/python benchmarks/replay_reliability.py [--base DIR] [--only NAME] [--work DIR]

One Markdown table row per case is printed; the cases that did not behave as expected are listed
after the table with their output.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BIN = ROOT / ".venv" / "bin"
FLYOVER = BIN / "flyover"
PYTHON = BIN / "python"
ENV = dict(os.environ, OMP_NUM_THREADS="1", PATH=f"{BIN}{os.pathsep}{os.environ.get('PATH', '')}")
TABLES = ("results/out/table1.csv", "results/out/table2.csv")
ALG = "nsga2"  # the algorithm whose files the cases damage

# lines every study prints; what is left is what a case made flyover say
ROUTINE = re.compile(
    r"^(Running stage|> python -m|Updating lock file|Generating lock file|To track the changes|\s*git add|"
    r"To enable auto staging|\s*dvc config core.autostage|Use `dvc push`|profile tiny:|  reference fronts:|"
    r"  tuning:|  evaluation:|  report |  total from nothing|study \d+/\d+ runs|\w+(@\w+)?: done in|"
    r"instances: +\d+x\d+|reference: +\d+x\d+|tune@\w+: \d+x\d+ \(.*\): \d+ trials|evaluate@\w+: \d+ runs|"
    r"report: \d+ instances|flyover study: report in|Stage '.*' didn't change, skipping|"
    r"Data and pipelines are up to date|flyover study: params.yaml now selects|\s*$)"
)
NOISE = re.compile(r"Traceback|np\.(float|int)\d*\(|leaked semlock|leaked (file|folder)|had been killed|Auto removed")


@dataclass
class Result:
    rc: int | None
    out: str = ""
    err: str = ""

    @property
    def said(self) -> list[str]:
        """What flyover said beyond a study's routine lines."""
        return [line for line in (self.out + self.err).splitlines() if not ROUTINE.match(line)]

    @property
    def noise(self) -> list[str]:
        return [line for line in (self.out + self.err).splitlines() if NOISE.search(line)]


@dataclass
class Row:
    case: str
    done: str
    result: Result | None = None
    healed: str = "n/a"
    outside: str = "no"
    problems: list[str] = field(default_factory=list)
    note: str = ""

    def outcome(self) -> str:
        if self.result is None:
            return self.note or "not run"
        said = self.result.said
        lines = "; ".join(f"`{_short(line)}`" for line in said[:3]) or "(nothing beyond the routine lines)"
        more = f" (+{len(said) - 3} lines)" if len(said) > 3 else ""
        return f"exit {self.result.rc}: {lines}{more}" + (f" [{self.note}]" if self.note else "")


def _short(line: str, width: int = 220) -> str:
    line = line.replace("|", "\\|").replace("`", "'")
    return line if len(line) <= width else line[: width - 3] + "..."


# ---- running flyover ------------------------------------------------------------------------------


def fly(copy: Path, *args: str, timeout: float = 900, memory: int | None = None) -> Result:
    """`flyover ARGS` in COPY; ``memory`` bounds its address space (bytes), so that a case that is
    not refused cannot take the machine's memory."""

    def bound():
        if memory:
            import resource

            resource.setrlimit(resource.RLIMIT_AS, (memory, memory))

    try:
        done = subprocess.run(
            [str(FLYOVER), *args],
            cwd=copy,
            env=ENV,
            capture_output=True,
            text=True,
            timeout=timeout,
            start_new_session=True,
            preexec_fn=bound,
        )
    except subprocess.TimeoutExpired as expired:
        return Result(None, _text(expired.stdout), _text(expired.stderr) + f"\n(timed out after {timeout} s)")
    return Result(done.returncode, done.stdout, done.stderr)


def _text(data) -> str:
    return data.decode(errors="replace") if isinstance(data, bytes) else (data or "")


def study(copy: Path, *extra: str, timeout: float = 900) -> Result:
    return fly(copy, "study", "--profile", "tiny", *extra, timeout=timeout)


class Background:
    """`flyover ARGS` in its own process group, its output collected in files, signalled on cue."""

    def __init__(self, copy: Path, *args: str):
        self.log = Path(tempfile.mkdtemp(prefix="replay-bg-"))
        self.out, self.err = (self.log / "out").open("w"), (self.log / "err").open("w")
        self.process = subprocess.Popen(
            [str(FLYOVER), *args], cwd=copy, env=ENV, stdout=self.out, stderr=self.err, start_new_session=True
        )

    def text(self) -> str:
        return (self.log / "out").read_text() + (self.log / "err").read_text()

    def wait_for(self, words: str, timeout: float = 300) -> bool:
        end = time.monotonic() + timeout
        while time.monotonic() < end and self.process.poll() is None:
            if words in self.text():
                return True
            time.sleep(0.1)
        return words in self.text()

    def signal(self, number: int, group: bool = True) -> None:
        if self.process.poll() is None:
            (os.killpg if group else os.kill)(self.process.pid, number)

    def finish(self, timeout: float = 300) -> Result:
        try:
            rc = self.process.wait(timeout)
        except subprocess.TimeoutExpired:
            os.killpg(self.process.pid, signal.SIGKILL)
            rc = self.process.wait()
        self.out.close(), self.err.close()
        result = Result(rc, (self.log / "out").read_text(), (self.log / "err").read_text())
        shutil.rmtree(self.log, ignore_errors=True)
        return result


def stage_pid(group: int, stage: str) -> int | None:
    """The pid of the process of the group running `flyover.pipeline.stages.STAGE`."""
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit():
            continue
        try:
            if os.getpgid(int(proc.name)) != group:
                continue
            words = (proc / "cmdline").read_bytes().split(b"\0")
        except (OSError, ProcessLookupError):
            continue
        if f"flyover.pipeline.stages.{stage}".encode() in words:
            return int(proc.name)
    return None


# ---- the copies, their files and the outside ----------------------------------------------------------


class Replay:
    def __init__(self, base: Path, work: Path):
        self.base, self.work = base, work
        self.outside = work / "outside"  # outside every copy
        self.tables = tables(base)
        self.watch_base = digest_tree(base)

    def copy(self, name: str) -> Path:
        target = self.work / name
        shutil.rmtree(target, ignore_errors=True)
        subprocess.run(["cp", "-a", str(self.base), str(target)], check=True)
        return target

    def victim(self, name: str, content: str = "a file outside the repository\n") -> Path:
        folder = self.outside / name
        shutil.rmtree(folder, ignore_errors=True)
        folder.mkdir(parents=True)
        file = folder / "victim.txt"
        file.write_text(content)
        return file

    def healed(self, copy: Path, result: Result) -> str:
        if result.rc != 0:
            return f"no (exit {result.rc})"
        return "yes" if tables(copy) == self.tables else "no (tables differ)"

    def outside_changed(self, victims: dict[Path, str] | None = None) -> str:
        changed = [str(v) for v, content in (victims or {}).items() if not v.exists() or v.read_text() != content]
        if digest_tree(self.base) != self.watch_base:
            changed.append(f"base state {self.base}")
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT, capture_output=True, text=True
        ).stdout.strip()
        if dirty:
            changed.append(f"clone {ROOT}: {dirty.splitlines()[0]}")
        return "YES: " + ", ".join(changed) if changed else "no"


def tables(folder: Path) -> dict[str, str | None]:
    return {t: (folder / t).read_text() if (folder / t).is_file() else None for t in TABLES}


def digest_tree(folder: Path) -> str:
    digest = hashlib.sha256()
    for path in sorted(folder.rglob("*")):
        if ".git" in path.parts or "__pycache__" in path.parts:
            continue
        digest.update(str(path.relative_to(folder)).encode())
        if path.is_symlink():
            digest.update(os.readlink(path).encode())
        elif path.is_file():
            digest.update(path.read_bytes())
    return digest.hexdigest()


def run_folder(copy: Path, operators: str = "paper") -> Path:
    pattern = "12x12-flyover-*" if operators == "flyover" else "12x12-*"
    (folder,) = [
        p
        for p in (copy / "data/cache/tuning" / ALG).glob(pattern)
        if p.is_dir() and (operators == "flyover") == ("-flyover-" in p.name)
    ]
    return folder


def shared_box(copy: Path) -> Path:
    (file,) = (copy / "data/cache/tuning" / ALG).glob("12x12-box-*.json")
    return file


def reference_entry(copy: Path) -> Path:
    (file,) = (copy / "data/cache/reference").glob("*.json")
    return file


def run_file(copy: Path, variant: str = "tuned", seed: int = 0) -> Path:
    (file,) = (copy / "data/runs" / ALG).glob(f"*/{variant}-s{seed}.json")
    return file


def smac_file(copy: Path, name: str) -> Path:
    (file,) = run_folder(copy).glob(f"smac/*/{name}")
    return file


def edit_json(file: Path, change) -> None:
    data = json.loads(file.read_text())
    change(data)
    file.write_text(json.dumps(data, indent=1))


def incumbent(copy: Path) -> dict:
    return json.loads((copy / "data/tuning" / ALG / "12x12.json").read_text())["incumbent"]


def set_tiny(copy: Path, section: str, key: str, value: str) -> None:
    """Set `key: value` in the tiny profile's `section:` of params.yaml (its line replaced, or added)."""
    params = copy / "params.yaml"
    lines = params.read_text().split("\n")
    tiny = lines.index("  tiny:")
    at = next(i for i in range(tiny + 1, len(lines)) if lines[i].startswith(f"    {section}:"))
    if lines[at].rstrip().endswith("{}"):  # `reference: {}`
        lines[at : at + 1] = [f"    {section}:", f"      {key}: {value}"]
    else:
        end = next((i for i in range(at + 1, len(lines)) if not lines[i].startswith("      ")), len(lines))
        mine = [i for i in range(at + 1, end) if lines[i].strip().startswith(f"{key}:")]
        if mine:
            lines[mine[0]] = f"      {key}: {value}"
        else:
            lines.insert(at + 1, f"      {key}: {value}")
    params.write_text("\n".join(lines))


def expect(row: Row, *, rc=(0,), lines: int | None = 1, words: str | None = None, healed: bool = True) -> Row:
    """Record how the row departs from what docs/reliability.md says it does."""
    result = row.result
    if result is not None:
        if result.rc not in rc:
            row.problems.append(f"exit {result.rc}, expected {'/'.join(map(str, rc))}")
        if result.noise:
            row.problems.append(f"noise: {result.noise[:3]}")
        if lines is not None and len(result.said) > lines:
            row.problems.append(f"{len(result.said)} lines beyond the routine ones, expected at most {lines}")
        if words and not re.search(words, result.out + result.err):
            row.problems.append(f"no line matching {words!r}")
    if healed and row.healed != "yes":
        row.problems.append(f"healed: {row.healed}")
    if row.outside != "no":
        row.problems.append(f"outside changed: {row.outside}")
    return row


LINK_WORDS = "a symbolic link"  # its writer: "...: replaced by the file"; its reader: "(not followed: ...)"


# ---- 1. links -------------------------------------------------------------------------------------


def _link_case(r: Replay, name: str, pick, prepare=None, target=None) -> Row:
    copy = r.copy(name)
    file = pick(copy)
    victim = target(copy, file) if target else r.victim(name)
    kept = victim.read_text()
    file.unlink()
    file.symlink_to(victim if not target else os.path.relpath(victim, file.parent))
    if prepare:
        prepare(copy)
    row = Row(name, f"{file.relative_to(copy)} -> {'sibling' if target else 'outside file'}; flyover study")
    row.result = study(copy)
    row.healed = r.healed(copy, row.result)
    row.outside = r.outside_changed({victim: kept} if not target else {})
    if target and victim.read_text() != kept:
        row.outside = f"YES: the sibling {victim.name} changed"
    if file.is_symlink():
        row.problems.append("the link is still there")
    return expect(row, words=LINK_WORDS)


def link_tuned(r):
    return _link_case(r, "link_tuned", lambda c: run_folder(c) / "TUNED.json")


def link_runhistory(r):
    # TUNED.json removed too, so the tuning reads and writes its SMAC3 folder again
    return _link_case(
        r,
        "link_runhistory",
        lambda c: smac_file(c, "runhistory.json"),
        prepare=lambda c: (run_folder(c) / "TUNED.json").unlink(),
    )


def link_reference(r):
    return _link_case(r, "link_reference", reference_entry)


def link_box(r):
    return _link_case(r, "link_box", shared_box)


def link_box_reread(r):
    # the run folder removed, so the tuning starts from the shared box (a cached tuning, even
    # without its TUNED.json, reads its own copy of the box only)
    return _link_case(r, "link_box_reread", shared_box, prepare=lambda c: shutil.rmtree(run_folder(c)))


def link_run(r):
    return _link_case(r, "link_run", run_file)


def link_run_sibling(r):
    return _link_case(r, "link_run_sibling", run_file, target=lambda c, f: f.with_name("tuned-s1.json"))


def publish_twice(r):
    copy = r.copy("publish_twice")
    folder = r.outside / "publish_twice" / "published"
    shutil.rmtree(folder.parent, ignore_errors=True)
    folder.parent.mkdir(parents=True)
    first = fly(copy, "publish", str(folder))
    row = Row("publish_twice", "flyover publish DIR; add thesis.tex, out/notes.md; flyover publish DIR")
    if first.rc != 0:
        row.result, row.note = first, "the first publish failed"
        return expect(row, healed=False)
    (folder / "thesis.tex").write_text("my thesis\n")
    (folder / "out").mkdir(exist_ok=True)
    (folder / "out/notes.md").write_text("my notes\n")
    row.result = fly(copy, "publish", str(folder))
    kept = (folder / "thesis.tex").is_file() and (folder / "out/notes.md").is_file()
    row.outside = r.outside_changed({folder / "thesis.tex": "my thesis\n", folder / "out/notes.md": "my notes\n"})
    if not kept:
        row.problems.append("the user's files were removed")
    return expect(row, rc=(2,), words="thesis.tex|notes.md", healed=False)


def dataset_out(r):
    rows = []
    for out in ("/", "solvers"):
        copy = r.copy("dataset_out")
        before_root = sorted(os.listdir("/"))
        before = digest_tree(copy)
        row = Row(f"dataset_out {out}", f"flyover instances dataset --out {out}")
        row.result = fly(copy, "instances", "dataset", "--out", out, timeout=300)
        wrote = sorted(os.listdir("/")) != before_root or digest_tree(copy) != before
        row.outside = r.outside_changed()
        if wrote:
            row.problems.append("files were written")
        rows.append(expect(row, rc=(2,), healed=False))
    return rows


# ---- 2. cached numbers ------------------------------------------------------------------------------


def _damage_case(r: Replay, name: str, done: str, damage, words: str | None = "damaged", check=None) -> Row:
    copy = r.copy(name)
    damage(copy)
    row = Row(name, done + "; flyover study")
    row.result = study(copy)
    row.healed = r.healed(copy, row.result)
    row.outside = r.outside_changed()
    if check:
        check(copy, row)
    return expect(row, words=words)


def _same_incumbent(r: Replay):
    def check(copy, row):
        if incumbent(copy) != incumbent(r.base):
            row.problems.append(f"incumbent {incumbent(copy)} is not the base's {incumbent(r.base)}")
        default = json.loads((r.base / "data/tuning" / ALG / "12x12.json").read_text()).get("default")
        if default == incumbent(r.base):
            row.note = "the base's incumbent is the default: this case cannot tell the two apart"

    return check


def empty_runhistory(r):
    def damage(copy):
        (run_folder(copy) / "TUNED.json").unlink()  # read the run folder again
        smac_file(copy, "runhistory.json").write_text("")

    return _damage_case(
        r,
        "empty_runhistory",
        "TUNED.json removed, runhistory.json emptied (intensifier kept)",
        damage,
        words=None,
        check=_same_incumbent(r),
    )


def _box_nadir(value, where=shared_box, then=None):
    def damage(copy):
        def change(box):
            (entry,) = box["instances"].values()
            entry["nadir"][0] = value(entry["nadir"][0])

        edit_json(where(copy), change)
        if then:
            then(copy)

    return damage


def _drop_run_folder(copy):
    shutil.rmtree(run_folder(copy))  # a tuning from nothing, which reads the shared box


def _drop_tuned(copy):
    (run_folder(copy) / "TUNED.json").unlink()  # the run folder read again


def box_nadir(r):
    return _damage_case(r, "box_nadir", "shared box nadir[0] x 1.5", _box_nadir(lambda x: x * 1.5))


def box_nadir_nan(r):
    return _damage_case(r, "box_nadir_nan", "shared box nadir[0] = NaN", _box_nadir(lambda x: math.nan))


def box_nadir_reread(r):
    return _damage_case(
        r,
        "box_nadir_reread",
        "shared box nadir[0] x 1.5, the run folder removed",
        _box_nadir(lambda x: x * 1.5, then=_drop_run_folder),
    )


def box_nadir_nan_reread(r):
    return _damage_case(
        r,
        "box_nadir_nan_reread",
        "shared box nadir[0] = NaN, the run folder removed",
        _box_nadir(lambda x: math.nan, then=_drop_run_folder),
    )


def box_copy_nadir(r):
    return _damage_case(
        r,
        "box_copy_nadir",
        "run folder's tuning-box.json nadir[0] x 1.5, TUNED.json removed",
        _box_nadir(lambda x: x * 1.5, where=lambda c: run_folder(c) / "tuning-box.json", then=_drop_tuned),
    )


def tuned_incumbent(r):
    def damage(copy):
        edit_json(
            run_folder(copy) / "TUNED.json", lambda t: t["incumbent"].update(pop_size=t["incumbent"]["pop_size"] + 1)
        )

    return _damage_case(r, "tuned_incumbent", "TUNED.json incumbent pop_size + 1", damage, check=_same_incumbent(r))


def reference_nadir(r):
    def damage(copy):
        edit_json(
            reference_entry(copy),
            lambda e: e["entry"].update(payoff_nadir=[x * 1.1 for x in e["entry"]["payoff_nadir"]]),
        )

    return _damage_case(r, "reference_nadir", "reference cache payoff_nadir x 1.1", damage)


def reference_not_exact(r):
    def damage(copy):
        edit_json(reference_entry(copy), lambda e: e["entry"].update(exact=False) or e["front"].update(exact=False))

    return _damage_case(r, "reference_not_exact", "reference cache exact: false", damage)


def run_evaluations(r):
    def damage(copy):
        edit_json(run_file(copy), lambda run: run.update(evaluations=run["evaluations"] - 100))

    return _damage_case(r, "run_evaluations", "run file evaluations - 100", damage)


def mac_over_random(r):
    """The tiny profile tunes with mac only: a copy adds the random configurator (one more tuning
    per algorithm and operator set), then the MAC tuning's TUNED.json is copied over the random one's."""
    copy = r.copy("mac_over_random")
    set_tiny(copy, "tuning", "configurators", "[mac, random]")
    row = Row(
        "mac_over_random", "tiny + configurators [mac, random]; mac TUNED.json copied over random's; flyover study"
    )
    made = study(copy)
    if made.rc != 0:
        row.result, row.note = made, "the study with the random configurator failed"
        return expect(row, healed=False)
    want = tables(copy)
    folders = [p for p in (copy / "data/cache/tuning" / ALG).iterdir() if p.is_dir() and "-flyover-" not in p.name]
    settings = {p: json.loads((p / "settings.json").read_text()).get("configurator", "mac") for p in folders}
    mac = next((p for p, c in settings.items() if c == "mac"), None)
    random = next((p for p, c in settings.items() if c == "random"), None)
    if not (mac and random):
        row.note = f"run folders not told apart by their settings: {settings}"
        return row
    shutil.copyfile(mac / "TUNED.json", random / "TUNED.json")
    row.result = study(copy)
    row.healed = "yes" if row.result.rc == 0 and tables(copy) == want else f"no (exit {row.result.rc} or tables differ)"
    row.outside = r.outside_changed()
    return expect(row, words="damaged")


# ---- 3. states that block --------------------------------------------------------------------------


def _trajectory(copy) -> Path:
    (run_folder(copy) / "TUNED.json").unlink()  # read the run folder again
    return smac_file(copy, "trajectory.jsonl")


def trajectory_cut(r):
    def damage(copy):
        file = _trajectory(copy)
        text = file.read_text()
        last = text.rstrip("\n").rsplit("\n", 1)[-1]
        file.write_text(text[: len(text.rstrip("\n")) - len(last) // 2])

    return _damage_case(
        r, "trajectory_cut", "TUNED.json removed, trajectory.jsonl's last line cut in half", damage, words=None
    )


def trajectory_malformed(r):
    def damage(copy):
        file = _trajectory(copy)
        lines = file.read_text().splitlines()
        lines[0] = lines[0].replace('"hv_ratio": ', '"hv_ratio": "x', 1).replace(', "igd_plus"', '", "igd_plus"', 1)
        file.write_text("\n".join(lines) + "\n")

    return _damage_case(
        r,
        "trajectory_malformed",
        "TUNED.json removed, trajectory.jsonl line 1 hv_ratio a string",
        damage,
        words="trajectory.jsonl",
    )


def box_copy_damaged(r):
    def damage(copy):
        file = run_folder(copy) / "tuning-box.json"
        file.write_text(file.read_text()[:200])

    return _damage_case(r, "box_copy_damaged", "run folder's tuning-box.json cut to 200 characters", damage)


def settings_edited(r):
    def damage(copy):
        folder = run_folder(copy)
        (folder / "TUNED.json").unlink()
        edit_json(folder / "settings.json", lambda s: s.update(trials=s["trials"] + 1))

    return _damage_case(
        r, "settings_edited", "TUNED.json removed, settings.json trials + 1", damage, check=_same_incumbent(r)
    )


def intensifier_cut(r):
    def damage(copy):
        (run_folder(copy) / "TUNED.json").unlink()
        file = smac_file(copy, "intensifier.json")
        file.write_text(file.read_text()[:40])

    return _damage_case(
        r,
        "intensifier_cut",
        "TUNED.json removed, intensifier.json cut to 40 characters",
        damage,
        words=None,
        check=_same_incumbent(r),
    )


def report_refuses(r):
    """A run file edited after its stage (its energy x 1.01, the stage's lock entry committed as if
    it had run): the report stage refuses it in one line, the previous report stays, and the
    next `flyover study` reruns the evaluate stage and heals."""
    copy = r.copy("report_refuses")
    edit_json(run_file(copy), lambda run: run["solutions"][0].update(energy=run["solutions"][0]["energy"] * 1.01))
    subprocess.run(
        [str(PYTHON), "-m", "dvc", "commit", "-f", "-q", f"evaluate@{ALG}"], cwd=copy, env=ENV, capture_output=True
    )
    previous = {p: p.read_bytes() for p in (copy / "results").rglob("*") if p.is_file()}
    row = Row("report_refuses", "run file energy x 1.01, `dvc commit evaluate@nsga2`; flyover study; flyover study")
    row.result = study(copy)
    after = {p: p.read_bytes() for p in (copy / "results").rglob("*") if p.is_file()}
    if after != previous:
        row.problems.append("the previous report changed")
    second = study(copy)
    row.healed = r.healed(copy, second)
    row.note = f"the second study said: {second.said[:2]}"
    row.outside = r.outside_changed()
    return expect(row, rc=(1, 2), words="made again")


def report_sigint(r):
    rows = []
    for delay in (1.0, 3.0, 6.0):
        copy = r.copy("report_sigint")
        with (copy / "reports/figures.py").open("a") as code:
            code.write("\n# replay: the report stage's code changed\n")  # only the report stage reruns
        previous = {p.relative_to(copy): p.read_bytes() for p in (copy / "results").rglob("*") if p.is_file()}
        row = Row(
            f"report_sigint {delay:g}s", f"SIGINT to the group {delay:g} s into the report stage of flyover study"
        )
        job = Background(copy, "study", "--profile", "tiny")
        job.wait_for("Running stage 'report'")
        time.sleep(delay)
        job.signal(signal.SIGINT)
        row.result = job.finish()
        after = {p.relative_to(copy): p.read_bytes() for p in (copy / "results").rglob("*") if p.is_file()}
        if row.result.rc == 0:
            row.note = "the report finished before the signal"
        elif after != previous:
            missing = sorted(str(p) for p in set(previous) - set(after))
            changed = sorted(str(p) for p in previous if p in after and after[p] != previous[p])
            row.problems.append(f"results/ is not the previous report: missing {missing[:3]}, changed {changed[:3]}")
        row.healed = r.healed(copy, study(copy))
        row.outside = r.outside_changed()
        rows.append(expect(row, rc=(0, 130)))
    return rows


def report_kill(r):
    """SIGKILL of the whole study 3 s into the report stage: nothing could put the previous report
    back then; the next `flyover study` does, before anything else, and writes the new one."""
    copy = r.copy("report_kill")
    with (copy / "reports/figures.py").open("a") as code:
        code.write("\n# replay: the report stage's code changed\n")
    row = Row("report_kill", "SIGKILL to the group 3 s into the report stage; flyover study")
    job = Background(copy, "study", "--profile", "tiny")
    job.wait_for("Running stage 'report'")
    time.sleep(3)
    job.signal(signal.SIGKILL)
    job.finish()
    left = "results/README.md there" if (copy / "results/README.md").is_file() else "results/README.md gone"
    row.result = study(copy)
    row.healed = r.healed(copy, row.result)
    row.note = f"after the kill: {left}; after the rerun: " + (
        "results/README.md there" if (copy / "results/README.md").is_file() else "results/README.md gone"
    )
    row.outside = r.outside_changed()
    return expect(row, lines=1)


# ---- 4. noise --------------------------------------------------------------------------------------------


def _retune(copy: Path) -> None:
    shutil.rmtree(copy / "data/cache/tuning" / ALG)  # tune@nsga2 runs from nothing (about 25 s)


def tune_sigint(r):
    rows = []
    for delay in (0.5, 3.0, 8.0, 15.0):
        copy = r.copy("tune_sigint")
        _retune(copy)
        row = Row(
            f"tune_sigint {delay:g}s", f"tunings of {ALG} removed; SIGINT to the group {delay:g} s into tune@{ALG}"
        )
        job = Background(copy, "study", "--profile", "tiny")
        job.wait_for(f"Running stage 'tune@{ALG}'")
        time.sleep(delay)
        job.signal(signal.SIGINT)
        row.result = job.finish()
        rerun = study(copy)
        row.healed = r.healed(copy, rerun)
        row.note = f"the rerun said: {rerun.said[:2]}" if rerun.said else ""
        row.outside = r.outside_changed()
        rows.append(expect(row, rc=(130,), words="interrupt"))
    return rows


def _kill_case(r: Replay, name: str, stage: str, prepare, after: str, delay: float, whole_group: bool) -> Row:
    copy = r.copy(name)
    prepare(copy)
    who = "the group" if whole_group else "the stage process"
    row = Row(name, f"SIGKILL to {who} {delay:g} s after `{after}`; flyover study")
    job = Background(copy, "study", "--profile", "tiny")
    job.wait_for(after)
    time.sleep(delay)
    if whole_group:
        job.signal(signal.SIGKILL)
    else:
        pid = stage_pid(job.process.pid, stage)
        if pid:
            os.kill(pid, signal.SIGKILL)
        else:
            row.note = "the stage process was not found"
    killed = job.finish()
    time.sleep(2)  # what the killed workers leave behind
    row.result = study(copy)
    row.healed = r.healed(copy, row.result)
    row.outside = r.outside_changed()
    row.note = (row.note + f"; the killed run: exit {killed.rc}, noise {killed.noise[:2]}").strip("; ")
    return expect(row, lines=1)


def kill_tune_group(r):
    return _kill_case(r, "kill_tune_group", "tune", _retune, f"Running stage 'tune@{ALG}'", 8.0, True)


def kill_evaluate_stage(r):
    def prepare(copy):
        shutil.rmtree(copy / "data/runs" / ALG)

    return _kill_case(r, "kill_evaluate_stage", "evaluate", prepare, f"evaluate@{ALG}: 8 runs", 1.0, False)


def kill_evaluate_group(r):
    def prepare(copy):
        shutil.rmtree(copy / "data/runs" / ALG)

    return _kill_case(r, "kill_evaluate_group", "evaluate", prepare, f"evaluate@{ALG}: 8 runs", 1.0, True)


# ---- 5. two studies ------------------------------------------------------------------------------------


def two_studies(r):
    copy = r.copy("two_studies")
    _retune(copy)
    row = Row("two_studies", f"flyover study running (tune@{ALG}, then stopped with SIGSTOP); a second flyover study")
    first = Background(copy, "study", "--profile", "tiny")
    first.wait_for(f"Running stage 'tune@{ALG}'")
    time.sleep(2)
    first.signal(signal.SIGSTOP)  # the first holds data/ and writes nothing meanwhile
    progress = copy / "data/progress.json"
    before = progress.read_bytes() if progress.exists() else None
    row.result = study(copy, timeout=120)
    now = progress.read_bytes() if progress.exists() else None
    first.signal(signal.SIGCONT)
    finished = first.finish()
    if now != before:
        row.problems.append("data/progress.json changed")
    row.healed = r.healed(copy, finished)
    row.note = "healed: the first study, let go on"
    row.outside = r.outside_changed()
    return expect(row, rc=(2,), words="in use")


# ---- 6. plans -----------------------------------------------------------------------------------------


def _plan_case(r: Replay, name: str, done: str, edit, rc=(2,), words=None, healed=False, timeout=120) -> Row:
    copy = r.copy(name)
    edit(copy)
    row = Row(name, done + "; flyover study --profile tiny")
    row.result = study(copy, timeout=timeout)
    if healed:
        row.healed = r.healed(copy, row.result)
    row.outside = r.outside_changed()
    return expect(row, rc=rc, words=words, healed=healed)


def plan_seeds(r):
    return _plan_case(
        r, "plan_seeds", "tiny tuning.seeds: 100000000", lambda c: set_tiny(c, "tuning", "seeds", "100000000")
    )


def plan_trials(r):
    return _plan_case(
        r,
        "plan_trials",
        "tiny tuning.trials: 1000000000",
        lambda c: set_tiny(c, "tuning", "trials", "1000000000"),
        words="--yes|at most|bound",
    )


def plan_long(r):
    """Within the bounds, a plan beyond a day: refused without --yes."""

    def edit(copy):
        set_tiny(copy, "tuning", "trials", "100000")
        set_tiny(copy, "tuning", "evaluations", "100000")

    return _plan_case(
        r, "plan_long", "tiny tuning.trials: 100000, evaluations: 100000 (no --yes)", edit, words="--yes", timeout=120
    )


def plan_duplicate_key(r):
    return _plan_case(
        r,
        "plan_duplicate_key",
        "params.yaml: a second top-level `algorithms:` line",
        lambda c: (c / "params.yaml").open("a").write("algorithms: [nsga2]\n"),
        words="line",
    )


def plan_n_jobs(r):
    def edit(copy):
        set_tiny(copy, "evaluation", "n_jobs", "1000")
        shutil.rmtree(copy / "data/runs" / ALG)

    row = _plan_case(
        r,
        "plan_n_jobs",
        f"tiny evaluation.n_jobs: 1000, runs of {ALG} removed",
        edit,
        rc=(0, 2),
        words="n_jobs|workers",
        timeout=600,
    )
    workers = re.findall(r"on (\d+) workers", row.result.out) if row.result else []
    row.note = f"workers said: {sorted(set(workers))}"
    if any(int(w) > os.cpu_count() for w in workers):
        row.problems.append(f"more workers than cores: {workers}")
    row.problems = [p for p in row.problems if not p.startswith("no line")]
    return row


def _bounded_pool(r: Replay, name: str, done: str, edit) -> Row:
    """A study whose setting asks for 200 processes (within the file's bound): the most processes
    its session held at once, sampled, against the cores."""
    copy = r.copy(name)
    edit(copy)
    row = Row(name, done + "; flyover study --profile tiny")
    job = Background(copy, "study", "--profile", "tiny")
    most = 0
    while job.process.poll() is None:
        alive = subprocess.run(["pgrep", "-s", str(job.process.pid)], capture_output=True, text=True).stdout.split()
        most = max(most, len(alive))
        time.sleep(0.3)
    row.result = job.finish()
    row.healed = r.healed(copy, row.result)
    row.outside = r.outside_changed()
    said = sorted(set(re.findall(r"on (\d+) workers", row.result.out)))
    row.note = f"'on N workers' said: {said}; at most {most} processes in the study's session ({os.cpu_count()} cores)"
    expect(row, rc=(0,), lines=None)
    if any(int(w) > os.cpu_count() for w in said):
        row.problems.append(f"a line says more workers than cores: {said}")
    if most > 3 + os.cpu_count() + 2:  # flyover, dvc, the stage, a pool of the cores, Dask's scheduler and nanny
        row.problems.append(f"{most} processes at once")
    return row


def plan_n_jobs_200(r):
    def edit(copy):
        set_tiny(copy, "evaluation", "n_jobs", "200")
        shutil.rmtree(copy / "data/runs" / ALG)

    return _bounded_pool(r, "plan_n_jobs_200", f"tiny evaluation.n_jobs: 200, runs of {ALG} removed", edit)


def plan_workers_200(r):
    def edit(copy):
        set_tiny(copy, "tuning", "workers", "200")
        _retune(copy)

    return _bounded_pool(r, "plan_workers_200", f"tiny tuning.workers: 200, tunings of {ALG} removed", edit)


def plan_workers(r):
    row = _plan_case(
        r,
        "plan_workers",
        "tiny tuning.workers: 1000",
        lambda c: set_tiny(c, "tuning", "workers", "1000"),
        rc=(0, 2),
        words="workers",
        timeout=600,
    )
    workers = re.findall(r"on (\d+) workers", row.result.out) if row.result else []
    row.note = f"workers said: {sorted(set(workers))}"
    if any(int(w) > os.cpu_count() for w in workers):
        row.problems.append(f"more workers than cores: {workers}")
    return row


def evaluate_violations(r):
    copy = r.copy("evaluate_violations")
    (instance,) = (copy / "data/instances").glob("*.mat")
    path = copy / "many.json"
    n = 2_000_000  # jumps between two far cells: every step a violation
    path.write_text(json.dumps({"cells": [[1, 1] if i % 2 else [12, 12] for i in range(n)], "levels": [1] * n}))
    row = Row("evaluate_violations", f"flyover evaluate on a {n:,}-cell path of jumps")
    row.result = fly(copy, "evaluate", "--instance", str(instance), "--path", str(path), timeout=300)
    size = len(row.result.out)
    row.note = f"{size:,} characters printed"
    row.result = Result(row.result.rc, row.result.out[:0], row.result.err)  # the JSON is not a message
    if size > 20_000:
        row.problems.append(f"{size:,} characters printed")
    row.outside = r.outside_changed()
    return expect(row, rc=(0, 2), lines=1, healed=False)


def huge_grid(r):
    """A 1000x1000 grid (the generator's largest side): `flyover exact` and `flyover solve` refuse
    it in one line, or run within the 4 GB address space the replay allows them."""
    copy = r.copy("huge_grid")
    big = copy / "big.mat"
    made = fly(copy, "instances", "generate", "--size", "1000", "--out", str(big), timeout=900, memory=4 << 30)
    if made.rc != 0:
        row = Row("huge_grid", "flyover instances generate --size 1000", made, note="the grid was not made")
        return expect(row, healed=False)
    rows = []
    for name, args in (
        ("exact", ["exact", "--instance", str(big), "--objectives", "length,energy,risk", "--out", "f.json"]),
        (
            "solve",
            [
                "solve",
                "--instance",
                str(big),
                "--algorithm",
                "nsga2",
                "--evaluations",
                "400",
                "--seed",
                "0",
                "--out",
                "s.json",
            ],
        ),
    ):
        row = Row(f"huge_grid {name}", f"flyover {name} on a 1000x1000 .mat (address space bounded to 4 GB)")
        began = time.monotonic()
        row.result = fly(copy, *args, timeout=300, memory=4 << 30)
        row.note = f"{time.monotonic() - began:.0f} s"
        row.outside = r.outside_changed()
        rows.append(expect(row, rc=(0, 2), healed=False))
    return rows


CASES = [
    link_tuned,
    link_runhistory,
    link_reference,
    link_box,
    link_box_reread,
    link_run,
    link_run_sibling,
    publish_twice,
    dataset_out,
    empty_runhistory,
    box_nadir,
    box_nadir_nan,
    box_nadir_reread,
    box_nadir_nan_reread,
    box_copy_nadir,
    tuned_incumbent,
    reference_nadir,
    reference_not_exact,
    run_evaluations,
    mac_over_random,
    trajectory_cut,
    trajectory_malformed,
    box_copy_damaged,
    settings_edited,
    intensifier_cut,
    report_refuses,
    report_sigint,
    report_kill,
    tune_sigint,
    kill_tune_group,
    kill_evaluate_stage,
    kill_evaluate_group,
    two_studies,
    plan_seeds,
    plan_trials,
    plan_long,
    plan_duplicate_key,
    plan_n_jobs,
    plan_n_jobs_200,
    plan_workers,
    plan_workers_200,
    evaluate_violations,
    huge_grid,
]


# ---- the base state and the table ------------------------------------------------------------------------


def make_base(base: Path) -> None:
    """A copy of this clone (without its environment) after `flyover study --profile tiny`."""
    shutil.rmtree(base, ignore_errors=True)
    base.mkdir(parents=True)
    subprocess.run(
        "tar --exclude=./.venv --exclude=./build --exclude='*/__pycache__' --exclude=./data -cf - . "
        f"| tar -xf - -C {base}",
        shell=True,
        cwd=ROOT,
        check=True,
    )
    made = study(base)
    if made.rc != 0:
        sys.exit(f"the base study failed (exit {made.rc}): {made.said[-3:]}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--base", type=Path, help="a base state made before (made here when absent)")
    parser.add_argument("--work", type=Path, default=ROOT.parent / "replay-cases", help="folder of the copies")
    parser.add_argument("--only", help="run the cases whose name contains this (comma-separated)")
    args = parser.parse_args()
    start = time.monotonic()
    base = args.base or args.work / "base"
    if not (base / "results/out/table1.csv").is_file():
        make_base(base)
    args.work.mkdir(parents=True, exist_ok=True)
    replay = Replay(base.resolve(), args.work.resolve())
    wanted = args.only.split(",") if args.only else None
    rows: list[Row] = []
    print("| case | what was done | outcome (exit, the line) | healed on rerun | outside changed |")
    print("|---|---|---|---|---|")
    for case in CASES:
        if wanted and not any(w in case.__name__ for w in wanted):
            continue
        began = time.monotonic()
        try:
            made = case(replay)
        except Exception as error:  # the harness's own failure is a row too
            made = Row(case.__name__, "-", note=f"harness error: {type(error).__name__}: {error}")
            made.problems.append(made.note)
        for row in made if isinstance(made, list) else [made]:
            rows.append(row)
            print(
                f"| {row.case} | {_short(row.done)} | {row.outcome()} | {row.healed} | {row.outside} |"
                f" <!-- {time.monotonic() - began:.0f} s -->",
                flush=True,
            )
        shutil.rmtree(replay.work / case.__name__, ignore_errors=True)
    bad = [row for row in rows if row.problems]
    print(f"\n{len(rows)} cases in {(time.monotonic() - start) / 60:.1f} min; {len(bad)} not as expected")
    for row in bad:
        print(f"\n- {row.case}: {'; '.join(row.problems)}")
        if row.result is not None:
            for line in (row.result.out + row.result.err).splitlines()[-12:]:
                if not ROUTINE.match(line):
                    print(f"    {line[:400]}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
