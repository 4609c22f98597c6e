"""The command line: outputs, exit codes, determinism across --jobs, formats."""
from __future__ import annotations

import csv
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from graspcli.cli.app import app

from conftest import ROOT, SPECS, load_report

runner = CliRunner()
SHIPPED = sorted(str(p.relative_to(ROOT)) for p in SPECS.glob("*.yaml"))


@pytest.fixture
def in_root(monkeypatch):
    monkeypatch.chdir(ROOT)


def run(*args):
    return runner.invoke(app, [str(a) for a in args])


def test_help_and_version():
    r = run("--help")
    assert r.exit_code == 0 and "analyze" in r.output and "optimize" in r.output and "validate" in r.output
    r = run("--version")
    assert r.exit_code == 0 and r.output.startswith("graspcli ")


def test_analyze_shipped_specs(shipped_outputs):
    tmp_path = shipped_outputs("analyze")  # graspcli analyze specs/*.yaml -o DIR -q, exit 0
    for spec in SHIPPED:
        rep = load_report(tmp_path / f"{Path(spec).stem}.report.json")
        assert rep["format"] == "graspcli-report/1"
        assert rep["spec"] == spec and rep["status"] == "ok"
        if rep["system"] == "grasp":
            g = rep["grasps"][0]
            assert isinstance(g["force_closure"], bool) and g["certificate"]["verified"] is True
            assert g["forces"]["status"] in ("optimal", "infeasible")
        else:  # legged and cable systems: one forces block at the top level
            assert rep["forces"]["status"] in ("optimal", "infeasible")
        assert (tmp_path / f"{Path(spec).stem}.run.json").exists()
    rows = list(csv.DictReader((tmp_path / "summary.csv").open()))
    assert [r["spec"] for r in rows] == SHIPPED  # input order
    assert {"epsilon_l1", "min_singular", "value", "residual"} <= set(rows[0])


def test_jobs_and_reruns_are_byte_identical(tmp_path, in_root, shipped_outputs):
    # a: the session's in-process run with one job; b: a rerun in a fresh process on two workers
    a, b = shipped_outputs("analyze"), tmp_path / "b"
    r = subprocess.run([sys.executable, "-m", "graspcli", "analyze", *SHIPPED, "-o", str(b), "--jobs", "2", "-q"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    names = sorted(p.name for p in a.glob("*") if not p.name.endswith(".run.json") and p.name != ".complete")
    assert names == sorted(p.name for p in b.glob("*") if not p.name.endswith(".run.json"))
    for n in names:
        assert (a / n).read_bytes() == (b / n).read_bytes(), n


def test_optimize_writes_forces_only(tmp_path, in_root):
    r = run("optimize", "specs/mls-soft-box.yaml", "-o", tmp_path, "-q")
    assert r.exit_code == 0
    g = load_report(tmp_path / "mls-soft-box.report.json")["grasps"][0]
    assert "forces" in g and "force_closure" not in g and "quality" not in g


def test_validate_writes_nothing(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    r = run("validate", *[ROOT / s for s in SHIPPED])
    assert r.exit_code == 0
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("fmt,files", [("json", {".report.json"}), ("csv", {".report.csv"}), ("both", {".report.json", ".report.csv"})])
def test_formats(tmp_path, in_root, fmt, files):
    r = run("analyze", "specs/cube-four-point.yaml", "-o", tmp_path, "--format", fmt, "-q")
    assert r.exit_code == 0
    got = {p.name[len("cube-four-point"):] for p in tmp_path.glob("cube-four-point.*")} - {".run.json"}
    assert got == files


def test_a_spec_failing_while_running_is_exit_1_and_the_rest_are_written(tmp_path, in_root, monkeypatch):
    import graspcli.systems.grasp as grasp

    real = grasp.analyze_jobs

    def boom(jobs, **kw):
        # a stack holding the bad spec raises; the pipeline reruns its specs one by one
        if any(job.spec.name == "antipodal-point" for job in jobs):
            raise RuntimeError("simulated solver crash")
        return real(jobs, **kw)

    monkeypatch.setattr(grasp, "analyze_jobs", boom)
    r = run("analyze", "specs/antipodal-point.yaml", "specs/mls-soft-box.yaml", "-o", tmp_path, "-q")
    assert r.exit_code == 1
    assert "specs/antipodal-point.yaml: failed while running: RuntimeError: simulated solver crash" in r.output
    assert "Traceback" not in r.output
    failed = load_report(tmp_path / "antipodal-point.report.json")
    assert failed["status"] == "failed" and "simulated" in failed["error"]
    assert load_report(tmp_path / "mls-soft-box.report.json")["status"] == "ok"
    r = run("analyze", "specs/antipodal-point.yaml", "-o", tmp_path, "-q", "--debug")
    assert "Traceback" in r.output


def test_invalid_beats_failed(tmp_path, in_root, monkeypatch):
    import graspcli.systems.grasp as grasp

    monkeypatch.setattr(grasp, "analyze_jobs", lambda *a, **k: (_ for _ in ()).throw(RuntimeError("x")))
    bad = ROOT / "tests" / "data" / "bad" / "nan.yaml"
    r = run("analyze", "specs/mls-soft-box.yaml", bad, "-o", tmp_path, "-q")
    assert r.exit_code == 2


def test_duplicate_report_names_are_rejected(tmp_path, in_root):
    other = tmp_path / "copy"
    other.mkdir()
    shutil.copy(SPECS / "mls-soft-box.yaml", other / "mls-soft-box.yaml")
    r = run("analyze", "specs/mls-soft-box.yaml", other / "mls-soft-box.yaml", "-o", tmp_path / "out", "-q")
    assert r.exit_code == 2
    assert "report name 'mls-soft-box' is already used by specs/mls-soft-box.yaml" in r.output


def test_console_script_is_installed():
    exe = shutil.which("graspcli")
    assert exe is not None
    r = subprocess.run([exe, "--help"], capture_output=True, text=True)
    assert r.returncode == 0
