"""Hardware profiles of the shipped hand specs: written, within every limit, torques
equal to Jᵀf recomputed independently from the report, deterministic, snapshotted."""
from __future__ import annotations

import json
import os

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from conftest import normalise

from graspcli.cli.app import app
from graspcli.geometry.se3 import pose, rpy_matrix
from graspcli.spec.hand import load_hand

from hand_helpers import HAND_SPECS, ROOT, fd_point_motion

runner = CliRunner()
NAMES = [p.stem for p in HAND_SPECS]


def analyze(out, *specs, jobs=1):
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        r = runner.invoke(app, ["analyze", *[f"specs/{s}.yaml" for s in specs], "-o", str(out), "-q", "-j", str(jobs)])
    finally:
        os.chdir(cwd)
    assert r.exit_code == 0, r.output
    return out


@pytest.fixture(scope="module")
def out(tmp_path_factory):
    return analyze(tmp_path_factory.mktemp("prof"), *NAMES)


def load(out, name):
    text = (out / f"{name}.profile.yaml").read_text()
    return text, yaml.safe_load(text), json.loads((out / f"{name}.report.json").read_text())


@pytest.mark.parametrize("name", NAMES)
def test_profile_is_versioned_and_feasible(out, name):
    text, prof, rep = load(out, name)
    assert text.startswith("format: graspcli-profile/1\n")
    g = prof["grasps"][0]
    assert g["feasible"] is True and rep["grasps"][0]["hand"]["status"] == "feasible"
    hand, _ = load_hand(ROOT / "hands" / prof["hand"]["file"].split("/")[-1])
    assert prof["joint_order"] == list(hand.joint_names)
    assert len(g["joint_torques"]) == len(g["joint_positions"]) == hand.dof


@pytest.mark.parametrize("name", NAMES)
def test_no_limit_is_exceeded_in_a_written_profile(out, name):
    _, prof, _ = load(out, name)
    hand, _ = load_hand(ROOT / "hands" / prof["hand"]["file"].split("/")[-1])
    for f in prof["grasps"][0]["fingers"]:
        finger = hand.finger(f["finger"])
        m = f["margins"]
        assert min(m["torque"]) >= 0 and m["force"] >= 0 and m["friction"] >= 0
        assert all(v >= 0 for v in m["joint_position"] if v is not None)
        # and against the hand file itself, not only the written margins
        assert np.all(np.abs(f["joint_torques"]) <= finger.chain.max_torques)
        assert np.linalg.norm(f["force"]["object_frame"]) <= finger.max_force
        lim = finger.chain.limits
        assert np.all(np.array(f["joint_positions"]) >= lim[:, 0]) and np.all(np.array(f["joint_positions"]) <= lim[:, 1])
        assert 0.0 <= m["friction_use"] <= 1.0


@pytest.mark.parametrize("name", NAMES)
def test_profile_torques_are_J_transpose_f_from_the_report(out, name):
    """τ_j = v_j·f + ω_j·m with v_j, ω_j by finite differences of forward kinematics."""
    _, prof, rep = load(out, name)
    spec = yaml.safe_load((ROOT / "specs" / f"{name}.yaml").read_text())
    op = spec.get("object_pose", {})
    g_po = pose(rpy_matrix(op.get("rpy", [0, 0, 0])), op.get("position", [0, 0, 0]))
    R = g_po[:3, :3]
    hand, _ = load_hand(ROOT / "hands" / prof["hand"]["file"].split("/")[-1])
    grasp = rep["grasps"][0]
    forces = grasp["forces"]
    for f in prof["grasps"][0]["fingers"]:
        i = f["contact"]
        c = grasp["contacts"][i]
        finger = hand.finger(f["finger"])
        p_palm = R @ np.array(c["position"]) + g_po[:3, 3]
        V, W = fd_point_motion(finger.chain, np.array(f["joint_positions"]), p_palm)
        force = R @ np.array(forces["contact_forces"][i])
        moment = R @ (forces["contact_moments"][i] * np.array(c["normal"]))
        tau = V.T @ force + W.T @ moment
        assert np.allclose(f["joint_torques"], tau, atol=1e-7 * max(1.0, np.abs(tau).max())), (name, f["finger"])
        assert np.allclose(np.array(f["force"]["object_frame"]), forces["contact_forces"][i], atol=1e-12)
    order = prof["joint_order"]
    flat = dict(zip(order, prof["grasps"][0]["joint_torques"]))
    for f in prof["grasps"][0]["fingers"]:
        assert [flat[n] for n in f["joints"]] == f["joint_torques"]


def test_profiles_are_deterministic_across_jobs(out, tmp_path):
    again = analyze(tmp_path, *NAMES, jobs=2)
    for name in NAMES:
        assert (again / f"{name}.profile.yaml").read_bytes() == (out / f"{name}.profile.yaml").read_bytes()




@pytest.mark.parametrize("name", NAMES)
def test_profile_snapshot(out, name, snapshot):
    _, prof, _ = load(out, name)
    assert normalise(prof) == snapshot


def test_a_grasp_the_hand_cannot_reach_gets_no_set_points(tmp_path):
    spec = yaml.safe_load((ROOT / "specs" / "three-finger-cylinder.yaml").read_text())
    spec["object_pose"] = {"position": [0, 0, 0.3]}  # far above the fingertips
    spec["hand"] = str(ROOT / "hands" / "three-finger.yaml")
    p = tmp_path / "far.yaml"
    p.write_text(yaml.safe_dump(spec))
    r = runner.invoke(app, ["optimize", str(p), "-o", str(tmp_path / "o"), "-q"])
    assert r.exit_code == 0, r.output
    prof = yaml.safe_load((tmp_path / "o" / "three-finger-cylinder.profile.yaml").read_text())
    g = prof["grasps"][0]
    assert g["feasible"] is False and "fingers" not in g and "joint_torques" not in g
    assert "finger 'F1' cannot reach contacts[0]" in g["reason"] and " m from it" in g["reason"]
    rep = json.loads((tmp_path / "o" / "three-finger-cylinder.report.json").read_text())
    fingers = rep["grasps"][0]["hand"]["fingers"]
    assert all(not f["reached"] and f["placement_residual"] > 0.01 for f in fingers)


def test_given_joints_outside_their_limits_exceed_the_hand(tmp_path):
    hand = yaml.safe_load((ROOT / "hands" / "parallel-jaw.yaml").read_text())
    for f in hand["fingers"]:
        f["joints"][0]["limits"] = [0.0, 0.02]  # the box needs the jaws closed by 0.022 m
    (tmp_path / "h.yaml").write_text(yaml.safe_dump(hand))
    spec = yaml.safe_load((ROOT / "specs" / "parallel-jaw-box.yaml").read_text())
    spec["hand"] = "h.yaml"
    for c in spec["contacts"]:
        c["joints"] = [0.022]
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(spec))
    r = runner.invoke(app, ["analyze", str(tmp_path / "s.yaml"), "-o", str(tmp_path / "o"), "-q"])
    assert r.exit_code == 0, r.output
    rep = json.loads((tmp_path / "o" / "parallel-jaw-box.report.json").read_text())
    h = rep["grasps"][0]["hand"]
    assert h["status"] == "limit_exceeded" and all(f["reached"] and f["source"] == "given" for f in h["fingers"])
    assert "joint 'left_jaw' at 0.022 is outside its position limits by 0.002" in h["message"]
    g = yaml.safe_load((tmp_path / "o" / "parallel-jaw-box.profile.yaml").read_text())["grasps"][0]
    assert g["feasible"] is False and "fingers" not in g
