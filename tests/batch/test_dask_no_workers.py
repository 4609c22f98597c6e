"""A Dask scheduler without workers: the run says so, waits for workers, and ends in one timeout if one is set."""
from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import pytest

from graspcli.batch import RunOptions, executors, run_batch
from graspcli.batch.executors import NoWorkersNotice

from conftest import ROOT, shard_specs

distributed = pytest.importorskip("distributed")


# -- the notice's rule, on a clock of its own ------------------------------------------------------------------------

class _Scheduler:
    """What the notice asks: a worker count, counted."""

    def __init__(self, workers: int) -> None:
        self.workers, self.asked = workers, 0

    def count(self) -> int:
        self.asked += 1
        return self.workers


def test_the_notice_is_one_line_per_spell_without_workers(monkeypatch):
    monkeypatch.setattr(executors, "NO_WORKERS_WARN_SECONDS", 60.0)
    monkeypatch.setattr(executors, "NO_WORKERS_REPEAT_SECONDS", 600.0)
    now = [0.0]
    lines: list[str] = []
    sched = _Scheduler(2)
    notice = NoWorkersNotice("tcp://10.0.0.5:8786", sched.count, lines.append, workers=2, clock=lambda: now[0])

    for _ in range(100):  # tasks finishing: nothing asked, nothing said
        notice.finished()
    assert sched.asked == 0 and lines == []

    sched.workers = 0  # the workers are killed
    for t in range(5, 125, 5):  # a poll every 5 s while nothing finishes
        now[0] = t
        notice.idle(4)
    assert lines == ["graspcli: the Dask scheduler tcp://10.0.0.5:8786 has had no workers for 60 s; 4 tasks are "
                     "waiting for one. graspcli keeps waiting for workers to join (Ctrl-C stops it; the reports "
                     "already written are kept)"]

    now[0] = 65 + 595  # the same spell, not yet ten minutes after its line: nothing more
    notice.idle(1)
    assert len(lines) == 1
    now[0] = 65 + 600  # ten minutes after it: said again
    notice.idle(1)
    assert len(lines) == 2 and "for 660 s; 1 task is waiting" in lines[1]

    sched.workers = 3  # workers are back, then leave again: a new spell, a new line
    now[0] += 5
    notice.idle(1)
    assert lines[2] == "graspcli: the Dask scheduler tcp://10.0.0.5:8786 has 3 workers again; the batch goes on"
    sched.workers = 0
    for _ in range(13):
        now[0] += 5
        notice.idle(1)
    assert len(lines) == 4 and "no workers for 60 s" in lines[3]

    sched.workers, asked = 2, sched.asked
    notice.finished()  # a task ran after a notice: asked once, told
    assert sched.asked == asked + 1
    assert lines[4] == "graspcli: the Dask scheduler tcp://10.0.0.5:8786 has 2 workers again; the batch goes on"


def test_a_scheduler_without_workers_from_the_start_counts_from_then():
    now = [0.0]
    lines: list[str] = []
    notice = NoWorkersNotice("tcp://h:1", lambda: 0, lines.append, workers=0, clock=lambda: now[0])
    now[0] = executors.NO_WORKERS_WARN_SECONDS
    notice.idle(2)
    assert len(lines) == 1 and f"no workers for {executors.NO_WORKERS_WARN_SECONDS:.0f} s" in lines[0]


def test_the_scheduler_is_polled_only_every_few_seconds(monkeypatch):
    monkeypatch.setattr(executors, "NO_WORKERS_WARN_SECONDS", 60.0)
    assert NoWorkersNotice.poll_seconds() == executors.NO_WORKERS_POLL_SECONDS
    monkeypatch.setattr(executors, "NO_WORKERS_WARN_SECONDS", 1.0)
    assert NoWorkersNotice.poll_seconds() == 0.25


# -- a real scheduler on 127.0.0.1 -----------------------------------------------------------------------------------

def _cluster(n_workers: int):
    """A scheduler (and worker threads) in this process, on 127.0.0.1 (its HTTP server too); its logs silenced."""
    return distributed.LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=False, protocol="tcp",
                                    host="127.0.0.1", dashboard_address="127.0.0.1:0", silence_logs=50)


def test_a_run_says_its_scheduler_has_no_workers_and_finishes_once_one_joins(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(executors, "NO_WORKERS_WARN_SECONDS", 1.0)
    paths = shard_specs(tmp_path / "specs", 12)
    with _cluster(0) as cluster:
        said = executors._stderr_line

        def say_then_start_a_worker(text: str) -> None:  # the line is written, then a worker joins
            said(text)
            if "no workers" in text:
                cluster.scale(1)

        monkeypatch.setattr(executors, "_stderr_line", say_then_start_a_worker)
        t0 = time.monotonic()
        res = run_batch(paths, RunOptions(out_dir=tmp_path / "out", engine="dask", scheduler=cluster.scheduler_address))
        seconds = time.monotonic() - t0
    err = capsys.readouterr().err.splitlines()
    notices = [line for line in err if "no workers" in line]
    assert notices == [f"graspcli: the Dask scheduler {cluster.scheduler_address} has had no workers for 1 s; "
                       "2 tasks are waiting for one. graspcli keeps waiting for workers to join (Ctrl-C stops it; "
                       "the reports already written are kept)"]
    assert f"graspcli: the Dask scheduler {cluster.scheduler_address} has 1 worker again; the batch goes on" in err
    assert res.exit_code == 0 and res.counts() == {"ok": 12, "invalid": 0, "failed": 0}
    assert sorted(p.name for p in (tmp_path / "out").glob("*.report.json")) == sorted(
        f"s{i}.report.json" for i in range(12))
    assert seconds < 15


def test_no_workers_timeout_fails_the_specs_not_run_and_keeps_the_others(tmp_path, monkeypatch):
    import dask

    paths = shard_specs(tmp_path / "specs", 48)  # 6 tasks of 8 specs, 4 of them sent at once
    with dask.config.set({"distributed.scheduler.no-workers-timeout": "1s"}):
        cluster = _cluster(1)
    with cluster, distributed.Client(cluster) as client:

        def first_then_none(outcome) -> None:  # the first task's outcomes are in: the worker goes
            if len(client.nthreads()):
                cluster.scale(0)
                deadline = time.monotonic() + 10
                while client.nthreads() and time.monotonic() < deadline:
                    time.sleep(0.02)

        t0 = time.monotonic()
        res = run_batch(paths, RunOptions(out_dir=tmp_path / "out", engine="dask"), on_outcome=first_then_none,
                        client=client)
        seconds = time.monotonic() - t0
    counts = res.counts()
    assert counts["ok"] >= 8 and counts["failed"] >= 16 and counts["ok"] + counts["failed"] == 48, counts
    assert res.exit_code == 1
    for o in res.outcomes:
        if o.state == "ok":  # its report stays, complete
            report = next(f for f in o.files if f.endswith(".report.json"))
            assert json.loads(Path(report).read_text())["status"] == "ok"
        else:
            assert len(o.lines) == 1 and ": failed: not run: the Dask scheduler tcp://127.0.0.1:" in o.lines[0]
            assert "no-workers-timeout (1 s)" in o.lines[0]
            assert "worker was lost" not in o.lines[0] and "out-of-memory" not in o.lines[0]  # none ran it
    # one timeout, not one per retried spec: the specs after it fail at once, unsent
    assert seconds < 10


def test_the_command_line_with_a_no_workers_timeout_ends_with_one_line_per_spec(tmp_path):
    import dask

    paths = shard_specs(tmp_path / "specs", 3)
    with dask.config.set({"distributed.scheduler.no-workers-timeout": "1s"}):
        cluster = _cluster(0)
    with cluster:
        r = subprocess.run([sys.executable, "-m", "graspcli", "analyze", *paths, "-o", str(tmp_path / "out"),
                            "--engine", "dask", "--scheduler", cluster.scheduler_address],
                           capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert r.returncode == 1, r.stderr
    assert "Traceback" not in r.stderr
    lines = r.stderr.splitlines()
    assert sum(": failed: not run: the Dask scheduler" in line for line in lines) == 3, r.stderr
    assert lines[-1].startswith("graspcli analyze: 3 specs: 0 ok, 0 invalid, 3 failed")
