"""Hand collision bodies: they follow their finger's chain, and bad ones are one clear line each."""
from __future__ import annotations

import json

import numpy as np
import pytest
import yaml
from scipy.linalg import expm
from typer.testing import CliRunner

from graspcli.cli.app import app
from graspcli.hands.bodies import body_pose, hand_bodies
from graspcli.hands.gripper import gripper
from graspcli.spec.hand import load_hand

from hand_helpers import HANDS, SPECS, random_theta

runner = CliRunner()
BODY_HANDS = [HANDS / "parallel-jaw.yaml", HANDS / "three-finger.yaml"]


def _hat(xi: np.ndarray) -> np.ndarray:
    v, w = xi[:3], xi[3:]
    out = np.zeros((4, 4))
    out[:3, :3] = [[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]]
    out[:3, 3] = v
    return out


@pytest.mark.parametrize("path", BODY_HANDS, ids=lambda p: p.stem)
def test_bodies_follow_the_product_of_their_links_exponentials(path):
    """Finite motion: g_b(θ) = e^{ξ̂1θ1}⋯e^{ξ̂jθj} g_b(0) with matrix exponentials from scipy, not the chain's Rodrigues."""
    hand, _ = load_hand(path)
    rng = np.random.default_rng(3)
    assert any(f.bodies for f in hand.fingers) and hand.bodies
    for _ in range(5):
        for f in hand.fingers:
            th = random_theta(f.chain, rng)
            for b in f.bodies:
                g = np.eye(4)
                for joint, t in zip(f.chain.joints[: b.link], th[: b.link]):
                    g = g @ expm(_hat(joint.twist) * t)
                np.testing.assert_allclose(body_pose(b, f.chain, th), g @ b.pose, atol=1e-12)


@pytest.mark.parametrize("path", BODY_HANDS, ids=lambda p: p.stem)
def test_distal_bodies_ride_with_the_fingertip_and_proximal_ones_ignore_later_joints(path):
    hand, _ = load_hand(path)
    rng = np.random.default_rng(4)
    for f in hand.fingers:
        th0 = np.zeros(f.chain.n)
        for b in f.bodies:
            th = random_theta(f.chain, rng)
            if b.link == f.chain.n:  # rigid with the fingertip frame: its pose relative to the tip is constant
                rel0 = np.linalg.solve(f.chain.forward(th0), body_pose(b, f.chain, th0))
                rel = np.linalg.solve(f.chain.forward(th), body_pose(b, f.chain, th))
                np.testing.assert_allclose(rel, rel0, atol=1e-12)
            moved = th.copy()
            moved[b.link:] += 0.3  # joints beyond the body's link
            np.testing.assert_allclose(body_pose(b, f.chain, moved), body_pose(b, f.chain, th), atol=1e-15)


@pytest.mark.parametrize("path", BODY_HANDS, ids=lambda p: p.stem)
def test_body_velocity_matches_the_spatial_jacobian(path):
    """d/dt of a body's origin by central differences = Σ_{j ≤ link} (v_j + ω_j × p) θ̇_j from J^s."""
    hand, _ = load_hand(path)
    rng = np.random.default_rng(5)
    h = 1e-6
    for f in hand.fingers:
        th = random_theta(f.chain, rng)
        Js = f.chain.spatial_jacobian(th)
        for b in f.bodies:
            p = body_pose(b, f.chain, th)[:3, 3]
            for j in range(f.chain.n):
                d = np.zeros(f.chain.n)
                d[j] = h
                fd = (body_pose(b, f.chain, th + d)[:3, 3] - body_pose(b, f.chain, th - d)[:3, 3]) / (2 * h)
                want = Js[:3, j] + np.cross(Js[3:, j], p) if j < b.link else np.zeros(3)
                np.testing.assert_allclose(fd, want, atol=1e-8)


def test_parallel_jaw_geometry_and_bodies():
    hand, _ = load_hand(HANDS / "parallel-jaw.yaml")
    g = gripper(hand)
    np.testing.assert_allclose(g.closing, [0, 1, 0])
    np.testing.assert_allclose(g.approach, [0, 0, 1])
    np.testing.assert_allclose(g.centre, [0, 0, 0.12])
    assert g.opening == pytest.approx(0.1)
    names = [b.name for b, _ in hand_bodies(hand, {"left": [0.0], "right": [0.0]})]
    assert names == ["housing", "left_plate", "right_plate"]
    # closing a jaw by q slides its plate by q along its axis; the housing stays
    posed = dict((b.name, gp) for b, gp in hand_bodies(hand, {"left": [0.02], "right": [0.01]}))
    np.testing.assert_allclose(posed["left_plate"][:3, 3], [0, -0.055 + 0.02, 0.0775])
    np.testing.assert_allclose(posed["right_plate"][:3, 3], [0, 0.055 - 0.01, 0.0775])
    np.testing.assert_allclose(posed["housing"][:3, 3], [0, 0, 0.015])


def test_palm_pose_puts_the_fingertip_targets_on_the_closing_axis_at_every_angle():
    hand, _ = load_hand(HANDS / "parallel-jaw.yaml")
    g = gripper(hand)
    rng = np.random.default_rng(6)
    for _ in range(20):
        s1 = rng.normal(scale=0.05, size=3)
        s2 = s1 + rng.normal(size=3) / 30
        w = np.linalg.norm(s2 - s1)
        angles = rng.uniform(0, 2 * np.pi, size=4)
        palms, us = g.palm_poses(s1, s2, angles)
        for gop, u in zip(palms, us):
            R, t = gop[:3, :3], gop[:3, 3]
            np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
            assert np.linalg.det(R) == pytest.approx(1.0)
            for s, sign in ((s1, -1), (s2, 1)):  # palm-frame targets m ∓ w/2 a, whatever the angle
                np.testing.assert_allclose(R.T @ (s - t), g.centre + sign * 0.5 * w * g.closing, atol=1e-12)
            np.testing.assert_allclose(R @ g.approach, u, atol=1e-12)
            assert abs(u @ (s2 - s1)) < 1e-12


# -- bad hand files -----------------------------------------------------------------

JAW = {
    "name": "jaw",
    "palm": {"bodies": [{"box": [0.05, 0.15, 0.03], "position": [0, 0, 0.015]}]},
    "fingers": [
        {"name": "a", "joints": [{"name": "ja", "type": "prismatic", "axis": [0, 1, 0], "limits": [0, 0.04], "max_torque": 40}],
         "tip": {"position": [0, -0.05, 0.12]}, "radius": 0.008, "max_force": 50,
         "bodies": [{"box": [0.02, 0.01, 0.09], "position": [0, -0.055, 0.08]}]},
        {"name": "b", "joints": [{"name": "jb", "type": "prismatic", "axis": [0, -1, 0], "limits": [0, 0.04], "max_torque": 40}],
         "tip": {"position": [0, 0.05, 0.12]}, "radius": 0.008, "max_force": 50},
    ],
}


def _edited(path: list, value):
    hand = yaml.safe_load(yaml.safe_dump(JAW))
    node = hand
    for k in path[:-1]:
        node = node[k]
    if value is None:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return hand


def _sampling_spec(tmp_path, hand: dict, **sampling) -> str:
    (tmp_path / "h.yaml").write_text(yaml.safe_dump(hand))
    spec = {"object": {"shape": {"box": [0.05, 0.04, 0.05]}}, "hand": "h.yaml",
            "sampling": {"candidates": 20, "keep": 2, **sampling}}
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(spec))
    return str(tmp_path / "s.yaml")


def _one_error_line(tmp_path, spec: str) -> str:
    out = tmp_path / "out"
    r = runner.invoke(app, ["analyze", spec, "-o", str(out), "-q"])
    assert r.exit_code == 2, r.output
    assert not (out / "s.report.json").exists() and not (out / "s.profile.yaml").exists()
    lines = [ln for ln in r.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in lines[0], lines
    return lines[0]


@pytest.mark.parametrize("edit, field, words", [
    ((["fingers", 0, "bodies", 0, "box"], None), "fingers[0].bodies[0]", "expected exactly one shape of box, capsule, sphere; got none"),
    ((["fingers", 0, "bodies", 0, "sphere"], 0.01), "fingers[0].bodies[0]", "got box and sphere"),
    ((["fingers", 0, "bodies", 0, "box"], [0.02, -0.01, 0.09]), "fingers[0].bodies[0].box", "expected full extents [x, y, z] [m]: 3 positive numbers, got [0.02, -0.01, 0.09]"),
    ((["fingers", 0, "bodies", 0, "box"], [0.02, 0.01]), "fingers[0].bodies[0].box", "3 positive numbers, got [0.02, 0.01]"),
    ((["palm", "bodies", 0], {"capsule": [0.01]}), "palm.bodies[0].capsule", "expected [radius, length] [m]: 2 positive numbers, got [0.01]"),
    ((["palm", "bodies", 0], {"sphere": -0.01}), "palm.bodies[0].sphere", "expected a positive number, got -0.01"),
    ((["fingers", 0, "bodies", 0, "link"], 2), "fingers[0].bodies[0].link", "finger 'a' has 1 joint; expected 0 (the palm) to 1 (after its last joint), got 2"),
    ((["palm", "bodies", 0, "link"], 1), "palm.bodies[0].link", "palm bodies are fixed to the palm"),
    ((["fingers", 0, "bodies", 0, "rpy"], [0, 0]), "fingers[0].bodies[0].rpy", "expected a 3-vector"),
    ((["fingers", 0, "bodies", 0, "boxx"], [1, 1, 1]), "fingers[0].bodies[0].boxx", "unknown key 'boxx'; did you mean 'box'?"),
    ((["fingers", 1, "bodies"], [{"name": "housing", "sphere": 0.01}, {"name": "housing", "sphere": 0.01}]),
     "fingers[1].bodies[1].name", "body name 'housing' is already used by fingers[1].bodies[0]"),
    ((["fingers", 0, "open"], [0.05]), "fingers[0].open", "expected values within the joint limits; 'ja' outside"),
    ((["fingers", 0, "open"], [0.0, 0.0]), "fingers[0].open", "finger 'a' has 1 joint (ja), got 2 values"),
    ((["palm", "approach"], [0, 0, 0]), "palm.approach", "expected a non-zero 3-vector"),
    ((["palm", "approach"], [0, 2, 0]), "palm.approach", "the hand's approach is parallel to the closing axis"),
])
def test_bad_bodies_and_openings_are_one_line_in_the_hand_file(tmp_path, edit, field, words):
    line = _one_error_line(tmp_path, _sampling_spec(tmp_path, _edited(*edit)))
    assert line.startswith(f"{tmp_path / 'h.yaml'}: {field}: "), line
    assert words in line, line


def test_an_unlimited_jaw_needs_an_opening(tmp_path):
    hand = _edited(["fingers", 1, "joints", 0, "limits"], None)
    line = _one_error_line(tmp_path, _sampling_spec(tmp_path, hand))
    assert line.startswith(f"{tmp_path / 'h.yaml'}: fingers[1].open: sampling needs the open finger"), line
    assert "['jb'] have no lower limit" in line
    hand["fingers"][1]["open"] = [0.0]  # then it samples
    spec = _sampling_spec(tmp_path, hand)
    assert runner.invoke(app, ["validate", spec]).exit_code == 0


def test_coinciding_open_fingertips_are_refused(tmp_path):
    hand = _edited(["fingers", 1, "tip", "position"], [0, -0.05, 0.12])
    for f in hand["fingers"]:  # an opening given where they coincide (the widest opening would part them)
        f["open"] = [0.0]
    line = _one_error_line(tmp_path, _sampling_spec(tmp_path, hand))
    assert line.startswith(f"{tmp_path / 'h.yaml'}: fingers: the open fingertips of hand 'jaw' coincide"), line


def test_bodies_are_optional_and_leave_explicit_contact_reports_unchanged(tmp_path):
    """The shipped parallel-jaw spec gives the same grasp with and without the hand's bodies."""
    bare = yaml.safe_load((HANDS / "parallel-jaw.yaml").read_text())
    bare.pop("palm")
    for f in bare["fingers"]:
        f.pop("bodies")
    (tmp_path / "hands").mkdir()
    (tmp_path / "hands" / "parallel-jaw.yaml").write_text(yaml.safe_dump(bare))
    plain, _ = load_hand(tmp_path / "hands" / "parallel-jaw.yaml")
    assert plain.bodies == () and all(f.bodies == () for f in plain.fingers)
    (tmp_path / "specs").mkdir()
    (tmp_path / "specs" / "parallel-jaw-box.yaml").write_text((SPECS / "parallel-jaw-box.yaml").read_text())
    grasps = []
    for spec, out in ((SPECS / "parallel-jaw-box.yaml", tmp_path / "a"), (tmp_path / "specs" / "parallel-jaw-box.yaml", tmp_path / "b")):
        assert runner.invoke(app, ["analyze", str(spec), "-o", str(out), "-q"]).exit_code == 0
        g = json.loads((out / "parallel-jaw-box.report.json").read_text())["grasps"][0]
        g["hand"].pop("file")
        grasps.append(g)
    assert grasps[0] == grasps[1]
