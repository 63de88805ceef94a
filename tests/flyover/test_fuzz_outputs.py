"""Every kind of output path, generated (hypothesis), through each writer (JSON, the .mat writer,
``flyover instances generate``): a regular file (new or existing, any mode), a missing folder,
a directory, symbolic links (to a file, to nothing, chained, to a directory, to a FIFO), a FIFO,
a socket, a device, the null device, an open stream (``/dev/fd/N``), a read-only file, a path
below a file, a full disk, an empty name. Each is either written by the rule of ``flyover.core.io``
(complete content, links kept, permission bits kept) or refused in one line naming the path,
with the thing at the path left as it was and no temporary file left behind."""

import contextlib
import errno
import io
import json
import os
import socket
import stat
import tempfile
from pathlib import Path

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import flyover.core.io
from flyover.cli import main
from flyover.core.errors import InputError
from flyover.core.io import write_json
from flyover.instances import load, save
from tests.conftest import tiny_instance

ROOT = os.geteuid() == 0
INSTANCE = tiny_instance(2, 3, 3, levels=3)
WRITTEN = (
    "regular new",
    "regular existing",
    "missing folder",
    "symlink to file",
    "symlink to nothing",
    "symlink chain",
    "null device",
    "open stream",
)
REFUSED = (
    "directory",
    "symlink to directory",
    "symlink to fifo",
    "fifo",
    "socket",
    "device",
    "read-only file",
    "below a file",
    "full disk",
    "empty name",
)


def node(path: Path):
    """What is at ``path`` (not following a last link): kind, mode, content or link target."""
    try:
        info = os.lstat(path)
    except FileNotFoundError:
        return None
    if stat.S_ISLNK(info.st_mode):
        return "link", os.readlink(path)
    content = Path(path).read_bytes() if stat.S_ISREG(info.st_mode) else None
    return stat.S_IFMT(info.st_mode), stat.S_IMODE(info.st_mode), info.st_rdev, content


def make(kind: str, folder: Path, suffix: str, mode: int, depth: int):
    """(path to write, the file the content should land in or None, what else to keep an eye on)."""
    name = folder / f"out{suffix}"
    if kind == "regular new":
        return name, name
    if kind in ("regular existing", "read-only file", "full disk"):
        name.write_bytes(b"previous")
        name.chmod(0o444 if kind == "read-only file" else mode)
        return name, name
    if kind == "missing folder":
        deep = folder.joinpath(*[f"d{i}" for i in range(depth)]) / f"out{suffix}"
        return deep, deep
    if kind == "directory":
        name.mkdir()
        return name, None
    if kind.startswith("symlink"):
        target = {
            "symlink to file": folder / f"real{suffix}",
            "symlink to nothing": folder / f"made{suffix}",
            "symlink chain": folder / f"real{suffix}",
            "symlink to directory": folder / "dir",
            "symlink to fifo": folder / "fifo",
        }[kind]
        if kind in ("symlink to file", "symlink chain"):
            target.write_bytes(b"previous")
        elif kind == "symlink to directory":
            target.mkdir()
        elif kind == "symlink to fifo":
            os.mkfifo(target)
        if kind == "symlink chain":
            (folder / f"middle{suffix}").symlink_to(target)
            name.symlink_to(folder / f"middle{suffix}")
        else:
            name.symlink_to(target)
        return name, target if kind in ("symlink to file", "symlink to nothing", "symlink chain") else None
    if kind == "fifo":
        os.mkfifo(name)
        return name, None
    if kind == "socket":
        sock = socket.socket(socket.AF_UNIX)
        sock.bind(str(name))
        sock.close()
        return name, None
    if kind in ("device", "null device"):
        device = "/dev/full" if kind == "device" else os.devnull
        if not ROOT:  # cannot make a node; the system's own cannot be replaced by this user either
            return Path(device), None
        os.mknod(name, 0o666 | stat.S_IFCHR, os.stat(device).st_rdev)
        return name, None
    if kind == "below a file":
        (folder / "plain").write_text("x")
        return folder / "plain" / f"out{suffix}", None
    if kind == "empty name":
        return Path(""), None
    if kind == "open stream":  # named by the test, after the stream is opened
        return None, None
    raise AssertionError(kind)


@contextlib.contextmanager
def full_disk(active: bool):
    """Every write to a file fails as on a full disk (the write, not the open, as the kernel does)."""
    if not active:
        yield
        return
    real_write = os.write

    def write(fd, data):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    import builtins

    real_open = builtins.open

    class Full(io.FileIO):
        def write(self, data):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    def open_full(file, mode="r", *args, **kwargs):
        if any(m in mode for m in "wax+"):
            raw = Full(file, mode.replace("b", "").replace("t", "") or "w")
            return io.TextIOWrapper(io.BufferedWriter(raw)) if "b" not in mode else io.BufferedWriter(raw)
        return real_open(file, mode, *args, **kwargs)

    os.write, builtins.open, io.open = write, open_full, open_full
    try:
        yield
    finally:
        os.write, builtins.open, io.open = real_write, real_open, real_open


def write_with(writer: str, path):
    """Write through ``writer``; (exit code, stderr) for the command, else None or the InputError."""
    if writer == "command":
        err = io.StringIO()
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
            code = main(["instances", "generate", "--size", "3", "--levels", "3", "--out", str(path)])
        return code, err.getvalue()
    try:
        if writer == "json":
            write_json(path, {"front": [1, 2, 3]})
        else:
            save(INSTANCE, path)
    except InputError as error:
        return 2, f"{error}\n"
    return 0, ""


def content_is_right(writer: str, file: Path) -> bool:
    if writer == "json":
        return json.loads(file.read_text()) == {"front": [1, 2, 3]}
    inst = load(file)
    return inst.shape == (3, 3) if writer == "command" else np.array_equal(inst.risk, INSTANCE.risk)


@settings(max_examples=300, deadline=None)
@given(
    kind=st.sampled_from(WRITTEN + REFUSED),
    writer=st.sampled_from(("json", "mat", "command")),
    mode=st.sampled_from((0o600, 0o640, 0o644, 0o664, 0o666)),
    depth=st.integers(1, 3),
)
def test_every_output_path_is_written_by_the_rule_or_refused_in_one_line(kind, writer, mode, depth):
    with tempfile.TemporaryDirectory() as temp:
        folder = Path(temp)
        suffix = ".json" if writer == "json" else ".mat"
        path, lands_in = make(kind, folder, suffix, mode, depth)
        stream = None
        if kind == "open stream":
            stream = tempfile.TemporaryFile()
            path = Path(f"/dev/fd/{stream.fileno()}")
            if writer == "command":  # the command asks for a .mat name: the stream has none
                stream.close()
                return
        before = {p: node(p) for p in folder.rglob("*")}
        with full_disk(kind == "full disk"):
            code, err = write_with(writer, path)
        after = {p: node(p) for p in folder.rglob("*")}
        if kind in REFUSED or (kind == "null device" and writer == "command" and not ROOT):  # no .mat name
            lines = err.splitlines()
            assert code == 2 and len(lines) == 1, (kind, writer, err)
            assert kind == "empty name" or f"{path}: " in lines[0], (kind, lines[0])
            assert "Traceback" not in err and after == before, (kind, writer)
            return
        assert code == 0 and err == "", (kind, writer, err)
        leftovers = [p for p in after if p.name.startswith(".") and p not in before]
        assert leftovers == [], leftovers
        if kind == "open stream":
            stream.seek(0)
            data = stream.read()
            stream.close()
            assert (writer == "json" and json.loads(data) == {"front": [1, 2, 3]}) or data[:6] == b"MATLAB"
            return
        if kind == "null device":
            assert after == before and flyover.core.io._target(path).kind == "null"
            return
        assert content_is_right(writer, lands_in)
        for p, was in before.items():  # links stay links to the same target
            if was and was[0] == "link":
                assert after[p] == was
        if kind == "regular existing":
            assert stat.S_IMODE(lands_in.stat().st_mode) == mode
