"""A spec run again with another ``--format`` leaves no report (or side table) of its earlier run beside the new one.

What the last run wrote for a spec and this run does not write is removed before this run writes
anything, so a kill between two writes never leaves an earlier file beside a newer one, and
``--resume`` then completes the spec. Only what graspcli wrote for that very spec goes: its run
record must name the spec's path.
"""
from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

import graspcli.pipeline as pipeline
from graspcli.batch import RunOptions, run_batch
from graspcli.cli.app import app

from conftest import SPECS, load_report

runner = CliRunner()

SPEC = """name: {name}
object: {{shape: {{box: [0.1, 0.1, 0.1]}}, mass: 0.2}}
contacts:
  - {{position: [0, -0.05, 0], normal: [0, 1, 0], model: soft, mu: {mu}, mu_torsion: 0.01}}
  - {{position: [0, 0.05, 0], normal: [0, -1, 0], model: soft, mu: {mu}, mu_torsion: 0.01}}
analysis: {{quality: [epsilon_l1, min_singular]}}
forces: {{objective: min_norm}}
"""


def _spec(folder: Path, name: str = "box", mu: float = 0.5) -> str:
    folder.mkdir(parents=True, exist_ok=True)
    p = folder / f"{name}.yaml"
    p.write_text(SPEC.format(name=name, mu=mu))
    return str(p)


def _analyze(spec: str, out: Path, fmt: str, *extra: str) -> None:
    r = runner.invoke(app, ["analyze", spec, "-o", str(out), "--format", fmt, "-q", *extra])
    assert r.exit_code == 0, r.output


def _rows(path: Path) -> list[dict]:
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh))


def _mu(report: dict) -> float:
    return report["grasps"][0]["contacts"][0]["mu"]


def _files(out: Path, name: str) -> set[str]:
    return {p.name for p in out.glob(f"{name}.*")}


def _recorded(out: Path, name: str) -> list[str]:
    return json.loads((out / f"{name}.run.json").read_text())["outputs"]


def test_a_json_rerun_of_an_edited_spec_removes_the_csv_report_of_the_earlier_run(tmp_path):
    spec, out = _spec(tmp_path / "specs"), tmp_path / "out"
    _analyze(spec, out, "both")
    (old,) = _rows(out / "box.report.csv")
    Path(spec).write_text(SPEC.format(name="box", mu=0.3))  # new results
    _analyze(spec, out, "json")
    report = load_report(out / "box.report.json")
    assert _mu(report) == 0.3
    assert not (out / "box.report.csv").exists()  # it held mu = 0.5's numbers, beside mu = 0.3's report
    assert _files(out, "box") == {"box.report.json", "box.run.json"} == set(_recorded(out, "box"))
    (row,) = _rows(out / "summary.csv")
    assert row["epsilon_l1"] != old["epsilon_l1"]
    assert float(row["epsilon_l1"]) == report["grasps"][0]["quality"]["epsilon_l1"]


def test_a_csv_rerun_removes_the_json_report_of_the_earlier_run(tmp_path):
    spec, out = _spec(tmp_path / "specs"), tmp_path / "out"
    _analyze(spec, out, "both")
    old = load_report(out / "box.report.json")
    Path(spec).write_text(SPEC.format(name="box", mu=0.3))
    _analyze(spec, out, "csv")
    assert not (out / "box.report.json").exists()  # the mu = 0.5 report would pass for this run's
    assert _files(out, "box") == {"box.report.csv", "box.run.json"} == set(_recorded(out, "box"))
    (row,) = _rows(out / "box.report.csv")
    assert float(row["epsilon_l1"]) != old["grasps"][0]["quality"]["epsilon_l1"]
    assert _rows(out / "summary.csv") == [row]
    # and back to --format both: both reports of this run, the CSV one the JSON one's rows
    _analyze(spec, out, "both")
    report = load_report(out / "box.report.json")
    assert _mu(report) == 0.3 and _rows(out / "box.report.csv") == [row]


def _cable_spec(folder: Path) -> str:
    """The shipped eight-cable robot with a small workspace grid (``NAME.workspace.csv``, four positions)."""
    doc = yaml.safe_load((SPECS / "eight-cable-crossed.yaml").read_text())
    doc["workspace"] = {"grid": {"x": [-0.2, 0.2, 2], "y": [0.0, 0.0, 1], "z": [1.0, 1.2, 2]}}
    folder.mkdir(parents=True, exist_ok=True)
    p = folder / "eight-cable-crossed.yaml"
    p.write_text(yaml.safe_dump(doc))
    return str(p)


def test_a_json_rerun_removes_the_parquet_side_table_of_the_earlier_run(tmp_path):
    pytest.importorskip("pyarrow")
    spec, out = _cable_spec(tmp_path / "specs"), tmp_path / "out"
    _analyze(spec, out, "parquet")
    name = "eight-cable-crossed"
    assert {f"{name}.workspace.csv", f"{name}.workspace.parquet"} <= _files(out, name)
    _analyze(spec, out, "json")
    assert _files(out, name) == {f"{name}.report.json", f"{name}.run.json", f"{name}.workspace.csv"}
    assert len(_rows(out / f"{name}.workspace.csv")) == 4


def _killed_after(monkeypatch, name: str) -> None:
    """The run is killed (KeyboardInterrupt, as SIGINT or SIGTERM) right after the file ``name`` is in place."""
    real = pipeline._write

    def write(path, text):
        real(path, text)
        if Path(path).name == name:
            raise KeyboardInterrupt

    monkeypatch.setattr(pipeline, "_write", write)


@pytest.mark.parametrize("after", ["report.json", "run.json"])
def test_a_kill_midway_through_a_json_rerun_leaves_no_earlier_report_beside_a_newer_one(tmp_path, monkeypatch,
                                                                                          after):
    spec, out = _spec(tmp_path / "specs"), tmp_path / "out"
    assert run_batch([spec], RunOptions(out_dir=out, formats=("json", "csv"))).exit_code == 0
    Path(spec).write_text(SPEC.format(name="box", mu=0.3))
    with monkeypatch.context() as m:
        _killed_after(m, f"box.{after}")
        with pytest.raises(KeyboardInterrupt):
            run_batch([spec], RunOptions(out_dir=out, formats=("json",)))
    assert _mu(load_report(out / "box.report.json")) == 0.3
    assert not (out / "box.report.csv").exists()  # the mu = 0.5 report, never beside the mu = 0.3 one
    # --resume completes the run, and keeps nothing of the earlier one
    res = run_batch([spec], RunOptions(out_dir=out, formats=("json",), resume=True))
    assert res.exit_code == 0
    assert _files(out, "box") == {"box.report.json", "box.run.json"} == set(_recorded(out, "box"))
    assert _mu(load_report(out / "box.report.json")) == 0.3


def test_a_kill_after_the_run_record_leaves_no_parquet_side_table_for_resume_to_keep(tmp_path, monkeypatch):
    pytest.importorskip("pyarrow")
    spec, out = _cable_spec(tmp_path / "specs"), tmp_path / "out"
    name = "eight-cable-crossed"
    assert run_batch([spec], RunOptions(out_dir=out, formats=("json", "parquet"))).exit_code == 0
    with monkeypatch.context() as m:
        _killed_after(m, f"{name}.run.json")
        with pytest.raises(KeyboardInterrupt):
            run_batch([spec], RunOptions(out_dir=out, formats=("json",)))
    res = run_batch([spec], RunOptions(out_dir=out, formats=("json",), resume=True))
    assert res.exit_code == 0 and res.outcomes[0].reused  # this run's record and outputs are complete
    assert _files(out, name) == {f"{name}.report.json", f"{name}.run.json", f"{name}.workspace.csv"}


def test_what_graspcli_did_not_write_for_this_spec_stays(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    # a report-named file without a run record (not known to be graspcli's), and a user's own file
    (out / "fresh.report.csv").write_text("mine\n")
    (out / "box.notes.txt").write_text("mine\n")
    _analyze(_spec(tmp_path / "specs", "fresh"), out, "json")
    assert (out / "fresh.report.csv").read_text() == "mine\n"
    # another spec's outputs: another name, and the same name from another spec path
    a, other = _spec(tmp_path / "a"), _spec(tmp_path / "specs", "other")
    _analyze(a, out, "both")
    _analyze(other, out, "both")
    b = _spec(tmp_path / "b", mu=0.3)  # also named "box"
    _analyze(b, out, "json")
    assert load_report(out / "box.report.json")["spec"] == b
    assert _rows(out / "box.report.csv")[0]["spec"] == a  # a's, which b's run did not write: it stays
    assert (out / "other.report.csv").exists() and (out / "other.report.json").exists()
    assert (out / "box.notes.txt").read_text() == "mine\n"
