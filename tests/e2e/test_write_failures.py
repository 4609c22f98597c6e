"""A write that fails (a full disk) leaves no report of the spec that says ``ok`` beside its failed summary row.

A spec's side tables and profile are written before its reports, its run record last. When a write
fails, what the spec's run wrote already (an ok report, a side table) and an earlier run's file under
one of its names are removed, then a failed report is written where there is room for one: on disk a
failed report, or no report at all.
"""
from __future__ import annotations

import csv
import errno
import json
import os
from pathlib import Path

import pytest
from typer.testing import CliRunner

import graspcli.report as report
from graspcli.cli.app import app

from conftest import SPECS

runner = CliRunner()

CABLE = (str(SPECS / "eight-cable-crossed.yaml"), "analyze", "eight-cable-crossed", "workspace")
ROLLING = (str(SPECS / "kinematics" / "sphere-on-plane.yaml"), "kinematics", "sphere-on-plane", "rolling")


def _full_from(monkeypatch, first: str, then_all: bool = False) -> list[str]:
    """Writes of ``first`` fail with ENOSPC (and, with ``then_all``, every write after it); the names asked for."""
    real = report.write_atomic
    asked: list[str] = []
    full = []

    def write(path, text):
        name = Path(path).name
        asked.append(name)
        if name == first or full:
            if then_all:
                full.append(name)
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))
        return real(path, text)

    monkeypatch.setattr(report, "write_atomic", write)
    return asked


def _summary(out: Path) -> list[dict]:
    with (out / "summary.csv").open(newline="") as fh:
        return list(csv.DictReader(fh))


def _status(out: Path, name: str) -> str | None:
    f = out / f"{name}.report.json"
    return json.loads(f.read_text())["status"] if f.exists() else None


@pytest.mark.parametrize("case", [CABLE, ROLLING], ids=["cable-workspace", "kinematics-rolling"])
def test_a_side_table_that_does_not_fit_leaves_a_failed_report_only(tmp_path, monkeypatch, case):
    spec, command, name, table = case
    out = tmp_path / "out"
    _full_from(monkeypatch, f"{name}.{table}.csv")
    r = runner.invoke(app, [command, spec, "-o", str(out), "-q", "--format", "both"])
    assert r.exit_code == 1, r.output
    assert f"failed while writing {name}.{table}.csv: OSError: [Errno 28] No space left on device" in r.output
    assert _status(out, name) == "failed"
    assert [row["status"] for row in _summary(out)] == ["failed"]
    assert sorted(p.name for p in out.glob(f"{name}.*")) == [f"{name}.report.json"]  # no ok report.csv, no table


@pytest.mark.parametrize("case", [CABLE, ROLLING], ids=["cable-workspace", "kinematics-rolling"])
def test_no_room_for_a_failed_report_leaves_no_report(tmp_path, monkeypatch, case):
    spec, command, name, table = case
    out = tmp_path / "out"
    _full_from(monkeypatch, f"{name}.{table}.csv", then_all=True)
    r = runner.invoke(app, [command, spec, "-o", str(out), "-q"])
    assert r.exit_code == 1, r.output
    assert not list(out.glob(f"{name}.*"))
    assert [row["status"] for row in _summary(out)] == ["failed"]


def test_a_run_record_that_does_not_fit_takes_the_spec_s_reports_and_tables_with_it(tmp_path, monkeypatch):
    spec, command, name, table = CABLE
    out = tmp_path / "out"
    _full_from(monkeypatch, f"{name}.run.json")
    r = runner.invoke(app, [command, spec, "-o", str(out), "-q", "--format", "both"])
    assert r.exit_code == 1, r.output
    assert f"failed while writing {name}.run.json" in r.output
    assert _status(out, name) == "failed"
    assert sorted(p.name for p in out.glob(f"{name}.*")) == [f"{name}.report.json"]
    assert [row["status"] for row in _summary(out)] == ["failed"]


def test_an_earlier_ok_report_does_not_stay_beside_a_failed_row(tmp_path, monkeypatch):
    """The earlier run's files of this run's names would pass for this run's: they go with it."""
    spec, command, name, table = CABLE
    out = tmp_path / "out"
    assert runner.invoke(app, [command, spec, "-o", str(out), "-q"]).exit_code == 0
    assert _status(out, name) == "ok" and (out / f"{name}.{table}.csv").exists()
    _full_from(monkeypatch, f"{name}.{table}.csv", then_all=True)
    r = runner.invoke(app, [command, spec, "-o", str(out), "-q"])
    assert r.exit_code == 1, r.output
    assert _status(out, name) is None and not (out / f"{name}.{table}.csv").exists()
    assert [row["status"] for row in _summary(out)] == ["failed"]


def test_side_tables_are_written_before_the_reports_and_the_record_last(tmp_path, monkeypatch):
    spec, command, name, table = CABLE
    out = tmp_path / "out"
    asked = _full_from(monkeypatch, "none")
    r = runner.invoke(app, [command, spec, "-o", str(out), "-q", "--format", "both"])
    assert r.exit_code == 0, r.output
    mine = [a for a in asked if a.startswith(name + ".")]
    assert mine == [f"{name}.{table}.csv", f"{name}.report.csv", f"{name}.report.json", f"{name}.run.json"]
    rec = json.loads((out / f"{name}.run.json").read_text())
    assert rec["outputs"] == sorted(mine)
