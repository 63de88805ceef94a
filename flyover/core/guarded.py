"""The one way every entry point (the ``flyover`` command, the pipeline's stage modules) runs its
work: bad input or a failing file system is one stderr line and exit 2, Ctrl-C is one line and
exit 130, a reader that closed the pipe stops the command quietly (141) — never a traceback."""

from __future__ import annotations

import io
import os
import signal
import sys
import threading
import time
import warnings
from collections.abc import Callable
from contextlib import contextmanager

from flyover.core.errors import InputError

EXIT_INPUT, EXIT_INTERRUPTED, EXIT_PIPE = 2, 130, 141


# the standard library's resource tracker and loky's (the stages' workers), each named in full
QUIET_TRACKERS = ",".join(
    f"ignore::UserWarning:{module}"
    for module in ("multiprocessing.resource_tracker", "joblib.externals.loky.backend.resource_tracker")
)
MAX_MESSAGE = 1000  # characters of a problem's line: a message never carries a whole value


class _StdoutFailed(Exception):
    """The last flush of standard output failed (a full disk or closed pipe behind it)."""


def guarded_run(name: str, work: Callable[[], int | None], interrupted: str = "interrupted") -> int:
    """Run ``work()`` and return the process's exit status; ``name`` starts every message."""
    take_interrupts_back()
    # joblib's note when a stage stops while its workers hold tasks: the stop has its own line
    warnings.filterwarnings("ignore", message=r".*tasks which were still being processed by the workers have been")
    # loky's note when it replaces a worker whose memory grew past its limit (a reference search
    # of a few GB): between two tasks, on purpose, nothing lost (joblib/joblib#883)
    warnings.filterwarnings("ignore", message=r"A worker stopped while some jobs were given to the executor")
    code = EXIT_INTERRUPTED
    try:
        code = _run(name, work, interrupted)
        return code
    finally:
        _stop_workers(kill=code != 0)


def _run(name: str, work: Callable[[], int | None], interrupted: str) -> int:
    try:
        code = int(work() or 0)
        try:
            sys.stdout.flush()  # a closed pipe or a full disk behind stdout shows here, not at exit
        except BrokenPipeError:
            raise
        except OSError as error:
            raise _StdoutFailed(error.strerror or str(error)) from None
        return code
    except BrokenPipeError:  # the reader stopped early (``flyover plan | head -1``)
        _stdout_to_null()
        return EXIT_PIPE
    except InputError as error:
        return _fail(name, str(error))
    except _StdoutFailed as error:
        return _fail(name, f"standard output: {error}")
    except OSError as error:  # the file system refused (a full disk, a vanished file)
        where = error.filename if error.filename is not None else _file_written(error.__traceback__)
        where = where or "standard output"  # print() to a full disk: no file object in any frame
        return _fail(name, f"{where}: {error.strerror or error}")
    except MemoryError:
        return _fail(name, "not enough memory for this input")
    except KeyboardInterrupt:
        _say(f"{name}: {interrupted}")
        return EXIT_INTERRUPTED
    except SystemError as error:
        if not _caused_by_interrupt(error):
            raise
        _say(f"{name}: {interrupted}")
        return EXIT_INTERRUPTED


def _caused_by_interrupt(error: BaseException) -> bool:
    """Whether a Ctrl-C is behind ``error``: one that lands while numba loads a compiled function
    from its cache surfaces as a SystemError ("returned a result with an exception set") caused
    by the KeyboardInterrupt."""
    seen: BaseException | None = error
    while seen is not None:
        if isinstance(seen, KeyboardInterrupt):
            return True
        seen = seen.__cause__ or seen.__context__
    return False


def _stop_workers(kill: bool) -> None:
    """End joblib's worker processes (loky's reusable executor) with the run, so that none
    outlives the command: idle ones let go after a finished run, and after a failed or interrupted
    one killed with what they still compute."""
    loky = sys.modules.get("joblib.externals.loky.reusable_executor")
    if loky is None:
        return
    executor = getattr(loky, "_executor", None)
    if executor is None:
        return
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            executor.shutdown(wait=True, kill_workers=kill)
    except Exception:  # already broken or shut down: nothing left to end
        pass


def _fail(name: str, problem: str) -> int:
    problem = " ".join(line.strip() for line in problem.splitlines())  # one line, whatever it held
    if len(problem) > MAX_MESSAGE:
        problem = problem[: MAX_MESSAGE - 3] + "..."
    _say(f"{name}: error: {problem}")
    return EXIT_INPUT


def _file_written(traceback) -> str | None:
    """The file an OSError without a file name was writing: the open file object of the innermost
    frame that holds one (``json.dump(data, fp)`` into a file on a full disk names the file)."""
    frames = []
    while traceback is not None:
        frames.append(traceback.tb_frame)
        traceback = traceback.tb_next
    for frame in reversed(frames):
        for value in list(frame.f_locals.values()):
            if isinstance(value, io.IOBase) and not isinstance(value, io.StringIO | io.BytesIO):
                name = getattr(value, "name", None)
                if isinstance(name, str) and value not in (sys.stdout, sys.stderr):
                    return name
    return None


# -- Ctrl-C before the guarded run, and workers that end with their stage ----------------------


def _early(signum, frame):  # a handler: one line and exit 130, as the guarded run would
    _say(f"{_early_name}: interrupted")
    os._exit(EXIT_INTERRUPTED)


_early_name = "flyover"


def quiet_interrupts(name: str) -> None:
    """Until the guarded run starts (while the heavy modules are imported), Ctrl-C is the one line
    ``NAME: interrupted`` and exit 130 rather than a traceback of the import. A process that
    ignores SIGINT (started in the background) keeps ignoring it."""
    global _early_name
    _early_name = name
    try:
        if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
            signal.signal(signal.SIGINT, _early)
    except ValueError:  # not the main thread: the caller's handler stays
        pass


def take_interrupts_back() -> None:
    """Python's own Ctrl-C handler again, if ``quiet_interrupts`` replaced it."""
    try:
        if signal.getsignal(signal.SIGINT) is _early:
            signal.signal(signal.SIGINT, signal.default_int_handler)
    except ValueError:
        pass


def guard_a_stage_process() -> None:
    """For the stages package: in a process started as ``python -m flyover.pipeline.stages.NAME``,
    ``quiet_interrupts``; in a joblib (loky) worker of a stage, ``end_with_parent``."""
    argv = getattr(sys, "orig_argv", [])
    for flag, module in zip(argv, argv[1:]):
        if flag == "-m" and module.startswith("flyover.pipeline.stages."):
            quiet_interrupts(module.rsplit(".", 1)[1])
    if any("loky" in word for word in argv):
        end_with_parent()


@contextmanager
def children_deaf_to_interrupts():
    """Processes started inside (and by threads started inside) begin life with SIGINT blocked,
    a mask they inherit, so that a Ctrl-C sent to the whole process group while they import
    cannot print a traceback in each; this process keeps such a Ctrl-C pending and takes it at
    the end of the block, as a KeyboardInterrupt."""
    if not hasattr(signal, "pthread_sigmask") or threading.current_thread() is not threading.main_thread():
        yield
        return
    from multiprocessing import resource_tracker

    # The resource trackers (the standard library's and loky's) start here and keep this
    # environment: after workers killed mid-run they unlink the semaphores those held, and their
    # "leaked semaphore objects" warning would only repeat that, under the interrupt's own line.
    warnings_before = os.environ.get("PYTHONWARNINGS")
    os.environ["PYTHONWARNINGS"] = QUIET_TRACKERS
    try:
        resource_tracker.ensure_running()  # its start unblocks SIGINT: before the mask, not within
        previous = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
        try:
            yield
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, previous)
    finally:
        if warnings_before is None:
            os.environ.pop("PYTHONWARNINGS", None)
        else:
            os.environ["PYTHONWARNINGS"] = warnings_before


def local_processes(requested: int, work: int) -> int:
    """How many local worker processes to start for ``work`` tasks: at most ``requested``, the
    cores this process may use, and the work (none for none)."""
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    return max(0, min(requested, cores, work))


def start_workers_deaf_to_interrupts(n_jobs: int) -> None:
    """Start joblib's reusable worker processes now, deaf to Ctrl-C (``children_deaf_to_interrupts``);
    the Parallel calls after this reuse them."""
    if n_jobs == 1:  # joblib computes in this process
        return
    from joblib import Parallel, delayed

    with children_deaf_to_interrupts():
        Parallel(n_jobs=n_jobs)(delayed(os.getpid)() for _ in range(n_jobs))


_watching = False


def as_stage_worker(stage_pid: int) -> None:
    """What a stage's task calls first: in a worker process (any process but the stage's, whose
    pid is ``stage_pid``), ignore Ctrl-C (the stage takes it and stops its workers; one
    interrupted mid-compilation would print a traceback) and end once the stage is gone
    (:func:`end_with_parent`). With one job joblib runs the task in the stage's own process,
    which keeps both. The task must say so itself: a stage run as ``python -m`` hands its workers
    functions of ``__main__``, pickled by value, so they import nothing that could arm this."""
    if os.getpid() != stage_pid:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        end_with_parent()


def end_with_parent(interval: float = 1.0) -> None:
    """In a worker process (joblib's loky): exit once the process that started it is gone, so that
    a killed stage leaves no worker behind (loky's own idle timeout is 5 minutes)."""
    global _watching
    if _watching:
        return
    _watching = True
    parent = os.getppid()

    def watch():
        while os.getppid() == parent:
            time.sleep(interval)
        os._exit(EXIT_INTERRUPTED)

    threading.Thread(target=watch, name="end-with-parent", daemon=True).start()


def _say(line: str) -> None:
    _stdout_to_null_if_broken()
    try:
        print(line, file=sys.stderr, flush=True)
    except OSError:
        pass


def _stdout_to_null_if_broken() -> None:
    """A stdout that failed once (full disk) would fail again at the interpreter's last flush,
    printing a second message: drop what is buffered and point it at the null device."""
    try:
        sys.stdout.flush()
    except (OSError, ValueError):
        _stdout_to_null()


def _stdout_to_null() -> None:
    """Point stdout at the null device, so that the interpreter's last flush at exit cannot fail
    on the closed pipe or full disk again."""
    try:
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, sys.stdout.fileno())
        os.close(null)
    except (AttributeError, OSError, ValueError):  # stdout is no file (captured, replaced)
        pass
