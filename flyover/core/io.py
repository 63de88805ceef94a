"""Output writing, one rule for every command: a file is either complete or absent, and a problem
is a one-line error naming the file.

What ``--out PATH`` (and every other output) does, by what PATH is:

- a regular file or a missing one: written atomically (a temporary file next to it, moved into
  place once complete); an existing file keeps its permission bits; a read-only one is refused;
- a symbolic link: followed, and its final target written by the rule above (the link stays);
  a writer of files inside a folder (``follow_links=False``: the dataset's ``--out DIR``, the
  stages' data folders) replaces a link planted there with its file instead, never its target;
- a standard stream named as a file (``/dev/stdout``, ``/dev/stderr``, ``/dev/fd/N``,
  ``/proc/self/fd/N``, as in ``--out >(gzip > f.gz)``): streaming is what is asked for, so the
  complete output is written to that open stream once it is finished;
- the null device: the output is made and discarded (the device is left alone);
- any other device (``/dev/full``, a disk, a terminal), a named pipe (FIFO), a socket, a directory:
  refused before any work, since a device or pipe cannot take a complete-or-absent file.
"""

from __future__ import annotations

import fcntl
import json
import os
import re
import stat
import sys
import tempfile
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from flyover.core.errors import InputError

_UMASK = os.umask(0)
os.umask(_UMASK)
_STREAM_NAME = re.compile(r"^/(?:dev/(?:stdout|stderr|fd/\d+)|proc/self/fd/\d+)$")
_STREAM_FDS = {"/dev/stdout": 1, "/dev/stderr": 2}


@dataclass(frozen=True)
class _Target:
    """Where an output goes: ``kind`` is "file" (``path`` the regular file to replace or create,
    ``mode`` the permission bits it keeps, None for a new file), "stream" (``fd``) or "null"."""

    kind: str
    path: Path | None = None
    mode: int | None = None
    fd: int | None = None


def check_output(path) -> Path:
    """Fail early, before any work, if ``path`` cannot take an output by the module's rule.
    Nothing is created: the missing folders are made only when the file is written."""
    _target(path)
    return Path(path)


# The longest file name most file systems take (bytes), and the random part mkstemp adds.
NAME_MAX = 255
_RANDOM = 8


# Folders whose files the project writes itself (the study's data and results: flyover.pipeline.layout
# names them), relative to the current folder when relative: a symbolic link there is replaced,
# never followed, whatever the writer asks.
_OWN_FOLDERS: set[str] = set()


def own_folders(*folders) -> None:
    _OWN_FOLDERS.update(str(f) for f in folders)


def in_own_folder(name) -> bool:
    path = Path(os.path.abspath(name))
    return any(path.is_relative_to(os.path.abspath(folder)) for folder in _OWN_FOLDERS)


# links a reader has already named as damage (in its own line): their replacement says nothing more
_LINKS_SAID: set[str] = set()


def link_said(path) -> None:
    """Note that the link at ``path`` was named by whoever read it: its writer replaces it quietly."""
    _LINKS_SAID.add(os.path.abspath(path))


def _say_replaced(name) -> None:
    if os.path.abspath(name) in _LINKS_SAID:
        _LINKS_SAID.discard(os.path.abspath(name))
        return
    print(f"{name}: a symbolic link: replaced by the file, its target left alone", file=sys.stderr, flush=True)


def open_to_append(path):
    """``path`` opened to append text: a symbolic link there is replaced by a new file (said in one
    line), never appended through."""
    if os.path.islink(path):
        os.unlink(path)
        _say_replaced(path)
    return open(path, "a")


def _target(path, follow_links: bool = True) -> _Target:
    name = str(path)
    if not name:
        raise InputError("an empty output file name")
    if _STREAM_NAME.match(name):
        return _stream(name)
    if (not follow_links or in_own_folder(name)) and os.path.islink(name):  # a planted link: replaced
        own = Path(os.path.abspath(name))
        _check_folder(own, name)
        _say_replaced(name)
        return _Target("file", own)
    real = Path(os.path.realpath(name))
    try:
        info = os.stat(real)
    except (FileNotFoundError, NotADirectoryError):
        return _new_file(real, name)
    except OSError as error:
        raise InputError(f"cannot write: {error.strerror or error}", name) from None
    if stat.S_ISREG(info.st_mode):
        if not info.st_mode & 0o222 or not os.access(real, os.W_OK):
            raise InputError("is read-only", name)
        _check_folder(real, name)
        return _Target("file", real, mode=stat.S_IMODE(info.st_mode))
    if stat.S_ISDIR(info.st_mode):
        raise InputError("is a directory, not a file", name)
    if stat.S_ISCHR(info.st_mode) and _is_null_device(info):
        return _Target("null")
    kind = (
        "a device"
        if stat.S_ISCHR(info.st_mode) or stat.S_ISBLK(info.st_mode)
        else "a named pipe (FIFO)"
        if stat.S_ISFIFO(info.st_mode)
        else "a socket"
        if stat.S_ISSOCK(info.st_mode)
        else "not a regular file"
    )
    raise InputError(f"is {kind}, not a regular file: write to a file instead", name)


def _stream(name: str) -> _Target:
    fd = _STREAM_FDS.get(name) or int(name.rsplit("/", 1)[1])
    try:
        os.fstat(fd)
    except OSError:
        raise InputError("names no open stream of this process", name) from None
    return _Target("stream", fd=fd)


def _is_null_device(info: os.stat_result) -> bool:
    try:
        return info.st_rdev == os.stat(os.devnull).st_rdev
    except OSError:
        return False


def _new_file(real: Path, name: str) -> _Target:
    existing = next((p for p in real.parents if p.exists()), None)
    if existing is not None and not existing.is_dir():
        raise InputError(f"cannot create its folder: {existing} is a file", name)
    if existing is not None and not os.access(existing, os.W_OK | os.X_OK):
        if existing == real.parent:
            raise InputError("its folder is not writable", name)
        raise InputError(f"cannot create its folder: {existing} is not writable", name)
    return _Target("file", real)


def _check_folder(real: Path, name: str) -> None:
    """Replacing a file needs its folder writable, as creating one does."""
    if not os.access(real.parent, os.W_OK | os.X_OK):
        raise InputError("its folder is not writable", name)


def _temporary_prefix(name: str, suffix: str) -> str:
    """``.NAME.`` cut so that the temporary name (prefix, random part, suffix) fits NAME_MAX bytes."""
    room = NAME_MAX - _RANDOM - len(os.fsencode(suffix)) - 2
    base = os.fsencode(Path(name).name)
    if len(base) > room:
        base = base[:room].decode("utf-8", "ignore").encode() if _is_utf8(base) else base[:room]
    return "." + os.fsdecode(base) + "."


def _is_utf8(data: bytes) -> bool:
    try:
        data.decode("utf-8")
    except UnicodeDecodeError:
        return False
    return True


@contextmanager
def atomic_path(path, follow_links: bool = True):
    """Yield a temporary path to write the output to; it takes the place ``path`` names (by the
    module's rule) only if the block succeeds, and is removed in every case. ``follow_links=False``
    (a file inside a folder the writer owns) replaces a symbolic link at ``path`` itself."""
    name = str(path)
    target = _target(path, follow_links)
    folder = target.path.parent if target.kind == "file" and target.path is not None else None
    if folder is not None:
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            raise InputError(f"cannot create its folder: {error.strerror or error}", name) from None
    suffix = Path(name).suffix
    suffix = suffix if len(os.fsencode(suffix)) <= 16 else ""
    try:
        fd, tmp = tempfile.mkstemp(prefix=_temporary_prefix(name, suffix), suffix=suffix, dir=folder)
    except OSError as error:
        raise InputError(f"cannot write: {error.strerror or error}", name) from None
    os.close(fd)
    try:
        yield Path(tmp)
        _deliver(Path(tmp), target)
    except OSError as error:
        raise InputError(f"cannot write: {error.strerror or error}", name) from None
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def _deliver(tmp: Path, target: _Target) -> None:
    if target.kind == "file":
        assert target.path is not None
        os.chmod(tmp, target.mode if target.mode is not None else 0o666 & ~_UMASK)
        os.replace(tmp, target.path)
    elif target.kind == "stream":
        for stream in (sys.stdout, sys.stderr):  # what was printed before comes first
            stream.flush()
        data = memoryview(tmp.read_bytes())
        assert target.fd is not None
        while data:
            data = data[os.write(target.fd, data) :]


def write_json(path, obj, indent: int | None = 1, follow_links: bool = True) -> Path:
    with atomic_path(path, follow_links) as tmp:
        tmp.write_text(json.dumps(obj, indent=indent) + "\n")
    return Path(path)


def copy_file(source, path, follow_links: bool = True) -> Path:
    """Copy ``source`` to ``path`` by the module's rule (complete or absent)."""
    import shutil

    with atomic_path(path, follow_links) as tmp:
        shutil.copyfile(source, tmp)
    return Path(path)


LOCK_FILE = ".lock"


class FolderInUse(InputError):
    """Another process holds the folder: refused, and the folder is not this process's to clean."""


@contextmanager
def locked_folder(folder):
    """Hold ``folder`` for this process while the block runs; a second process (or a second
    holder in this one) is refused in one line naming the holder's PID. The lock is the kernel's
    (flock), so a killed holder leaves no stale lock behind."""
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        if os.path.islink(folder / LOCK_FILE):  # planted: never written through
            os.unlink(folder / LOCK_FILE)
        lock = open(folder / LOCK_FILE, "a+")
    except OSError as error:
        raise InputError(f"cannot use the folder: {error.strerror or error}", str(folder)) from None
    with lock:
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            lock.seek(0)
            holder = lock.read().strip() or "unknown"
            raise FolderInUse(f"in use by PID {holder} (another run works in this folder)", str(folder)) from None
        lock.seek(0)
        lock.truncate()
        lock.write(f"{os.getpid()}\n")
        lock.flush()
        try:
            yield folder
        finally:
            lock.seek(0)
            lock.truncate()
            fcntl.flock(lock, fcntl.LOCK_UN)
