"""One line, always (issue 24, class 5): Ctrl-C before the heavy imports, an OSError without a
file name, DVC's messages, a stage's workers."""

import errno
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from flyover.core.errors import InputError
from flyover.core.guarded import guarded_run

ROOT = Path(__file__).resolve().parents[2]


def _interrupted_at(argv, delay, cwd):
    """Start ``python ARGV``, wait until it is importing the heavy modules (numpy mapped, past
    the interpreter's own start-up, however loaded the machine), then ``delay`` s, then Ctrl-C."""
    process = subprocess.Popen(
        [sys.executable, *argv], cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    deadline = time.time() + 60
    while time.time() < deadline and process.poll() is None:
        try:
            if "_multiarray_umath" in Path(f"/proc/{process.pid}/maps").read_text():
                break
        except OSError:
            pass
        time.sleep(0.002)
    time.sleep(delay)
    process.send_signal(signal.SIGINT)
    out, err = process.communicate(timeout=60)
    return process.returncode, err


@pytest.mark.parametrize(
    "argv, name",
    [
        (["-m", "flyover.pipeline.stages.evaluate", "nsga2"], "evaluate"),
        (["-m", "flyover.cli", "exact", "--instance", "x.mat", "--out", "f.json"], "flyover"),
    ],
)
def test_ctrl_c_while_the_heavy_modules_are_imported_is_one_line(tmp_path, argv, name):
    """Defect 6: SIGINT within 0.1 s of an evaluate stage's start gave a KeyboardInterrupt
    traceback from the import of joblib, before the guarded run."""
    seen = set()
    for delay in (0.0, 0.02, 0.05):
        code, err = _interrupted_at(argv, delay, tmp_path)
        assert "Traceback" not in err and len(err.splitlines()) <= 1, err
        if code == 130:
            assert err.strip() == f"{name}: interrupted"
        seen.add(code)
    assert 130 in seen


def test_an_os_error_without_a_file_name_names_the_file_being_written(tmp_path, capsys):
    """Defect 8: a full disk under the tuning cache said "standard output: No space left on device"."""
    target = tmp_path / "runhistory.json"

    def work():
        with open(target, "w") as fp:  # as SMAC writes its run history: json.dump into the file
            json.dump({"a": 1}, _Full(fp))

    assert guarded_run("tune@nsga2", work) == 2
    err = capsys.readouterr().err
    assert err == f"tune@nsga2: error: {target}: No space left on device\n"


class _Full:
    def __init__(self, fp):
        self.fp = fp

    def write(self, text):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


def test_a_failing_standard_output_is_still_named_so(capsys, monkeypatch):
    class Broken:
        def write(self, text):
            return len(text)

        def flush(self):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(sys, "stdout", Broken())
    assert guarded_run("flyover plan", lambda: 0) == 2
    assert capsys.readouterr().err == "flyover plan: error: standard output: No space left on device\n"


def test_a_message_of_many_lines_or_characters_is_one_bounded_line(capsys):
    def work():
        raise InputError("first\nsecond " + "x" * 5000)

    assert guarded_run("flyover x", work) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and err.startswith("flyover x: error: first second x") and len(err) < 1100


def test_a_stage_worker_ends_when_its_stage_is_killed(tmp_path):
    """Killing only the evaluate process left its two loky workers for about 5 minutes; killing
    the reference stage left its workers computing (a stage run as ``python -m`` hands them
    functions of ``__main__``, pickled by value: they never import the stages package)."""
    script = tmp_path / "stage.py"
    script.write_text(
        "import os, sys, time\n"
        "from joblib import Parallel, delayed\n"
        "def task(_, stage_pid):\n"
        "    from flyover.core.guarded import as_stage_worker\n"
        "    as_stage_worker(stage_pid)  # what a stage's task does first\n"
        "    return os.getpid(), 'flyover.pipeline.stages' in sys.modules\n"
        "done = Parallel(n_jobs=2)(delayed(task)(i, os.getpid()) for i in range(8))\n"
        "print(' '.join(str(p) for p, _ in set(done)), any(s for _, s in done), flush=True)\n"
        "time.sleep(60)\n"
    )
    stage = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True)
    *pids, imported = stage.stdout.readline().split()
    workers = [int(p) for p in pids]
    assert workers and imported == "False"  # (nothing imported on the way arms the workers)
    stage.kill()
    stage.wait()
    deadline = time.time() + 20
    while time.time() < deadline and any(_alive(p) for p in workers):
        time.sleep(0.2)
    assert not any(_alive(p) for p in workers)


def test_the_stages_tasks_start_as_stage_workers(monkeypatch):
    import flyover.core.guarded as guarded
    import flyover.pipeline.runs as runs
    import flyover.pipeline.stages.reference as reference

    seen = []
    monkeypatch.setattr(guarded, "as_stage_worker", seen.append)
    monkeypatch.setattr(runs, "as_stage_worker", seen.append)
    monkeypatch.setattr(reference, "computed", lambda instance, params: "record")
    monkeypatch.setattr(runs, "compute", lambda spec: "run")
    assert reference._indexed(3, None, None, 1234) == (3, "record")
    assert runs._numbered(5, None, 4321) == (5, "run")
    assert seen == [1234, 4321]


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as file:
            return file.read().split(") ", 1)[1][0] != "Z"
    except FileNotFoundError:
        return False


# -- DVC's messages: the cause, not the advertisement (defect 17) ----------------------------

DVC_STDERR = (
    "ERROR: unable to read: 'dvc.lock', YAML file structure is corrupted: unacceptable character\n"
    "\n"
    "Having any troubles? Hit us up at https://dvc.org/support, we are always happy to help!\n"
)


def test_dvc_status_failing_names_the_cause(monkeypatch):
    """`publish` in a read-only checkout said "dvc status failed: Having any troubles? ..."."""
    from flyover.pipeline import dvc

    failed = subprocess.CompletedProcess([], 1, "", DVC_STDERR.replace("unable to read", "Permission denied"))
    monkeypatch.setattr(dvc.subprocess, "run", lambda *a, **k: failed)
    with pytest.raises(InputError) as caught:
        dvc.out_of_date_stages(ROOT)
    assert str(caught.value).startswith("dvc status failed: Permission denied: 'dvc.lock'")
    assert "troubles" not in str(caught.value)


@pytest.mark.parametrize("garbage", [b"\x00\x01garbage: [\n", b"schema: '2.0'\nstages: 7\n", b"- a list\n"])
def test_a_damaged_dvc_lock_stops_the_study_in_one_line_naming_it(tmp_path, monkeypatch, capsys, garbage):
    """A garbage dvc.lock made `flyover study` say "rerun to continue where it stopped" (a rerun
    failed the same way)."""
    from flyover.cli import main
    from flyover.pipeline import cli

    for name in ("params.yaml", "dvc.yaml"):
        (tmp_path / name).write_text((ROOT / name).read_text())
    (tmp_path / "dvc.lock").write_bytes(garbage)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(cli, "_run_dvc", lambda *a: pytest.fail("dvc repro started"))
    assert main(["study"]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "dvc.lock: is damaged" in err and "remove it and rerun" in err
    assert (tmp_path / "dvc.lock").read_bytes() == garbage


def test_a_good_dvc_lock_passes_the_check(tmp_path):
    from flyover.pipeline.dvc import check_lock

    (tmp_path / "dvc.lock").write_text("schema: '2.0'\nstages:\n  instances:\n    cmd: x\n")
    check_lock(tmp_path)
    (tmp_path / "dvc.lock").unlink()
    check_lock(tmp_path)


def _gone_pid() -> int:
    import subprocess

    process = subprocess.Popen(["true"])
    process.wait()
    return process.pid


def test_locks_of_a_killed_study_are_released_in_one_line_not_a_warning_per_path(tmp_path, monkeypatch, capsys):
    """A study killed with its stage leaves DVC's locks of its outputs behind; DVC's next run
    dropped them with a warning per path ("had been killed. Auto removed it from the lock
    file"): the study drops them first, in one line, and keeps a live process's."""
    import json

    from flyover.cli import main
    from flyover.pipeline import cli

    for name in ("params.yaml", "dvc.yaml"):
        (tmp_path / name).write_text((ROOT / name).read_text())
    lock_dir = tmp_path / ".dvc" / "tmp"
    lock_dir.mkdir(parents=True)
    gone, live = _gone_pid(), os.getpid()
    held = {
        "write": {"data/tuning": {"pid": gone, "cmd": "dvc repro"}, "data/runs": {"pid": live, "cmd": "dvc repro"}},
        "read": {"data/instances": [{"pid": gone, "cmd": "dvc repro"}, {"pid": live, "cmd": "dvc repro"}]},
    }
    (lock_dir / "rwlock").write_text(json.dumps(held))
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(cli, "_run_dvc", lambda *a: (0, False))
    assert main(["study"]) == 0
    out = capsys.readouterr().out
    assert [line for line in out.splitlines() if "stopped" in line] == [
        f"flyover study: the last run was stopped (process {gone}); going on from its finished work"
    ]
    kept = json.loads((lock_dir / "rwlock").read_text())
    assert kept == {
        "write": {"data/runs": {"pid": live, "cmd": "dvc repro"}},
        "read": {"data/instances": [{"pid": live, "cmd": "dvc repro"}]},
    }


def _dvc_like(tmp_path, stage_exit: int, extra: str = "") -> list[str]:
    """A stand-in for `dvc repro` whose stage says its own line and exits ``stage_exit``: the
    stage's progress, its line, then DVC's error line about it, and dvc's exit 255."""
    script = tmp_path / "dvc_like.py"
    script.write_text(
        "import sys\n"
        "sys.stderr.write('study 1/2 runs\\rstudy 2/2 runs\\n')\n"
        f"sys.stderr.write('report: error: data/runs/x.json: damaged (rerun `flyover study`)\\n{extra}')\n"
        "sys.stderr.write(\"ERROR: failed to reproduce 'report': failed to run: python -m "
        f'flyover.pipeline.stages.report, exited with {stage_exit}\\n")\n'
        "sys.exit(255)\n"
    )
    return [sys.executable, str(script)]


@pytest.mark.parametrize("stage_exit", [2, 130])
def test_a_stage_that_said_why_it_stopped_is_the_studys_only_line(tmp_path, capfd, stage_exit):
    """A report stage refusing a run file (or an interrupted stage) printed its line, DVC's "failed
    to reproduce ... exited with 2" and the study's "dvc repro failed (exit 255)", and the study
    exited 1: now the stage's line alone, and its status."""
    from flyover.pipeline.cli import _run_dvc

    assert _run_dvc(_dvc_like(tmp_path, stage_exit), dict(os.environ)) == (stage_exit, True)
    err = capfd.readouterr().err
    assert err == "study 1/2 runs\rstudy 2/2 runs\nreport: error: data/runs/x.json: damaged (rerun `flyover study`)\n"


def test_the_stages_lines_reach_a_standard_error_without_a_byte_buffer(tmp_path, monkeypatch):
    import io

    from flyover.pipeline.cli import _run_dvc

    text = io.StringIO()  # as an embedding that replaced sys.stderr gives
    monkeypatch.setattr(sys, "stderr", text)
    assert _run_dvc(_dvc_like(tmp_path, 2), dict(os.environ)) == (2, True)
    assert text.getvalue().endswith("report: error: data/runs/x.json: damaged (rerun `flyover study`)\n")


def test_a_stage_that_failed_otherwise_keeps_dvcs_line(tmp_path, capfd):
    from flyover.pipeline.cli import _run_dvc

    assert _run_dvc(_dvc_like(tmp_path, 1, extra="Traceback (most recent call last):\\n"), dict(os.environ)) == (
        255,
        False,
    )
    assert "ERROR: failed to reproduce 'report'" in capfd.readouterr().err


def test_a_killed_process_not_yet_reaped_holds_no_lock():
    """After a SIGKILL of a study's process group its dvc can stay a zombie for a while (nobody
    reaps it at once): it counted as alive, and DVC's next run warned about each of its locks."""
    import time

    from flyover.pipeline.dvc import _alive

    zombie = subprocess.Popen(["true"])  # ends at once; not waited for, so a zombie of this process
    try:
        time.sleep(0.5)
        assert not _alive(zombie.pid) and _alive(os.getpid())
    finally:
        zombie.wait()


def test_a_lock_file_dvc_cannot_read_is_removed(tmp_path):
    from flyover.pipeline.dvc import release_killed_locks

    (tmp_path / ".dvc" / "tmp").mkdir(parents=True)
    (tmp_path / ".dvc" / "tmp" / "rwlock").write_text('{"write": {"data": ')
    assert release_killed_locks(tmp_path) == []
    assert not (tmp_path / ".dvc" / "tmp" / "rwlock").exists()
    assert release_killed_locks(tmp_path) == []  # (none: nothing to do)


# -- small things a new user meets (class 8) -------------------------------------------------


def test_the_help_lines_of_solve_and_tune_say_what_they_do_today():
    """`flyover --help` said solve runs "with the paper's operators" and tune tunes "population
    size, CR, MP and mu": both also take flyover's operator set and its components."""
    from flyover.cli import COMMANDS

    assert "flyover's operators" in COMMANDS["solve"][1] and "components" in COMMANDS["solve"][1]
    assert "operator components" in COMMANDS["tune"][1] and "SMAC3" in COMMANDS["tune"][1]


def test_a_stage_stopped_while_its_workers_hold_tasks_says_one_line(tmp_path):
    """Defect 9: `data/runs` full (or Ctrl-C) mid-evaluate printed, besides the one error line,
    joblib's "tasks ... have been cancelled" warning; the workers are ended with the run."""
    script = tmp_path / "stage.py"
    script.write_text(
        "import errno, os, sys, time\n"
        "from joblib import Parallel, delayed\n"
        "from flyover.core.guarded import guarded_run\n"
        "def slow(i):\n"
        "    time.sleep(0.3)\n"
        "    return os.getpid()\n"
        "def work():\n"
        "    for pid in Parallel(n_jobs=2, return_as='generator_unordered')(delayed(slow)(i) for i in range(10)):\n"
        "        print(pid, flush=True)\n"
        "        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), 'data/runs/a.json')\n"
        "sys.exit(guarded_run('evaluate', work))\n"
    )
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 2
    assert done.stderr.splitlines() == ["evaluate: error: data/runs/a.json: No space left on device"]
    assert not _alive(int(done.stdout.split()[0]))


@pytest.mark.parametrize("when", ["while the workers start", "while they compute", "never"])
def test_ctrl_c_to_a_stage_and_its_workers_is_one_line_and_a_finished_one_says_nothing(tmp_path, when):
    """Ctrl-C (SIGINT to the whole process group) while a stage's joblib workers imported printed
    a traceback per worker; once they computed, or after a finished run, the resource tracker
    added "leaked semaphore objects" warnings."""
    script = tmp_path / "stage.py"
    script.write_text(
        "import multiprocessing, os, sys, time\n"
        "from joblib import Parallel, delayed\n"
        "from flyover.core.guarded import guarded_run, start_workers_deaf_to_interrupts\n"
        "def slow(i):\n"
        "    import flyover.pipeline.stages  # what a stage's worker imports with its task\n"
        "    global LOCK\n"
        "    LOCK = multiprocessing.RLock()  # as a library may keep one (tqdm did)\n"
        "    time.sleep(0.5 if i < 4 else 60)\n"
        "    return i\n"
        "def work():\n"
        "    print('starting', flush=True)\n"
        "    start_workers_deaf_to_interrupts(2)\n"
        "    n = 4 if sys.argv[1] == 'never' else 8\n"
        "    for i in Parallel(n_jobs=2, return_as='generator_unordered')(delayed(slow)(i) for i in range(n)):\n"
        "        print(i, flush=True)\n"
        "sys.exit(guarded_run('evaluate', work))\n"
    )
    stage = subprocess.Popen(
        [sys.executable, str(script), when.split()[0]],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    try:
        if when != "never":
            wanted = "starting" if when == "while the workers start" else "0"
            while stage.stdout.readline().strip() != wanted:
                pass
            os.killpg(stage.pid, signal.SIGINT)
        _, err = stage.communicate(timeout=120)
    finally:
        if stage.poll() is None:
            os.killpg(stage.pid, signal.SIGKILL)
    if when == "never":
        assert stage.returncode == 0 and err == ""
    else:
        assert stage.returncode == 130 and err.splitlines() == ["evaluate: interrupted"], err


def test_a_stage_killed_while_its_workers_hold_shared_memory_leaves_no_tracker_warnings(tmp_path):
    """After a SIGKILL of a stage, loky's resource tracker unlinked the semaphores and memory-mapped
    folders its workers held, and said so in three warnings of "leaked semlock / folder objects"
    (the standard library's tracker was quiet already): both are now."""
    import psutil

    script = tmp_path / "stage.py"
    script.write_text(
        "import os, sys, time\n"
        "import numpy as np\n"
        "from joblib import Parallel, delayed\n"
        "from flyover.core.guarded import guarded_run, start_workers_deaf_to_interrupts\n"
        "def slow(array, i):\n"
        "    if i >= 2:\n"
        "        time.sleep(60)\n"
        "    return os.getpid()\n"
        "def work():\n"
        "    start_workers_deaf_to_interrupts(2)\n"
        "    big = np.zeros(10**6)  # past joblib's threshold: shared with the workers as a mapped file\n"
        "    for pid in Parallel(n_jobs=2, return_as='generator_unordered')(delayed(slow)(big, i) for i in range(4)):\n"
        "        print(pid, flush=True)\n"
        "sys.exit(guarded_run('evaluate', work))\n"
    )
    stage = subprocess.Popen(
        [sys.executable, str(script)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True
    )
    try:
        stage.stdout.readline()
        time.sleep(0.5)  # the workers hold their next tasks (and their arrays)
        workers = [
            child.pid for child in psutil.Process(stage.pid).children() if "loky_posix" in " ".join(child.cmdline())
        ]
        os.kill(stage.pid, signal.SIGKILL)
        stage.wait(timeout=30)
        for pid in workers:
            os.kill(pid, signal.SIGKILL)
        _, err = stage.communicate(timeout=60)  # the trackers, which share stderr, have cleaned up
    finally:
        os.killpg(stage.pid, signal.SIGKILL) if _group_alive(stage.pid) else None
    assert "leaked" not in err and "Traceback" not in err, err


def _group_alive(group: int) -> bool:
    try:
        os.killpg(group, 0)
    except ProcessLookupError:
        return False
    return True


@pytest.mark.parametrize("collect", ["results_of", "gather"])
def test_ctrl_c_while_the_pilot_runs_compute_on_dask_is_one_line(tmp_path, collect):
    """Ctrl-C while the tuning box's pilot runs computed on the Dask cluster printed three asyncio
    tracebacks ("Task exception was never retrieved ... AllExit") after the interrupt's line:
    ``client.gather``'s waiting tasks, failed when the client closed. The pilots' results are
    now taken one at a time (``tuning.box.results_of``); ``gather`` shows the defect is still
    there to avoid."""
    script = tmp_path / "tune.py"
    script.write_text(
        "import logging, sys, time\n"
        "from distributed import Client, LocalCluster\n"
        "from flyover.core.guarded import children_deaf_to_interrupts, guarded_run\n"
        "from flyover.tuning.box import results_of\n"
        "def slow(i):\n"
        "    time.sleep(60)\n"
        "def work():\n"
        "    with children_deaf_to_interrupts():\n"
        "        cluster = LocalCluster(n_workers=1, threads_per_worker=3, dashboard_address=':0',\n"
        "                               host='127.0.0.1', silence_logs=logging.CRITICAL)\n"
        "    client = Client(cluster)\n"
        "    try:\n"
        "        print('computing', flush=True)\n"
        "        if sys.argv[1] == 'gather':\n"
        "            client.gather([client.submit(slow, i, pure=False) for i in range(3)])\n"
        "        else:\n"
        "            results_of(client, slow, [(i,) for i in range(3)])\n"
        "    finally:\n"
        "        client.close()\n"
        "        cluster.close()\n"
        "if __name__ == '__main__':  # (the cluster's worker process imports this file)\n"
        "    sys.exit(guarded_run('flyover tune', work))\n"
    )
    tune = subprocess.Popen(
        [sys.executable, str(script), collect],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    try:
        assert tune.stdout.readline().strip() == "computing"
        time.sleep(1.0)  # the tasks are on the worker
        os.killpg(tune.pid, signal.SIGINT)
        _, err = tune.communicate(timeout=120)
    finally:
        if _group_alive(tune.pid):
            os.killpg(tune.pid, signal.SIGKILL)
    assert tune.returncode == 130
    if collect == "gather":
        assert "never retrieved" in err
    else:
        assert err.splitlines() == ["flyover tune: interrupted"], err


def test_ctrl_c_while_numba_loads_a_compiled_function_is_one_line(capsys):
    """Ctrl-C while numba unpickled a function from its cache (the first seconds of `flyover
    tune`) surfaced as a SystemError ("returned a result with an exception set") caused by the
    KeyboardInterrupt, and printed both tracebacks with exit 1. Any other SystemError is a bug
    and still shows as one."""
    from flyover.core.guarded import guarded_run

    def loading():
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as interrupt:
            raise SystemError(
                "CPUDispatcher(<function dijkstra>) returned a result with an exception set"
            ) from interrupt

    assert guarded_run("flyover tune", loading) == 130
    assert capsys.readouterr().err.splitlines() == ["flyover tune: interrupted"]

    def broken():
        raise SystemError("a bug")

    with pytest.raises(SystemError, match="a bug"):
        guarded_run("flyover tune", broken)


def test_children_started_deaf_to_ctrl_c_and_the_ctrl_c_meanwhile_is_not_lost():
    """Processes started inside the block (joblib's and the local Dask cluster's workers) begin
    with SIGINT blocked; this process's mask is restored after it, and a Ctrl-C that arrived
    meanwhile is raised at its end instead of being dropped (as SIG_IGN, used before, did)."""
    from flyover.core.guarded import children_deaf_to_interrupts

    probe = [sys.executable, "-c", "print([l for l in open('/proc/self/status') if l.startswith('SigBlk')][0])"]

    def blocked(line: str) -> bool:
        return bool(int(line.split()[1], 16) & (1 << (signal.SIGINT - 1)))

    mask = signal.pthread_sigmask(signal.SIG_BLOCK, set())
    with pytest.raises(KeyboardInterrupt):
        with children_deaf_to_interrupts():
            inside = subprocess.run(probe, capture_output=True, text=True, check=True).stdout
            os.kill(os.getpid(), signal.SIGINT)  # pending until the block ends
            time.sleep(0.05)
    outside = subprocess.run(probe, capture_output=True, text=True, check=True).stdout
    assert blocked(inside) and not blocked(outside)
    assert signal.pthread_sigmask(signal.SIG_BLOCK, set()) == mask


def test_the_command_gives_ctrl_c_back_after_its_imports(capsys):
    from flyover.cli import main

    before = signal.getsignal(signal.SIGINT)
    with pytest.raises(SystemExit):
        main(["solve", "--help"])
    assert signal.getsignal(signal.SIGINT) is before
    assert main(["exact", "--instance", "nowhere.mat", "--out", "f.json"]) == 2
    assert signal.getsignal(signal.SIGINT) is before
    capsys.readouterr()


def test_a_worker_replaced_for_its_memory_prints_nothing():
    """loky replaces a worker whose memory grew past its limit between two tasks and says so in a
    warning that reads like a failure (a reference search holds a few GB): not shown."""
    import warnings

    shown = []

    def work():
        with warnings.catch_warnings(record=True) as caught:
            warnings.warn(
                "A worker stopped while some jobs were given to the executor. This can be caused by a too "
                "short worker timeout or by a memory leak.",
                UserWarning,
                stacklevel=1,
            )
            warnings.warn("another warning", UserWarning, stacklevel=1)
        shown.extend(str(w.message) for w in caught)
        return 0

    with warnings.catch_warnings():
        assert guarded_run("reference", work) == 0
    assert shown == ["another warning"]
