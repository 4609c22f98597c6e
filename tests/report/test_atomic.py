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
