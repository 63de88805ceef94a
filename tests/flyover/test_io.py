"""The one output rule (flyover.core.io): what each kind of output path gets, through the writer and
through a command."""

import errno
import os
import socket
import stat
import subprocess
import sys
from pathlib import Path

import pytest

import flyover.core.io
from flyover.core.errors import InputError
from flyover.core.io import atomic_path, check_output, write_json
from flyover.instances import save
from tests.conftest import tiny_instance

ROOT = os.geteuid() == 0


@pytest.fixture(scope="module")
def tiny_file(tmp_path_factory):
    return save(tiny_instance(5, 4, 4, levels=4), tmp_path_factory.mktemp("io") / "tiny.mat")


def test_a_symlink_is_written_through_and_stays_a_link(tmp_path):
    target = tmp_path / "real.json"
    target.write_text("old\n")
    link = tmp_path / "link.json"
    link.symlink_to(target)
    write_json(link, {"a": 1})
    assert link.is_symlink() and os.readlink(link) == str(target)
    assert target.read_text() == '{\n "a": 1\n}\n'


def test_a_dangling_symlink_creates_its_target(tmp_path):
    link = tmp_path / "link.json"
    link.symlink_to(tmp_path / "made.json")
    write_json(link, [1])
    assert link.is_symlink() and (tmp_path / "made.json").read_text() == "[\n 1\n]\n"


def test_an_existing_file_keeps_its_permission_bits(tmp_path):
    out = tmp_path / "private.json"
    out.write_text("{}")
    out.chmod(0o600)
    write_json(out, {"b": 2})
    assert stat.S_IMODE(out.stat().st_mode) == 0o600 and "2" in out.read_text()


def test_a_read_only_file_is_refused_and_left_alone(tmp_path):
    out = tmp_path / "frozen.json"
    out.write_text("keep")
    out.chmod(0o444)
    with pytest.raises(InputError, match="is read-only") as error:
        write_json(out, {"c": 3})
    assert str(out) in str(error.value)
    assert out.read_text() == "keep" and stat.S_IMODE(out.stat().st_mode) == 0o444


def test_a_fifo_and_a_socket_are_refused(tmp_path):
    fifo = tmp_path / "pipe.json"
    os.mkfifo(fifo)
    with pytest.raises(InputError, match="named pipe"):
        check_output(fifo)
    sock_path = tmp_path / "s.json"
    with socket.socket(socket.AF_UNIX) as sock:
        sock.bind(str(sock_path))
        with pytest.raises(InputError, match="socket"):
            write_json(sock_path, {})
    assert stat.S_ISFIFO(fifo.stat().st_mode) and stat.S_ISSOCK(sock_path.stat().st_mode)


def full_device(tmp_path) -> Path:
    """A node of the full device: a private one when it can be made (as root), else /dev/full,
    which an unprivileged process could not replace anyway."""
    if ROOT:
        node = tmp_path / "full"
        os.mknod(node, 0o666 | stat.S_IFCHR, os.stat("/dev/full").st_rdev)
        return node
    return Path("/dev/full")


def test_a_device_is_refused_and_stays_a_device(tmp_path):
    device = full_device(tmp_path)
    with pytest.raises(InputError, match="is a device"):
        write_json(device, {})
    assert stat.S_ISCHR(device.stat().st_mode)
    assert [p.name for p in device.parent.iterdir() if p.name.startswith(".")] == []


# The next two write to the system's own /dev/null and /dev/stdout: each first asks the rule what
# the path is, so that a regression fails the test before anything could replace them.


def test_the_null_device_takes_the_output_and_stays_the_null_device():
    assert flyover.core.io._target(os.devnull).kind == "null"
    before = os.stat(os.devnull)
    write_json(os.devnull, {"d": 4})
    after = os.stat(os.devnull)
    assert stat.S_ISCHR(after.st_mode) and after.st_rdev == before.st_rdev and after.st_ino == before.st_ino


def test_dev_stdout_streams_the_finished_output(capfd):
    assert flyover.core.io._target("/dev/stdout").kind == "stream"
    print("before", flush=True)
    write_json("/dev/stdout", {"e": 5})
    assert capfd.readouterr().out == 'before\n{\n "e": 5\n}\n'
    assert os.path.islink("/dev/stdout")


def test_a_full_disk_is_one_line_and_leaves_no_file(tmp_path, monkeypatch):
    out = tmp_path / "out.json"
    out.write_text("previous")

    def full(self, *args, **kwargs):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(Path, "write_text", full)
    with pytest.raises(InputError, match="No space left on device") as error:
        write_json(out, {"f": 6})
    assert str(out) in str(error.value)
    monkeypatch.undo()
    assert out.read_text() == "previous" and sorted(p.name for p in tmp_path.iterdir()) == ["out.json"]


def test_a_failed_block_leaves_no_file(tmp_path):
    out = tmp_path / "d" / "never.json"
    with pytest.raises(RuntimeError):
        with atomic_path(out) as tmp:
            tmp.write_text("half")
            raise RuntimeError("the work failed")
    assert not out.exists() and list((tmp_path / "d").iterdir()) == []


def test_an_empty_name_is_refused():
    with pytest.raises(InputError, match="empty output file name"):
        check_output("")


# -- through the command -----------------------------------------------------------------------


def test_exact_refuses_a_device_before_any_work(tmp_path, capsys, tiny_file):
    from flyover.cli import main

    device = full_device(tmp_path)
    assert main(["exact", "--instance", str(tiny_file), "--out", str(device), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(device) in err and "is a device" in err
    assert stat.S_ISCHR(device.stat().st_mode)


def test_a_full_stdout_is_one_line(tiny_file):
    """``flyover instances info --json FILE > /dev/full``: the error, once, and exit 2."""
    with open("/dev/full", "w") as full:
        done = subprocess.run(
            [sys.executable, "-m", "flyover", "instances", "info", "--json", str(tiny_file)],
            stdout=full,
            stderr=subprocess.PIPE,
            text=True,
            timeout=120,
        )
    assert done.returncode == 2, done.stderr
    assert done.stderr.splitlines() == ["flyover instances: error: standard output: No space left on device"]


def test_error_messages_show_plain_numbers_not_numpy_reprs():
    import numpy as np

    from flyover.core.errors import InputError

    error = InputError(f"nadir {np.float64(4.43)!r} below ideal {np.float32(5.5)!r} at {np.int64(3)!r}", "box.json")
    assert str(error) == "box.json: nadir 4.43 below ideal 5.5 at 3"


def test_a_per_object_value_is_made_once_and_never_taken_for_another_object():
    import gc

    from flyover.core.cache import PerObject

    class Key:
        pass

    made = []
    cache = PerObject(2)
    a, b = Key(), Key()
    assert cache.get(a, lambda k: made.append(k) or len(made)) == 1
    assert cache.get(a, lambda k: made.append(k) or len(made)) == 1 and len(made) == 1
    assert cache.get(b, lambda k: made.append(k) or len(made)) == 2
    address = id(a)
    del a
    gc.collect()
    c = Key()  # may reuse a's address: it is another object
    value = cache.get(c, lambda k: made.append(k) or len(made))
    assert value == 3 and (id(c) != address or len(made) == 3)
    cache.get(Key(), lambda k: 0)  # a third key: the oldest goes (at most 2 kept)
    assert len(cache._values) == 2
