"""analyze with the quality suite: spec keys, report blocks, summary columns, input errors."""
from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from graspcli.cli.app import app
from graspcli.quality import METRICS

DATA = Path(__file__).parents[1] / "data"


def run(tmp_path, *specs, extra=()):
    out = tmp_path / "out"
    res = CliRunner().invoke(app, ["analyze", *map(str, specs), "-o", str(out), "--quiet", *extra])
    return res, out


def write(tmp_path, name, spec):
    spec = dict(spec, name=name)
    p = tmp_path / f"{name}.yaml"
    p.write_text(yaml.safe_dump(spec))
    return p


def test_all_metrics_report(tmp_path):
    res, out = run(tmp_path, DATA / "quality-all.yaml", DATA / "planar-antipodal.yaml")
    assert res.exit_code == 0, res.output
    rep = json.loads((out / "quality-all.report.json").read_text())
    g = rep["grasps"][0]
    q = g["quality"]
    assert q["epsilon_l1"] == pytest.approx(0.132234, abs=1e-6)
    assert q["task_l1"] == pytest.approx(q["epsilon_l1"], abs=1e-12)
    assert q["epsilon_linf"] >= q["epsilon_l1"]
    assert q["epsilon_l1_exact"] >= q["epsilon_l1"]
    assert q["external_margin_l1"] == pytest.approx(0.3, abs=1e-6)
    det = g["quality_details"]
    ex = det["epsilon_l1_exact"]
    assert ex["lower"] <= ex["upper"] and ex["lower"] == q["epsilon_l1_exact"]
    rb = det["robust"]
    assert rb["samples"] == 16 and rb["seed"] == 3 and rb["reprojected"] is True
    assert rb["metrics"]["epsilon_l1"]["mean"] == q["robust_epsilon_l1"]
    assert rb["p_force_closure"] == q["p_force_closure"]
    assert set(rb["metrics"]["epsilon_l1"]) == {"mean", "std", "quantile", "min", "max", "defined"}
    planar = json.loads((out / "planar-antipodal.report.json").read_text())["grasps"][0]["quality"]
    assert planar["epsilon_l1"] == pytest.approx(0.5 / 1.5, abs=1e-9)
    assert planar["epsilon_l1_exact"] == pytest.approx(planar["epsilon_l1"], abs=1e-9)
    # one summary column per metric, in registry order
    with open(out / "summary.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert all(m in rows[0] for m in METRICS)
    assert float(rows[0]["epsilon_l1_exact"]) == pytest.approx(q["epsilon_l1_exact"], rel=1e-9)
    assert rows[0]["volume_linf"] == ""  # not asked


def test_seed_option_overrides_robust_seed_and_is_deterministic(tmp_path):
    spec = DATA / "quality-all.yaml"
    a, out_a = run(tmp_path / "a", spec, extra=("--seed", "9"))
    b, out_b = run(tmp_path / "b", spec, extra=("--seed", "9"))
    assert a.exit_code == b.exit_code == 0
    ra, rb = (out_a / "quality-all.report.json").read_bytes(), (out_b / "quality-all.report.json").read_bytes()
    assert ra == rb
    assert json.loads(ra)["grasps"][0]["quality_details"]["robust"]["seed"] == 9


def test_task_keys(tmp_path):
    base = yaml.safe_load((DATA / "r-cube4-point.yaml").read_text())
    spec = dict(base, name="task-ellipse")
    spec["analysis"] = {"quality": ["task_l1", "epsilon_l1"], "task_matrix": [[4.0 if i == j else 0.0 for j in range(6)] for i in range(6)]}
    p1 = write(tmp_path, "task-ellipse", spec)
    spec2 = dict(base, name="task-poly")
    spec2["analysis"] = {"quality": ["task_l1", "task_linf"], "task_wrenches": [[0, 0, -1, 0, 0, 0], [0.5, 0, 0, 0, 0, 0.01]]}
    p2 = write(tmp_path, "task-poly", spec2)
    res, out = run(tmp_path, p1, p2)
    assert res.exit_code == 0, res.output
    q = json.loads((out / "task-ellipse.report.json").read_text())["grasps"][0]["quality"]
    assert q["task_l1"] == pytest.approx(2 * q["epsilon_l1"], rel=1e-9)
    q2 = json.loads((out / "task-poly.report.json").read_text())["grasps"][0]["quality"]
    assert 0 < q2["task_l1"] <= q2["task_linf"]


@pytest.mark.parametrize(
    "analysis,field,message",
    [
        ({"task_matrix": [[1, 0], [0, 1]]}, "analysis.task_matrix", "6x6"),
        ({"task_matrix": [[-1 if i == j == 0 else float(i == j) for j in range(6)] for i in range(6)]}, "analysis.task_matrix", "positive definite"),
        ({"task_matrix": [[float(i == j) + (i == 0 and j == 1) for j in range(6)] for i in range(6)]}, "analysis.task_matrix", "symmetric"),
        ({"task_wrenches": [[0, 0, 0, 0, 0, 0]]}, "analysis.task_wrenches[0]", "non-zero"),
        ({"task_wrenches": [[1, 0, 0]]}, "analysis.task_wrenches[0]", "6-vector"),
        ({"task_wrenches": [[1, 0, 0, 0, 0, 0]], "task_matrix": [[float(i == j) for j in range(6)] for i in range(6)]}, "analysis.task_wrenches", "not both"),
        ({"robust": {"quantile": 0.7}}, "analysis.robust.quantile", "(0, 0.5]"),
        ({"robust": {"samples": 0}}, "analysis.robust.samples", "positive"),
        ({"robust": {"sigma": 1}}, "analysis.robust.sigma", "unknown key"),
        ({"quality": ["epsilon_l1_exat"]}, "analysis.quality[0]", "did you mean 'epsilon_l1_exact'"),
    ],
)
def test_invalid_analysis_keys(tmp_path, analysis, field, message):
    spec = yaml.safe_load((DATA / "r-cube4-point.yaml").read_text())
    spec["analysis"] = analysis
    p = write(tmp_path, "bad", spec)
    res, out = run(tmp_path, p)
    assert res.exit_code == 2
    assert f"{field}: " in res.output and message in res.output, res.output
    assert not (out / "bad.report.json").exists()


def test_metric_needs_are_input_errors(tmp_path):
    spec = yaml.safe_load((DATA / "r-mls-soft-box.yaml").read_text())
    spec.pop("task", None)
    del spec["object"]["mass"]
    spec["analysis"] = {"quality": ["epsilon_l1", "robust_external_margin_l1"]}
    p1 = write(tmp_path, "noload", spec)
    spec2 = yaml.safe_load((DATA / "r-mls-soft-box.yaml").read_text())
    for c in spec2["contacts"]:
        c["model"] = "soft-linear"
    spec2["analysis"] = {"quality": ["analytic_center_lb"]}
    p2 = write(tmp_path, "softlin", spec2)
    res, _ = run(tmp_path, p1, p2)
    assert res.exit_code == 2
    assert "analysis.quality[1]: robust_external_margin_l1 measures along the external wrench" in res.output
    assert "analysis.quality[0]: analytic_center_lb needs the contacts' LMI blocks" in res.output


def test_not_force_closure_gives_zero_and_null(tmp_path):
    spec = yaml.safe_load((DATA / "r-antipodal-point.yaml").read_text())
    spec["analysis"] = {"quality": ["epsilon_l1_exact", "epsilon_l1", "epsilon_linf", "analytic_center_lb"]}
    p = write(tmp_path, "open", spec)
    res, out = run(tmp_path, p)
    assert res.exit_code == 0, res.output
    q = json.loads((out / "open.report.json").read_text())["grasps"][0]["quality"]
    assert q == {"epsilon_l1_exact": 0.0, "epsilon_l1": 0.0, "epsilon_linf": 0.0, "analytic_center_lb": None}


def test_rank_orders_best_first():
    from graspcli.quality import rank

    qs = [{"epsilon_l1": 0.1, "psi": 2.0}, {"epsilon_l1": None, "psi": 1.0}, {"epsilon_l1": 0.3, "psi": 0.5}, {"epsilon_l1": 0.1, "psi": None}]
    assert rank(qs, "epsilon_l1") == [2, 0, 3, 1]
    assert rank(qs, "psi") == [2, 1, 0, 3]
