"""The one way every entry point (the ``flyover`` command, the pipeline's stage modules) runs its
work: bad input or a failing file system is one stderr line and exit 2, Ctrl-C is one line and
exit 130, a reader that closed the pipe stops the command quietly (141) — never a traceback."""

from __future__ import annotations

import os
import sys
from collections.abc import Callable

from flyover.core.errors import InputError

EXIT_INPUT, EXIT_INTERRUPTED, EXIT_PIPE = 2, 130, 141


def guarded_run(name: str, work: Callable[[], int | None], interrupted: str = "interrupted") -> int:
    """Run ``work()`` and return the process's exit status; ``name`` starts every message."""
    try:
        code = int(work() or 0)
        sys.stdout.flush()  # a closed pipe or a full disk behind stdout shows here, not at exit
        return code
    except BrokenPipeError:  # the reader stopped early (``flyover plan | head -1``)
        _stdout_to_null()
        return EXIT_PIPE
    except InputError as error:
        return _fail(name, str(error))
    except OSError as error:  # the file system refused (full disk behind stdout, a vanished file)
        where = error.filename if error.filename is not None else "standard output"
        return _fail(name, f"{where}: {error.strerror or error}")
    except MemoryError:
        return _fail(name, "not enough memory for this input")
    except KeyboardInterrupt:
        _say(f"{name}: {interrupted}")
        return EXIT_INTERRUPTED


def _fail(name: str, problem: str) -> int:
    _say(f"{name}: error: {problem}")
    return EXIT_INPUT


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
