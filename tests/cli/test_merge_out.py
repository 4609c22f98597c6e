"""``graspcli merge -o``: the output folder is checked as every command checks it, and a failed write is one line."""
from __future__ import annotations

import errno
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from graspcli.batch import RunOptions, run_batch
from graspcli.batch.units import Shard
from graspcli.cli.app import app

from conftest import shard_specs


@pytest.fixture(scope="module")
def shards(tmp_path_factory) -> Path:
    """Four specs run as two shards into one folder, sh/."""
    d = tmp_path_factory.mktemp("merge-out")
    paths = shard_specs(d / "specs", 4)
    for i in (1, 2):
        assert run_batch(paths, RunOptions(out_dir=d / "sh", shard=Shard(i, 2))).exit_code == 0
    return d / "sh"


def cli(*args, **kw) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "graspcli", *map(str, args)], capture_output=True, text=True, **kw)


def _one_line(r: subprocess.CompletedProcess) -> str:
    assert "Traceback" not in r.stderr, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    return lines[0]


def test_out_is_a_file(shards, tmp_path):
    (tmp_path / "afile").write_text("")
    r = cli("merge", shards, "-o", tmp_path / "afile")
    assert r.returncode == 2
    assert _one_line(r) == f"{tmp_path / 'afile'}: -o: not a folder (a file of that name is in the way)"


def test_out_under_a_file(shards, tmp_path):
    (tmp_path / "afile").write_text("")
    r = cli("merge", shards, "-o", tmp_path / "afile" / "sub")
    assert r.returncode == 2
    assert _one_line(r) == f"{tmp_path / 'afile' / 'sub'}: -o: cannot create the folder: {tmp_path / 'afile'} is a file"


def test_out_dash_is_a_usage_error_not_a_folder_named_dash(shards, tmp_path):
    r = cli("merge", shards, "-o", "-", "-q", cwd=tmp_path)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert "Invalid value for -o/--out: merge writes summary.csv and the run's tables into a folder" in r.stderr
    assert r.stdout == "" and not (tmp_path / "-").exists()


@pytest.mark.skipif(sys.platform == "win32", reason="RLIMIT_FSIZE is POSIX")
def test_summary_too_large_is_one_line_naming_it_exit_1(shards, tmp_path):
    def limit() -> None:  # bash's ulimit -f 1: 1024 bytes, below this summary.csv (Python ignores SIGXFSZ)
        import resource

        resource.setrlimit(resource.RLIMIT_FSIZE, (1024, 1024))

    out = tmp_path / "m"
    r = cli("merge", shards, "-o", out, preexec_fn=limit)
    assert r.returncode == 1
    assert _one_line(r) == f"graspcli merge: {out / 'summary.csv'}: not written: File too large"
    assert [p.name for p in out.iterdir()] == []  # no summary.csv, no temporary


def test_table_write_failure_is_one_line_naming_it_exit_1(shards, tmp_path, monkeypatch):
    from graspcli.report import tables

    def full(self, table):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(tables.TableStreams, "_open", full)
    out = tmp_path / "m"
    r = CliRunner().invoke(app, ["merge", str(shards), "-o", str(out), "-q"])
    assert r.exit_code == 1 and isinstance(r.exception, SystemExit), r.exception  # not an uncaught OSError
    assert r.output.strip().splitlines() == [
        f"graspcli merge: {out / 'summary.grasp.csv'}: not written: No space left on device"]  # no --resume hint
    assert (out / "summary.csv").is_file()  # complete: it was written before the tables


@pytest.mark.skipif(sys.platform == "win32", reason="runs are not locked where fcntl is missing")
def test_a_folder_a_run_is_writing_into_is_refused(shards, tmp_path):
    # merge ignored the folder's lock: the running batch then replaced the merged summary.csv without a word
    from graspcli.batch.lock import output_lock

    out = tmp_path / "busy"
    with output_lock(out):
        r = cli("merge", shards, "-o", out)
    assert r.returncode == 2
    assert "another graspcli run is writing to this folder" in _one_line(r)
    assert not (out / "summary.csv").exists()
    r = cli("merge", shards, "-o", out, "-q")  # once the run is over
    assert r.returncode == 0 and (out / "summary.csv").is_file(), r.stderr
