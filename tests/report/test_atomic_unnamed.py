"""Atomic writes through unnamed files (Linux O_TMPFILE): no temporary name for a new file, the rename path elsewhere."""
from __future__ import annotations

import os
import stat

import pytest

from graspcli.report import atomic
from graspcli.report.atomic import write_atomic

unnamed = pytest.mark.skipif(not atomic._UNNAMED, reason="no unnamed files (O_TMPFILE) on this system")


def _no_temporary_names(monkeypatch):
    def refuse(*a, **k):
        raise AssertionError("a temporary name was made")

    monkeypatch.setattr(atomic, "_open_temporary", refuse)


@unnamed
def test_a_new_file_is_written_without_a_temporary_name(tmp_path, monkeypatch):
    _no_temporary_names(monkeypatch)
    f = tmp_path / "new" / "x.report.json"
    write_atomic(f, "ü\n")
    write_atomic(str(tmp_path / "new" / "y.bin"), b"\x00\xff")
    assert f.read_bytes() == "ü\n".encode() and (tmp_path / "new" / "y.bin").read_bytes() == b"\x00\xff"
    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(f.stat().st_mode) == 0o666 & ~mask
    assert sorted(p.name for p in f.parent.iterdir()) == ["x.report.json", "y.bin"]


@unnamed
def test_an_existing_file_is_replaced_whole(tmp_path, monkeypatch):
    f = tmp_path / "x.json"
    write_atomic(f, "old\n")
    old_inode = f.stat().st_ino
    write_atomic(f, "new\n")
    assert f.read_text() == "new\n" and f.stat().st_ino != old_inode  # a new file took the name: never rewritten
    assert [p.name for p in tmp_path.iterdir()] == ["x.json"]


@unnamed
def test_a_write_interrupted_before_its_link_leaves_nothing(tmp_path, monkeypatch):
    def interrupted(fd, data):
        raise KeyboardInterrupt

    monkeypatch.setattr(os, "write", interrupted)
    with pytest.raises(KeyboardInterrupt):
        write_atomic(tmp_path / "x.json", "{}\n")
    assert list(tmp_path.iterdir()) == []


def test_without_unnamed_files_the_rename_path_writes_the_same(tmp_path, monkeypatch):
    monkeypatch.setattr(atomic, "_open_unnamed", lambda folder: None)  # a file system without O_TMPFILE
    f = tmp_path / "sub" / "x.json"
    write_atomic(f, "one\n")
    write_atomic(f, "two\n")
    assert f.read_text() == "two\n" and [p.name for p in f.parent.iterdir()] == ["x.json"]


@unnamed
def test_a_file_system_that_refuses_unnamed_files_takes_the_rename_path(tmp_path, monkeypatch):
    import errno

    real = os.open
    refused = []

    def no_tmpfile(path, flags, *a, **k):
        if (flags & atomic._O_TMPFILE) == atomic._O_TMPFILE:
            refused.append(path)
            raise OSError(errno.EOPNOTSUPP, os.strerror(errno.EOPNOTSUPP), path)
        return real(path, flags, *a, **k)

    monkeypatch.setattr(os, "open", no_tmpfile)
    write_atomic(tmp_path / "x.json", "{}\n")
    assert refused == [str(tmp_path)]
    assert (tmp_path / "x.json").read_text() == "{}\n" and [p.name for p in tmp_path.iterdir()] == ["x.json"]


@unnamed
def test_a_system_that_refuses_the_link_takes_the_rename_path(tmp_path, monkeypatch):
    import errno

    def no_link(*a, **k):
        raise OSError(errno.EPERM, os.strerror(errno.EPERM))

    monkeypatch.setattr(os, "link", no_link)
    write_atomic(tmp_path / "x.json", "one\n")
    write_atomic(tmp_path / "x.json", "two\n")
    assert (tmp_path / "x.json").read_text() == "two\n" and [p.name for p in tmp_path.iterdir()] == ["x.json"]
