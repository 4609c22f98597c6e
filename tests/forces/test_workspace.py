"""Wrench-feasible workspace scans: grid, batch solving, agreement with point-by-point solves, CLI."""
from __future__ import annotations

import csv
import dataclasses
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from graspcli.forces import workspace
from graspcli.spec import load_spec
from graspcli.systems import run

ROOT = Path(__file__).resolve().parents[2]
SPECS = ROOT / "specs"


def test_grid_points_first_axis_slowest():
    P = workspace.grid_points([(0.0, 1.0, 2), (5.0, 5.0, 1), (-1.0, 1.0, 3)])
    assert P.shape == (6, 3)
    np.testing.assert_array_equal(P[:3, 0], 0.0)
    np.testing.assert_array_equal(P[:3, 2], [-1.0, 0.0, 1.0])
    np.testing.assert_array_equal(P[:, 1], 5.0)


def scanned(spec_path):
    spec = load_spec(spec_path)
    result = run(spec, command="optimize")
    return spec, result.report, result.tables["workspace"]


@pytest.mark.parametrize("name", ["planar-four-cable", "eight-cable-crossed"])
def test_workspace_rows_equal_point_by_point_solves(name):
    spec, rep, table = scanned(SPECS / f"{name}.yaml")
    rows = table.rows
    assert rep["workspace"]["total"] == len(rows) == int(np.prod([n for _, _, n in spec.workspace]))
    assert rep["workspace"]["feasible"] == sum(r["feasible"] for r in rows)
    assert 0 < rep["workspace"]["feasible"] < len(rows)
    axes = table.columns[: 2 if spec.planar else 3]
    for row in rows[:: max(1, len(rows) // 25)]:
        one = dataclasses.replace(spec, position=np.array([row[a] for a in axes]), workspace=None)
        f = run(one, command="optimize").report["forces"]
        assert row["status"] == f["status"]
        assert row["feasible"] == (f["status"] == "optimal" or f.get("feasible", False))
        if f["status"] == "optimal":
            # scans use the batched solver, which matches the point solve's optimum to 1e-7 relative
            assert row["tension_margin"] == pytest.approx(f["tension_margin"], rel=1e-7, abs=1e-7)
            assert row["lowest_tension"] == pytest.approx(min(f["tensions"]), rel=1e-7, abs=1e-7)
            assert row["highest_tension"] == pytest.approx(max(f["tensions"]), rel=1e-7, abs=1e-7)
        else:
            assert row["tension_margin"] is None


def test_scan_solves_all_programs_in_one_batch(monkeypatch):
    calls = []
    real = workspace.solve_all

    def spy(programs, method=None):
        calls.append(len(programs))
        return real(programs, method)

    monkeypatch.setattr(workspace, "solve_all", spy)
    spec, rep, _ = scanned(SPECS / "planar-four-cable.yaml")
    assert calls == [rep["workspace"]["total"]]


def test_positions_where_a_cable_has_no_length_are_degenerate(tmp_path):
    doc = yaml.safe_load((SPECS / "planar-four-cable.yaml").read_text())
    # the upper-left cable has zero length with the platform at anchor - attachment = (-0.9, 0.95)
    doc["workspace"] = {"grid": {"x": [-0.9, -0.9, 1], "y": [0.85, 0.95, 2]}}
    p = tmp_path / "deg.yaml"
    p.write_text(yaml.safe_dump(doc))
    spec, rep, table = scanned(p)
    assert [r["status"] for r in table.rows][1] == "degenerate"
    assert rep["workspace"]["degenerate"] == 1 and table.rows[1]["feasible"] is False


def cli(*args):
    return subprocess.run([sys.executable, "-m", "graspcli", *map(str, args)], capture_output=True, text=True, cwd=ROOT)


def test_cli_writes_the_workspace_table_beside_the_report(tmp_path):
    r = cli("optimize", SPECS / "eight-cable-crossed.yaml", "-o", tmp_path, "-q")
    assert r.returncode == 0, r.stderr
    rep = json.loads((tmp_path / "eight-cable-crossed.report.json").read_text(),
                     parse_constant=lambda c: pytest.fail(f"non-strict JSON constant {c}"))
    assert "_tables" not in rep
    ws = rep["workspace"]
    with open(tmp_path / ws["table"], newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == ws["total"] == 504
    assert sum(r["feasible"] == "true" for r in rows) == ws["feasible"]
    assert set(rows[0]) == {"x", "y", "z", "feasible", "status", "tension_margin", "lowest_tension", "highest_tension", "residual"}
    f = rep["forces"]
    assert f["objective"] == "closed_form" and f["status"] == "optimal" and len(f["tensions"]) == 8
    assert f["passes"] >= 1
    summary = list(csv.DictReader(open(tmp_path / "summary.csv", newline="")))
    assert summary[0]["system"] == "cable" and summary[0]["forces_status"] == "optimal"


def test_reports_are_identical_whatever_the_jobs(tmp_path, shipped_outputs):
    specs = sorted(str(p.relative_to(ROOT)) for p in SPECS.glob("*.yaml"))
    a, b = shipped_outputs("optimize"), tmp_path / "b"  # a: one job, in process; b: two workers, a fresh process
    assert cli("optimize", *specs, "-o", b, "-q", "--jobs", "2").returncode == 0
    for f in sorted(a.glob("*")):
        if f.name.endswith(".run.json") or f.name == ".complete":
            continue
        assert f.read_bytes() == (b / f.name).read_bytes(), f.name
