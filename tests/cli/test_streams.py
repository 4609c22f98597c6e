"""Standard streams a batch cannot count on: a stderr nobody reads costs no result; a stdout nobody reads stops the run.

Each case runs the command line in a fresh process whose descriptor 1 or 2
is closed, or is a pipe whose reading end is closed before the run starts
(every write to it then fails with EPIPE, as after ``| head -2`` has exited).
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
CUBE = ROOT / "specs" / "cube-four-point.yaml"


def _specs(folder: Path, n: int) -> list[str]:
    folder.mkdir()
    text = CUBE.read_text(encoding="utf-8")
    paths = []
    for i in range(n):
        p = folder / f"s{i}.yaml"
        p.write_text(text.replace("name: cube-four-point", f"name: s{i}"), encoding="utf-8")
        paths.append(str(p))
    return paths


def _dead_pipe() -> int:
    """The writing end of a pipe whose reader is already gone."""
    r, w = os.pipe()
    os.close(r)
    return w


def _run(args: list[str], *, cwd: Path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, close: int | None = None):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    pre = (lambda: os.close(close)) if close is not None else None
    return subprocess.run([sys.executable, "-m", "graspcli", *args], cwd=cwd, env=env, stdout=stdout, stderr=stderr,
                          preexec_fn=pre, timeout=600)


@pytest.mark.parametrize("how", ["closed", "reader gone"])
def test_a_stderr_that_cannot_be_written_costs_no_result(tmp_path, how):
    specs = _specs(tmp_path / "specs", 3)
    out = tmp_path / "out"
    if how == "closed":
        r = _run(["analyze", *specs, "-o", str(out)], cwd=tmp_path, close=2, stderr=None)
    else:
        w = _dead_pipe()
        try:
            r = _run(["analyze", *specs, "-o", str(out)], cwd=tmp_path, stderr=w)
        finally:
            os.close(w)
    assert r.returncode == 0
    assert sorted(p.name for p in out.glob("*.report.json")) == ["s0.report.json", "s1.report.json", "s2.report.json"]
    assert len((out / "summary.csv").read_text(encoding="utf-8").splitlines()) == 4
    assert r.stdout == b""  # the progress lines went nowhere: not into stdout


def test_with_stderr_closed_stdout_holds_only_the_reports(tmp_path):
    specs = _specs(tmp_path / "specs", 2)
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\ncontacts: []\n", encoding="utf-8")
    r = _run(["analyze", *specs, str(bad), "-o", "-"], cwd=tmp_path, close=2, stderr=None)
    assert r.returncode == 2  # the invalid spec
    lines = r.stdout.decode("utf-8").splitlines()
    assert [json.loads(line)["name"] for line in lines] == ["s0", "s1"]  # no diagnostic among them


def test_reports_to_a_closed_stdout_are_refused_before_anything_runs(tmp_path):
    r = _run(["analyze", str(CUBE), "-o", "-"], cwd=tmp_path, close=1, stdout=None)
    assert r.returncode == 2
    assert r.stderr.decode("utf-8").strip().splitlines() == [
        "graspcli analyze: -o -: stdout is closed: nothing could receive the reports"]


def test_a_stdout_reader_that_goes_away_stops_the_run_with_one_line(tmp_path):
    specs = _specs(tmp_path / "specs", 3)
    w = _dead_pipe()
    try:
        r = _run(["analyze", *specs, "-o", "-", "-q"], cwd=tmp_path, stdout=w)
    finally:
        os.close(w)
    err = r.stderr.decode("utf-8").strip().splitlines()
    assert r.returncode == 141  # 128 + SIGPIPE, as a writer the pipe's signal had killed
    assert err == ["graspcli analyze: stdout was closed by its reader after 1 of 3 specs; the rest were not run"]


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full")
def test_a_stdout_that_refuses_the_reports_is_a_failure_not_a_gone_reader(tmp_path):
    specs = _specs(tmp_path / "specs", 3)
    with open("/dev/full", "w") as full:
        r = _run(["analyze", *specs, "-o", "-", "-q"], cwd=tmp_path, stdout=full)
    assert r.returncode == 1
    assert r.stderr.decode("utf-8").strip().splitlines() == [
        "graspcli analyze: cannot write to stdout (No space left on device) after 1 of 3 specs; the rest were not run"]
