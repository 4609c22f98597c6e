"""The forces: keys of grasp specs (method, weights, torque_band) and per-contact joint-torque limits, end to end."""
from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from graspcli.cli.app import app

SPEC = """
name: {name}
object:
  shape: {{box: [0.06, 0.06, 0.06]}}
  mass: 0.3
  torque_length: 0.05196152422706632
defaults: {{model: point, mu: 0.3}}
contacts:
  - {{position: [0.03, 0.0, 0.01], normal: [-1, 0, 0]{extra}}}
  - {{position: [-0.03, 0.0, 0.01], normal: [1, 0, 0]}}
  - {{position: [0.0, 0.03, -0.01], normal: [0, -1, 0]}}
  - {{position: [0.0, -0.03, -0.01], normal: [0, 1, 0]}}
task: {{gravity: [0, 0, -9.81]}}
forces: {forces}
"""

TORQUE = ", jacobian: [[0, 0], [1, 0], [0, 1]], torque_limits: [[-20, 20], [null, 0.7]]"


def run(tmp_path: Path, name: str, forces: str, extra: str = "", command: str = "optimize"):
    spec = tmp_path / f"{name}.yaml"
    spec.write_text(SPEC.format(name=name, forces=forces, extra=extra))
    out = tmp_path / "out"
    args = [command, str(spec), "-q"] + (["-o", str(out)] if command != "validate" else [])
    res = CliRunner().invoke(app, args)
    report = out / f"{name}.report.json"
    return res, (json.loads(report.read_text()) if report.exists() else None)


@pytest.mark.parametrize("method", ["newton", "interior_point", "dikin", "gradient_flow", "batched"])
def test_barrier_with_joint_torque_limits_from_the_spec(tmp_path, method):
    res, rep = run(tmp_path, "cube-barrier", f"{{objective: barrier, method: {method}, Wp: 2.0, Wb: [1, 1, 1, 1, 1, 1, 1, 1, 0.5, 0.5, 0.5], torque_band: 0.1}}", TORQUE)
    assert res.exit_code == 0, res.output
    f = rep["grasps"][0]["forces"]
    assert f["status"] == "optimal" and f["method"] == method and f["iterations"] >= 1
    assert f["residual"] < 1e-12
    tau = f["joint_torques"][0]
    assert tau[1] <= 0.7 and f["joint_torques"][1] is None
    assert f["active_limits"] == ["contact0.joint1 <= 0.7"]
    assert f["min_eigenvalue"] > 0


def test_analytic_center_default_method_and_internal_scaling(tmp_path):
    res, rep = run(tmp_path, "cube-ac", "{objective: analytic_center, C: [1, 1, 1, 1, 1, 1, 2, 2]}")
    assert res.exit_code == 0 and rep["grasps"][0]["forces"]["method"] == "newton"
    res, rep = run(tmp_path, "cube-is", "{objective: internal_scaling}")
    f = rep["grasps"][0]["forces"]
    assert res.exit_code == 0 and f["method"] == "generalized_inverse" and f["status"] == "optimal"
    assert f["binding"].startswith("contact") and len(f["internal_force"]) == 12


def test_infeasible_torque_limits_are_a_result_with_a_certificate(tmp_path):
    extra = ", jacobian: [[0, 0], [1, 0], [0, 1]], torque_limits: [[-20, 20], [-0.1, 0.1]]"
    tight = "{objective: analytic_center, max_normal_force: 2.5}"  # 3 × 0.3 × 2.5 + 0.1 < m g
    res, rep = run(tmp_path, "cube-tight", tight, extra)
    assert res.exit_code == 0
    f = rep["grasps"][0]["forces"]
    assert f["status"] == "infeasible" and len(f["certificate"]["wrench"]) == 6 and f["certificate"]["margin"] > 0


@pytest.mark.parametrize("forces,extra,field", [
    ("{objective: barrier, Wp: [1, 2]}", "", "forces.Wp"),
    ("{objective: barrier, Wb: [[1, 0.5], [0.5, -1]]}", "", "forces.Wb"),
    ("{objective: barrier, Wp: -1}", "", "forces.Wp"),
    ("{objective: barrier}", ", jacobian: [[1, 0], [0, 1]]", "contacts[0].jacobian"),
    ("{objective: barrier}", ", jacobian: [[0, 0], [1, 0], [0, 1]], torque_limits: [[1, 0], [0, 1]]", "contacts[0].torque_limits"),
    ("{objective: barrier}", ", torque_limits: [[-1, 1]]", "contacts[0].torque_limits"),
    ("{objective: barrier, method: clarabel}", "", "forces.method"),
    ("{objective: min_norm, torque_band: 0}", "", "forces.torque_band"),
])
def test_invalid_forces_keys_are_located(tmp_path, forces, extra, field):
    res, rep = run(tmp_path, "bad", forces, extra, command="validate")
    assert res.exit_code == 2
    assert f": {field}: " in res.output
