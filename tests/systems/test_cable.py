"""Cable robots: analytic tensions, the structure matrix, invariance, bounds for every objective."""
from __future__ import annotations

import math

import numpy as np
import pytest
import yaml

from graspcli.geometry.se3 import rpy_matrix
from graspcli.spec import load_spec
from graspcli.systems import cable as cable_system
from graspcli.systems import run
from graspcli.wrench.cables import platform_dof

G0 = 9.81
CORNERS = [[-1, -1, 2], [1, -1, 2], [1, 1, 2], [-1, 1, 2]]


def cable_spec(tmp_path, cables, *, name="cable", pose=None, **extra):
    doc = {"system": "cable", "name": name, "pose": pose or {"position": [0.0, 0.0, 1.0]}, "cables": cables}
    doc.update(extra)
    p = tmp_path / f"{name}.yaml"
    p.write_text(yaml.safe_dump(doc))
    return load_spec(p)


def point_mass(tmp_path, objective, name="pm"):
    cables = [{"name": f"c{i + 1}", "anchor": a, "attachment": [0, 0, 0], "min_tension": 1, "max_tension": 100} for i, a in enumerate(CORNERS)]
    return cable_spec(tmp_path, cables, name=name, platform={"mass": 2.0}, forces={"objective": objective})


def check_tensions(spec, rep):
    """Balance and bounds of a reported tension distribution."""
    f = rep["forces"]
    assert f["status"] == "optimal"
    t = np.array(f["tensions"])
    assert np.all(t >= spec.t_min - 1e-7 * np.mean(t)) and np.all(t <= spec.t_max + 1e-7 * np.mean(t))
    system = cable_system.system_at(spec, spec.position)
    assert system.residual(t) <= 1e-9 * max(1.0, np.linalg.norm(system.external_wrench))
    G = np.array(rep["structure_matrix"])
    np.testing.assert_allclose(G @ t, -np.array(rep["external_wrench"]), atol=1e-8)
    assert f["tension_margin"] == pytest.approx(min(np.min(t - spec.t_min), np.min(spec.t_max - t)), abs=1e-9)


@pytest.mark.parametrize("objective", ["min_norm", "closed_form"])
def test_point_mass_on_four_symmetric_cables(tmp_path, objective):
    spec = point_mass(tmp_path, objective)
    rep = run(spec, command="optimize").report
    check_tensions(spec, rep)
    cos_theta = 1 / math.sqrt(3)
    np.testing.assert_allclose(rep["forces"]["tensions"], [2 * G0 / (4 * cos_theta)] * 4, rtol=1e-9)
    assert rep["dof"] == {"translations": 3, "rotations": 0}


def test_min_sum_is_the_sum_of_tensions(tmp_path):
    spec = point_mass(tmp_path, "min_sum")
    rep = run(spec, command="optimize").report
    check_tensions(spec, rep)
    f = rep["forces"]
    assert f["objective"] == "min_sum"
    assert f["value"] == pytest.approx(sum(f["tensions"]), rel=1e-9)
    assert f["value"] == pytest.approx(2 * G0 * math.sqrt(3), rel=1e-7)  # Σt = m g / cos θ here


def test_planar_point_mass_on_two_cables(tmp_path):
    th = math.radians(30.0)
    cables = [{"anchor": [-math.tan(th), 1.0], "attachment": [0, 0]}, {"anchor": [math.tan(th), 1.0], "attachment": [0, 0]}]
    spec = cable_spec(tmp_path, cables, planar=True, pose={"position": [0.0, 0.0]}, platform={"mass": 3.0},
                      task={"gravity": [0, -G0]})
    rep = run(spec, command="optimize").report
    check_tensions(spec, rep)
    np.testing.assert_allclose(rep["forces"]["tensions"], [3 * G0 / (2 * math.cos(th))] * 2, rtol=1e-9)


def eight(tmp_path, objective="min_norm", rpy=(0.05, -0.1, 0.2), position=(0.3, -0.2, 1.2), name="eight", **extra):
    spec = load_spec("specs/eight-cable-crossed.yaml")
    cables = [{"name": n, "anchor": a.tolist(), "attachment": b.tolist()} for n, a, b in zip(spec.names, spec.anchors, spec.attachments)]
    return cable_spec(tmp_path, cables, name=name, pose={"position": list(position), "rpy": list(rpy)},
                      platform={"mass": 10.0}, defaults={"min_tension": 10, "max_tension": 400},
                      forces={"objective": objective}, **extra)


def test_structure_matrix_columns_are_direction_and_moment_in_the_platform_frame(tmp_path):
    spec = eight(tmp_path)
    rep = run(spec, command="optimize").report
    R = rpy_matrix(spec.orientation)
    G = np.array(rep["structure_matrix"])
    for i, c in enumerate(rep["cables"]):
        u_world = np.array(c["anchor"]) - (spec.position + R @ spec.attachments[i])
        assert c["length"] == pytest.approx(np.linalg.norm(u_world))
        u = R.T @ u_world / np.linalg.norm(u_world)
        np.testing.assert_allclose(G[:3, i], u, atol=1e-12)
        np.testing.assert_allclose(G[3:, i], np.cross(spec.attachments[i], u), atol=1e-12)
    # gravity enters in the platform frame
    np.testing.assert_allclose(rep["external_wrench"][:3], 10.0 * R.T @ [0, 0, -G0], atol=1e-12)


def test_tensions_do_not_depend_on_the_world_frame(tmp_path):
    """Rotating anchors, pose and gravity together leaves every tension unchanged."""
    base = eight(tmp_path, name="base")
    a = 0.7
    Rw = rpy_matrix([0.2, -0.3, a])
    moved = load_spec("specs/eight-cable-crossed.yaml")
    cables = [{"name": n, "anchor": (Rw @ p).tolist(), "attachment": b.tolist()} for n, p, b in zip(moved.names, moved.anchors, moved.attachments)]
    Rp = Rw @ rpy_matrix(base.orientation)
    # rpy of Rp (XYZ fixed axes)
    pitch = -math.asin(Rp[2, 0])
    roll, yaw = math.atan2(Rp[2, 1], Rp[2, 2]), math.atan2(Rp[1, 0], Rp[0, 0])
    spec2 = cable_spec(tmp_path, cables, name="rotated", pose={"position": (Rw @ base.position).tolist(), "rpy": [roll, pitch, yaw]},
                       platform={"mass": 10.0}, defaults={"min_tension": 10, "max_tension": 400},
                       task={"gravity": (Rw @ [0, 0, -G0]).tolist()})
    t1 = run(base, command="optimize").report["forces"]["tensions"]
    t2 = run(spec2, command="optimize").report["forces"]["tensions"]
    np.testing.assert_allclose(t2, t1, rtol=1e-7, atol=1e-7)


@pytest.mark.parametrize("objective", ["min_norm", "min_sum", "min_max_normal", "closed_form"])
def test_bounds_are_never_violated(tmp_path, objective):
    rng = np.random.default_rng(11)
    solved = 0
    for k in range(12):
        pos = rng.uniform([-1.2, -0.9, 0.5], [1.2, 0.9, 2.0]).round(3)
        rpy = rng.uniform(-0.2, 0.2, 3).round(3)
        spec = eight(tmp_path, objective, rpy=rpy.tolist(), position=pos.tolist(), name=f"b{k}")
        rep = run(spec, command="optimize").report
        if rep["forces"]["status"] == "optimal":
            solved += 1
            check_tensions(spec, rep)
    assert solved >= 6


def test_task_wrench_acts_in_the_platform_frame(tmp_path):
    yaw = 0.3
    spec = eight(tmp_path, rpy=(0.0, 0.0, yaw), task={"wrench": [5.0, 0, 0, 0, 0, 1.0]})
    rep = run(spec, command="optimize").report
    check_tensions(spec, rep)
    gravity_body = rpy_matrix([0, 0, yaw]).T @ [0, 0, -10.0 * G0]
    np.testing.assert_allclose(rep["external_wrench"], [5.0 + gravity_body[0], gravity_body[1], gravity_body[2], 0, 0, 1.0], atol=1e-12)
    np.testing.assert_allclose(np.array(rep["structure_matrix"]) @ rep["forces"]["tensions"], -np.array(rep["external_wrench"]), atol=1e-8)


def test_dof_of_the_attachment_pattern():
    assert platform_dof([[0, 0, 0]] * 4) == (3, 0)
    assert platform_dof([[0, 0, -0.1], [0, 0, 0.1], [0, 0, 0.3]]) == (3, 2)
    assert platform_dof([[0, 0, 0], [1, 0, 0], [0, 1, 0]]) == (3, 3)
    assert platform_dof([[0, 0], [0, 0]]) == (2, 0)
    assert platform_dof([[0, 0], [0.1, 0]]) == (2, 1)


def test_analyze_reports_wrench_closure(tmp_path):
    rep = run(eight(tmp_path), command="analyze").report
    cl = rep["closure"]
    assert cl["force_closure"] is True and cl["certificate"]["verified"]
    internal = np.array(cl["certificate"]["internal_force"])
    assert np.all(internal > 0)
    rep = run(point_mass(tmp_path, "min_norm"), command="analyze").report
    assert rep["closure"]["force_closure"] is None and "not defined" in rep["closure"]["message"]
