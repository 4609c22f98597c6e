"""Atomic writes: no temporaries left, the old file kept when writing fails, the usual permissions."""
from __future__ import annotations

import pytest

from graspcli.report import write_atomic


def test_write_atomic_leaves_no_temporaries(tmp_path):
    f = tmp_path / "sub" / "x.json"
    write_atomic(f, "one\n")
    write_atomic(f, "two\n")
    assert f.read_text() == "two\n"
    assert [p.name for p in f.parent.iterdir()] == ["x.json"]


def test_write_atomic_keeps_the_old_file_when_writing_fails(tmp_path, monkeypatch):
    f = tmp_path / "x.json"
    write_atomic(f, "old\n")
    import os

    def fail(*a, **k):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", fail)
    with pytest.raises(OSError):
        write_atomic(f, "new\n")
    assert f.read_text() == "old\n"
    assert [p.name for p in tmp_path.iterdir()] == ["x.json"]


def test_written_files_have_the_usual_permissions(tmp_path):
    import os
    import stat

    f = tmp_path / "x.json"
    write_atomic(f, "{}\n")
    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(f.stat().st_mode) == 0o666 & ~mask


def test_write_atomic_makes_a_missing_folder_and_writes_bytes_as_they_are(tmp_path):
    f = tmp_path / "a" / "b" / "x.bin"
    write_atomic(f, b"\x00\xff")
    write_atomic(tmp_path / "a" / "t.txt", "é\n")
    assert f.read_bytes() == b"\x00\xff"
    assert (tmp_path / "a" / "t.txt").read_bytes() == "é\n".encode("utf-8")
    assert sorted(p.name for p in (tmp_path / "a").iterdir()) == ["b", "t.txt"]


def test_a_short_write_is_completed(tmp_path, monkeypatch):
    """os.write may write less than asked (a signal, a nearly full disk): the rest follows."""
    import os

    real = os.write
    monkeypatch.setattr(os, "write", lambda fd, data: real(fd, bytes(data[:3])))
    f = tmp_path / "x.json"
    write_atomic(f, "0123456789\n")
    assert f.read_text() == "0123456789\n"


def test_a_failed_write_leaves_no_temporary(tmp_path, monkeypatch):
    import errno
    import os

    def full(fd, data):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, "write", full)
    with pytest.raises(OSError, match="No space"):
        write_atomic(tmp_path / "x.json", "{}\n")
    assert list(tmp_path.iterdir()) == []
