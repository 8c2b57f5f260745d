"""The output rules of lgts.io (every -o and every run file) and its readers' errors."""

from __future__ import annotations

import errno
import json
import os
import stat
import threading

import pytest

from lgts.errors import InputError, OutputError
from lgts.io import atomic_write, read_json, read_text, read_toml, write_file, write_json


def test_a_new_file_and_a_regular_file_are_replaced_atomically(tmp_path):
    path = tmp_path / "sub" / "out.txt"
    write_file(path, "one")
    write_file(path, b"two")
    assert path.read_text() == "two"
    assert [p.name for p in path.parent.iterdir()] == ["out.txt"]  # no temporary left


def test_a_symlink_is_followed_to_its_target(tmp_path):
    target = tmp_path / "target.txt"
    target.write_text("old")
    link = tmp_path / "link.txt"
    link.symlink_to(target)
    write_file(link, "new")
    assert link.is_symlink() and target.read_text() == "new"
    dangling = tmp_path / "dangling"
    dangling.symlink_to(tmp_path / "made.txt")
    write_file(dangling, "made")
    assert dangling.is_symlink() and (tmp_path / "made.txt").read_text() == "made"


def test_a_character_device_is_written_not_replaced():
    write_file("/dev/null", "nothing")
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="no /dev/full")
def test_a_full_device_is_an_error_and_stays_a_device():
    with pytest.raises(OutputError, match="/dev/full: cannot write: No space left on device"):
        write_file("/dev/full", "x")
    assert stat.S_ISCHR(os.stat("/dev/full").st_mode)


def test_a_fifo_is_written_to_its_reader(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    got = []
    reader = threading.Thread(target=lambda: got.append(fifo.read_bytes()))
    reader.start()
    write_file(fifo, "through the pipe")
    reader.join(timeout=10)
    assert got == [b"through the pipe"] and stat.S_ISFIFO(os.stat(fifo).st_mode)


def test_a_directory_is_named(tmp_path):
    with pytest.raises(OutputError, match=rf"^{tmp_path}: is a directory; name a file"):
        write_file(tmp_path, "x")


def test_a_parent_that_is_a_file_is_named(tmp_path):
    (tmp_path / "file").write_text("")
    with pytest.raises(OutputError, match=rf"^{tmp_path}/file/out.txt: cannot write: "):
        write_file(tmp_path / "file" / "out.txt", "x")


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes to read-only folders")
def test_a_read_only_folder_is_named(tmp_path):
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o555)
    try:
        with pytest.raises(OutputError, match="ro/out.txt: cannot write: Permission denied"):
            write_file(folder / "out.txt", "x")
    finally:
        folder.chmod(0o755)


@pytest.mark.parametrize("failing", ["write", "fsync", "replace"])
def test_a_full_disk_leaves_the_old_file_and_no_partial_one(tmp_path, monkeypatch, failing):
    path = tmp_path / "out.json"
    path.write_text("old")

    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    if failing == "write":
        real_fdopen = os.fdopen

        class Full:
            def __init__(self, fd, mode):
                self.fh = real_fdopen(fd, mode)

            def __enter__(self):
                return self

            def __exit__(self, *exc):
                self.fh.close()

            write = full

        monkeypatch.setattr(os, "fdopen", Full)
    else:
        monkeypatch.setattr(os, failing, full)
    with pytest.raises(OutputError, match=rf"{path}: cannot write: No space left on device"):
        atomic_write(path, "new" * 1000)
    monkeypatch.undo()
    assert path.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["out.json"]


def test_write_json_refuses_nan(tmp_path):
    with pytest.raises(InputError, match="cannot write as JSON: Out of range float"):
        write_json(tmp_path / "x.json", {"temperature": float("nan")})
    assert not (tmp_path / "x.json").exists()


@pytest.mark.parametrize("data,message", [
    (b"\xff\xfe{}", r"not a UTF-8 text file \(invalid start byte at byte 0\)"),
    (b"[" * 100_000, "nested too deeply"),
    (b'{"n": ' + b"9" * 5000 + b"}", "invalid JSON: Exceeds the limit"),
    (b'{"x": NaN}', "NaN is not a JSON number"),
    (b'{"x": 1,}', r":1:9: invalid JSON"),
    (b'{"a": {"paths": [], "paths": [1]}}', "invalid JSON: key 'paths' appears twice in one "
                                            "object"),
], ids=["binary", "deep", "huge-int", "nan", "syntax", "duplicate-key"])
def test_read_json_errors_name_the_file(tmp_path, data, message):
    path = tmp_path / "in.json"
    path.write_bytes(data)
    with pytest.raises(InputError, match=rf"^{path}.*{message}") as caught:
        read_json(path)
    assert str(caught.value).count(str(path)) == 1  # named once, not wrapped twice


@pytest.mark.parametrize("data,message", [
    (b"\xc3\x28 = 1", "not a UTF-8 text file"),
    (b"n = " + b"9" * 5000, "invalid TOML"),
    (b"a = " + b"[" * 5000, "invalid TOML"),
], ids=["binary", "huge-int", "deep"])
def test_read_toml_errors_name_the_file(tmp_path, data, message):
    path = tmp_path / "in.toml"
    path.write_bytes(data)
    with pytest.raises(InputError, match=rf"^{path}.*{message}"):
        read_toml(path)


def test_read_text_size_limit(tmp_path):
    path = tmp_path / "big.txt"
    path.write_text("x" * 11)
    with pytest.raises(InputError, match="larger than the limit of 10 bytes"):
        read_text(path, limit=10)
    assert json.loads('"ok"') == "ok"
