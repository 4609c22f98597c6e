"""The gripper's bodies along the approach: fcl verdicts against an independent distance query,
rejections counted, and the chosen pose's geometry."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh

from graspcli.hands.bodies import CollisionBody, hand_bodies
from graspcli.geometry.se3 import inverse, rpy_matrix
from graspcli.sampling.approach import BLOCKED, FREE, UNREACHED
from graspcli.sampling.pipeline import make_contacts
from graspcli.spec import load_spec
from graspcli.systems.sampled import _Setup

from hand_helpers import gripper_spec

ROOT = Path(__file__).resolve().parents[2]
MUG_JAW = ROOT / "specs" / "sampling" / "mug-parallel-jaw.yaml"


@pytest.fixture(scope="module")
def mug():
    """The shipped spec's setup (60 candidates) and dense samples of the mug's surface."""
    spec = load_spec(str(MUG_JAW))
    setup = _Setup(spec, spec.sampling.seed)
    mesh = spec.body.mesh
    pts, _ = trimesh.sample.sample_surface(mesh, 30000, seed=1)
    return setup, mesh, np.vstack((pts, mesh.vertices))


def body_distance(body, g: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Signed distance (negative inside) of ``points`` (n, 3) from a body posed at ``g`` (object frame), in closed form."""
    x = (points - g[:3, 3]) @ g[:3, :3]  # in the body's frame
    if body.shape == "sphere":
        return np.linalg.norm(x, axis=1) - body.size[0]
    if body.shape == "capsule":
        r, length = body.size
        z = np.clip(x[:, 2], -length / 2, length / 2)
        return np.linalg.norm(x - np.column_stack((0 * z, 0 * z, z)), axis=1) - r
    q = np.abs(x) - 0.5 * np.asarray(body.size)
    return np.linalg.norm(np.maximum(q, 0), axis=1) + np.minimum(q.max(axis=1), 0)


def posed_bodies(setup, contacts, k):
    """(name, body, fingers, offset, object-frame pose) of every body and open fingertip the check visits at angle k."""
    ap = setup.approach
    hand = ap.gripper.hand
    palms, us = ap.palms(contacts)
    placements = ap.reach(contacts)
    closed = hand_bodies(hand, {pl.finger.name: pl.theta for pl in placements})
    opened = hand_bodies(hand, {f.name: q for f, q in zip(hand.fingers, ap.gripper.open_joints)})
    tips = [(CollisionBody(f"{f.name}.fingertip", "sphere", (f.radius,), np.eye(4)), np.eye(4)) for f in hand.fingers]
    for t, p in zip(tips, ap.gripper.open_tips):
        t[1][:3, 3] = p
    out = [(b.name, b, "closed", 0.0, palms[k] @ gb) for b, gb in closed]
    for s in ap.offsets:
        g = palms[k].copy()
        g[:3, 3] -= s * us[k]
        out += [(b.name, b, "open", float(s), g @ gb) for b, gb in opened + tips]
    return out


def test_fcl_verdicts_agree_with_an_independent_distance_query(mug):
    """Every body at every pose of every angle of 8 pairs: fcl's collide against the analytic distance of the mug's surface samples."""
    setup, mesh, samples = mug
    spacing = np.sqrt(mesh.area / len(samples))
    ap = setup.approach
    seen = {True: 0, False: 0}
    hit_depths = []
    for i in range(8):
        contacts = make_contacts(setup.cands.points[i], setup.cands.normals[i], setup.contact)
        if not all(pl.reached for pl in ap.reach(contacts)):
            continue
        for k in range(len(ap.angles)):
            hits = {(n, f, o) for n, f, o in ap.colliding(contacts, k)}
            posed = posed_bodies(setup, contacts, k)
            inside = mesh.contains(np.array([g[:3, 3] for *_, g in posed]))  # a body's centre in the mug
            for (name, body, fingers, off, g), centre_in in zip(posed, inside):
                d = body_distance(body, g, samples).min()
                hit = (name, fingers, off) in hits
                seen[hit] += 1
                if hit:  # a reported collision: the mug's surface reaches into the body (or the body sits in the mug)
                    assert d < 3 * spacing or centre_in, (i, k, name, fingers, off, d)
                    hit_depths.append(d)
                else:  # reported free: no surface sample inside the body, and the body is not inside the mug
                    assert d > 0 and not centre_in, (i, k, name, fingers, off, d)
                if d < -3 * spacing:  # a clear penetration is always reported
                    assert hit, (i, k, name, fingers, off, d)
    assert seen[True] > 10 and seen[False] > 100, seen
    assert np.mean(np.array(hit_depths) < 0) > 0.9  # nearly every reported collision has a sample inside the body


def test_kept_grasps_clearance_is_a_true_lower_bound(mug):
    """The reported clearance (fcl distance) is ≤ every sample's distance and close to the sampled minimum."""
    setup, mesh, samples = mug
    spacing = np.sqrt(mesh.area / len(samples))
    ap = setup.approach
    checked = 0
    for i in range(30):
        contacts = make_contacts(setup.cands.points[i], setup.cands.normals[i], setup.contact)
        res = ap.check(contacts)
        if res.status != FREE:
            continue
        pose = ap.pose(contacts, res.angle_index)
        sampled = min(body_distance(b, g, samples).min() for _, b, _, _, g in posed_bodies(setup, contacts, res.angle_index))
        assert pose.clearance > 0
        assert sampled >= pose.clearance - 1e-9
        assert sampled <= pose.clearance + 3 * spacing
        for b in pose.blocked:  # each refused angle: its body really meets the mug there
            assert (b.body, b.fingers, b.offset) in {(n, f, o) for n, f, o in ap.colliding(contacts, b.angle_index)}
        checked += 1
    assert checked >= 8


def test_blocked_pairs_collide_at_every_angle_and_unreached_pairs_miss(mug):
    setup, _, _ = mug
    ap = setup.approach
    kinds = {FREE: 0, BLOCKED: 0, UNREACHED: 0}
    for i in range(setup.cands.n):
        contacts = make_contacts(setup.cands.points[i], setup.cands.normals[i], setup.contact)
        res = ap.check(contacts)
        kinds[res.status] += 1
        if res.status == BLOCKED:
            assert all(ap.colliding(contacts, k) for k in range(len(ap.angles)))
        elif res.status == UNREACHED:
            width = np.linalg.norm(np.subtract(*ap.targets(contacts)))
            assert not (0.1 - 2 * 0.045 < width < 0.1)  # outside the jaws' span of tip-centre distances
        else:
            assert not ap.colliding(contacts, res.angle_index)
            assert all(ap.colliding(contacts, k) for k in range(res.angle_index))  # the first free angle wins
    assert min(kinds.values()) > 0, kinds


def test_report_counts_pose_and_fingertips(tmp_path):
    from graspcli import systems

    spec = load_spec(str(gripper_spec(tmp_path, "jaw", sampling={"candidates": 80})))
    result = systems.run(spec, command="analyze")
    report = result.report
    c = report["sampling"]["counts"]
    assert c["tried"] == c["rejected_collision"] + c["rejected_reach"] + c["rejected_approach"] + c["not_force_closure"] + c["force_closure"]
    assert c["rejected_approach"] > 0 and c["kept"] == len(report["grasps"]) > 0
    hand = spec.hand_grasp.hand
    profile = result.profile
    assert [g["id"] for g in profile["grasps"]] == [g["id"] for g in report["grasps"]]
    assert profile["object_pose"] == report["grasps"][0]["approach"]["object_pose"]
    for g, pg in zip(report["grasps"], profile["grasps"]):
        ap = g["approach"]
        assert pg["object_pose"] == ap["object_pose"] and pg["approach"]["angle"] == ap["angle"]
        g_po = np.eye(4)
        g_po[:3, :3] = rpy_matrix(ap["object_pose"]["rpy"])
        g_po[:3, 3] = ap["object_pose"]["position"]
        palm = np.eye(4)
        palm[:3, :3] = rpy_matrix(ap["palm_pose"]["rpy"])
        palm[:3, 3] = ap["palm_pose"]["position"]
        np.testing.assert_allclose(inverse(g_po), palm, atol=1e-9)
        d, u = np.array(ap["closing_axis"]), np.array(ap["direction"])
        assert abs(d @ u) < 1e-9 and np.isclose(np.linalg.norm(u), 1)
        assert ap["angle"] == pytest.approx(2 * np.pi * ap["index"] / 8)
        centres = []
        assert g["hand"]["status"] == "feasible" and pg["feasible"]
        for rec, c in zip(g["hand"]["fingers"], g["contacts"]):
            f = hand.finger(rec["finger"])
            tip = f.chain.forward(rec["joint_positions"])[:3, 3]  # palm frame
            want = g_po[:3, :3] @ (np.array(c["position"]) - f.radius * np.array(c["normal"])) + g_po[:3, 3]
            np.testing.assert_allclose(tip, want, atol=1e-8)
            lo, hi = f.chain.limits[0]
            assert lo <= rec["joint_positions"][0] <= hi
            centres.append(np.array(c["position"]) - f.radius * np.array(c["normal"]))
        line = centres[1] - centres[0]
        np.testing.assert_allclose(d, line / np.linalg.norm(line), atol=1e-9)
        assert "grasp_properties" in g and g["forces"]["status"] == "optimal"


def test_too_wide_for_the_jaws_is_rejected_for_reach(tmp_path):
    from graspcli import systems

    path = gripper_spec(tmp_path, "wide", object={"mesh": None, "shape": {"box": [0.2, 0.09, 0.2]}}, sampling={"candidates": 30})
    result = systems.run(load_spec(str(path)), command="analyze")
    report = result.report
    c = report["sampling"]["counts"]
    assert c["rejected_reach"] == c["tried"] - c["rejected_collision"] > 0
    assert report["grasps"] == [] and any("no force-closure grasp" in w for w in report["warnings"])
    profile = result.profile
    assert profile["grasps"] == [] and profile["object_pose"] is None


def test_approach_distance_and_angles_change_the_verdicts(tmp_path):
    """Backing off further or trying fewer angles can only reject more pairs."""
    from graspcli import systems

    counts = {}
    for tag, over in {"base": {}, "far": {"approach_distance": 0.15, "approach_steps": 15}, "one": {"approaches": 1}}.items():
        r = systems.run(load_spec(str(gripper_spec(tmp_path, tag, sampling={"candidates": 60, **over}))), command="analyze")
        counts[tag] = r.report["sampling"]["counts"]
    assert counts["far"]["rejected_approach"] >= counts["base"]["rejected_approach"]
    assert counts["one"]["rejected_approach"] > counts["base"]["rejected_approach"]
    assert counts["one"]["rejected_reach"] == counts["base"]["rejected_reach"]  # reach does not depend on the angle
