"""Atomic output writing: a file is either complete or absent, and a file-system failure is a
one-line error naming the file."""

from __future__ import annotations

import json
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path

from flyover.errors import InputError

_UMASK = os.umask(0)
os.umask(_UMASK)


def check_output(path) -> Path:
    """Fail early, before any work, if ``path`` cannot be written: it is a directory, or its
    nearest existing folder is a file or not writable. Nothing is created: the missing folders
    are made only when the file is written (``atomic_path``)."""
    path = Path(path)
    if path.is_dir():
        raise InputError("is a directory, not a file", str(path))
    existing = next((p for p in path.parents if p.exists()), None)
    if existing is None:  # not even the root or the working folder: let the write report it
        return path
    if not existing.is_dir():
        raise InputError(f"cannot create its folder: {existing} is a file", str(path))
    if not os.access(existing, os.W_OK | os.X_OK):
        if existing == path.parent:
            raise InputError("its folder is not writable", str(path))
        raise InputError(f"cannot create its folder: {existing} is not writable", str(path))
    return path


@contextmanager
def atomic_path(path):
    """Yield a temporary path next to ``path``; move it into place only if the block succeeds."""
    path = check_output(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise InputError(f"cannot create its folder: {error.strerror or error}", str(path)) from None
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix, dir=path.parent)
    except OSError as error:
        raise InputError(f"cannot write: {error.strerror or error}", str(path)) from None
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600; give the file the usual mode
        os.replace(tmp, path)
    except OSError as error:
        raise InputError(f"cannot write: {error.strerror or error}", str(path)) from None
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def write_json(path, obj, indent: int | None = 1) -> Path:
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(obj, indent=indent) + "\n")
    return Path(path)
