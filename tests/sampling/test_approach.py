"""Real-style grippers along the approach: URDF collision shapes, the opening from the limits,
and the palm placed along the approach so that revolute fingers reach."""
from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import fcl
import numpy as np
import pytest
import trimesh
import yaml
from typer.testing import CliRunner

from graspcli.cli.app import app
from graspcli.contact.models import ContactModel
from graspcli.errors import SpecError
from graspcli.hands.gripper import gripper
from graspcli.geometry.se3 import inverse
from graspcli.sampling.approach import BLOCKED, FREE, UNREACHED, ApproachChecker
from graspcli.sampling.collision import FingertipChecker
from graspcli.sampling.pipeline import ContactSpec, make_contacts
from graspcli.spec import load_spec
from graspcli.spec.hand import load_hand
from graspcli.systems.sampled import _Setup
from graspcli.tol import PLACEMENT_TOL

ROOT = Path(__file__).resolve().parents[2]
HANDS = ROOT / "hands"
SAMPLING = ROOT / "specs" / "sampling"
runner = CliRunner()
SOFT = ContactSpec(ContactModel.SOFT, 0.8, 0.005)


def test_collision_boxes_come_from_the_urdf():
    hand, _ = load_hand(HANDS / "mimic-jaw.yaml")
    (palm,) = hand.bodies
    assert (palm.name, palm.shape, palm.size, palm.link, palm.pad, palm.source) == ("hand_0", "box", (0.06, 0.2, 0.06), 0, False, "urdf")
    assert np.allclose(palm.pose[:3, 3], [0, 0, 0.03])
    left = hand.finger("left").bodies[0]
    assert left.shape == "box" and left.link == 1 and left.pad  # moves with the jaw, carries the pad
    assert np.allclose(left.pose[:3, 3], [0, 0.008 + 0.006, 0.0584 + 0.027])
    pr2, _ = load_hand(HANDS / "revolute-gripper.yaml")
    assert [(b.link, b.pad) for b in pr2.finger("right").bodies] == [(1, False), (2, True)]


def test_hand_file_bodies_win_where_given(tmp_path):
    doc = yaml.safe_load((HANDS / "mimic-jaw.yaml").read_text())
    doc["urdf"] = str(HANDS / "mimic-jaw.urdf")
    doc["palm"] = {"bodies": [{"name": "my_housing", "box": [0.05, 0.1, 0.02], "position": [0, 0, 0.01]}]}
    doc["fingers"][1]["bodies"] = []  # none at all for the right jaw
    (tmp_path / "h.yaml").write_text(yaml.safe_dump(doc))
    hand, _ = load_hand(tmp_path / "h.yaml")
    assert [b.name for b in hand.bodies] == ["my_housing"] and hand.bodies[0].source == "hand"
    assert [b.name for b in hand.finger("left").bodies] == ["leftfinger_0"]
    assert hand.finger("right").bodies == ()


def _shapes_urdf(tmp_path, mesh_line: str) -> Path:
    box = trimesh.creation.box([1.0, 2.0, 3.0])
    box.export(tmp_path / "block.stl")
    text = (HANDS / "mimic-jaw.urdf").read_text().replace(
        '<link name="hand">',
        '<link name="hand">\n    <collision><origin xyz="0 0 -0.02"/><geometry><cylinder radius="0.03" length="0.01"/></geometry></collision>'
        '\n    <collision><origin xyz="0 0.05 -0.02"/><geometry><sphere radius="0.01"/></geometry></collision>'
        f'\n    {mesh_line}')
    (tmp_path / "mimic-jaw.urdf").write_text(text)
    (tmp_path / "h.yaml").write_text((HANDS / "mimic-jaw.yaml").read_text())
    return tmp_path / "h.yaml"


def test_cylinder_sphere_and_scaled_mesh_shapes(tmp_path):
    path = _shapes_urdf(tmp_path, '<collision><origin xyz="0 0 -0.1"/><geometry><mesh filename="package://gripper/block.stl" scale="0.01 0.01 0.01"/></geometry></collision>')
    hand, _ = load_hand(path)
    shapes = {b.shape: b for b in hand.bodies}
    assert set(shapes) == {"box", "cylinder", "sphere", "mesh"}
    assert shapes["cylinder"].size == (0.03, 0.01) and shapes["sphere"].size == (0.01,)
    mesh = shapes["mesh"]
    assert np.allclose(mesh.size, [0.01, 0.02, 0.03]) and np.allclose(np.ptp(mesh.vertices, axis=0), [0.01, 0.02, 0.03])
    # the fcl shapes are the URDF's: a point 1 mm inside / outside each, against a tiny sphere
    from graspcli.sampling.approach import fcl_geometry

    probe = fcl.CollisionObject(fcl.Sphere(1e-4), fcl.Transform())
    for body, inside, outside in ((shapes["cylinder"], [0.029, 0, 0], [0.031, 0, 0]), (shapes["sphere"], [0, 0, 0.009], [0, 0, 0.011]),
                                  (shapes["mesh"], [0.0049 - 0.0002, 0, 0], [0.0053, 0, 0])):
        obj = fcl.CollisionObject(fcl_geometry(body), fcl.Transform())
        for p, want in ((inside, body.shape != "mesh"), (outside, False)):
            probe.setTranslation(np.asarray(p, dtype=float))
            assert (fcl.collide(obj, probe, fcl.CollisionRequest(), fcl.CollisionResult()) > 0) == want, (body.shape, p)
    # a mesh body meets what crosses its surface
    probe.setTranslation(np.array([0.005, 0.0, 0.0]))
    assert fcl.collide(fcl.CollisionObject(fcl_geometry(mesh), fcl.Transform()), probe, fcl.CollisionRequest(), fcl.CollisionResult()) > 0


def test_a_missing_collision_mesh_is_one_line_in_the_hand_file(tmp_path):
    path = _shapes_urdf(tmp_path, '<collision><geometry><mesh filename="package://gripper/meshes/nowhere.obj"/></geometry></collision>')
    with pytest.raises(SpecError) as exc:
        load_hand(path)
    (p,) = exc.value.problems
    assert p.field == "palm.bodies" and "link 'hand' collision[2]" in p.message and "'package://gripper/meshes/nowhere.obj' is not found" in p.message
    # giving the palm's bodies in the hand file reads none of the URDF's palm collisions
    doc = yaml.safe_load(path.read_text())
    doc["palm"] = {"bodies": [{"box": [0.06, 0.2, 0.06], "position": [0, 0, 0.03]}]}
    path.write_text(yaml.safe_dump(doc))
    assert load_hand(path)[0].bodies[0].source == "hand"


def _slab_pair():
    """Contacts in the middle of the 50 mm faces of a 200 x 50 x 200 mm slab (object frame)."""
    return make_contacts(np.array([[0, 0.025, 0], [0, -0.025, 0]]), np.array([[0, -1.0, 0], [0, 1.0, 0]]), SOFT)


def test_a_urdf_collision_box_rejects_a_pair_the_spheres_pass(tmp_path):
    """The jaw reaches 50 mm, its pads are clear, but the URDF's housing box meets the slab at every approach."""
    slab = fcl.Box(0.2, 0.05, 0.2)
    contacts = _slab_pair()
    hand, _ = load_hand(HANDS / "mimic-jaw.yaml")
    tips = FingertipChecker(slab, 0.008)
    assert tips.collision_free(np.array([[c.position for c in contacts]]), np.array([[c.normal for c in contacts]]))[0]
    ap = ApproachChecker(gripper(hand), slab)
    verdict = ap.check(contacts)
    assert verdict.status == BLOCKED and all(pl.reached for pl in verdict.placements)
    assert {b for b, _, _ in ap.colliding(contacts, 0)} == {"hand_0"}
    # the same gripper with spheres only (no bodies) is free
    doc = yaml.safe_load((HANDS / "mimic-jaw.yaml").read_text())
    doc["urdf"] = str(HANDS / "mimic-jaw.urdf")
    doc["palm"] = {"bodies": []}
    for f in doc["fingers"]:
        f["bodies"] = []
    (tmp_path / "h.yaml").write_text(yaml.safe_dump(doc))
    bare, _ = load_hand(tmp_path / "h.yaml")
    assert ApproachChecker(gripper(bare), slab).check(contacts).status == FREE


@pytest.mark.parametrize("pad, status", [(False, BLOCKED), (True, FREE)])
def test_pads_are_skipped_at_the_closed_pose_and_checked_open(tmp_path, pad, status):
    """Finger boxes whose inner faces reach 1 mm past the pads (as a finger mesh's surface does): as pads they may
    touch the object when closed on it, and are still checked with the fingers open."""
    doc = yaml.safe_load((HANDS / "mimic-jaw.yaml").read_text())
    doc["urdf"] = str(HANDS / "mimic-jaw.urdf")
    for f, sign in zip(doc["fingers"], (1, -1)):
        f["bodies"] = [{"box": [0.02, 0.012, 0.054], "position": [0, sign * 0.005, 0.0584 + 0.027], "pad": pad}]
    (tmp_path / "h.yaml").write_text(yaml.safe_dump(doc))
    hand, _ = load_hand(tmp_path / "h.yaml")
    thin = fcl.Box(0.01, 0.05, 0.01)  # small enough that the housing stays clear
    ap = ApproachChecker(gripper(hand), thin)
    contacts = _slab_pair()
    assert ap.check(contacts).status == status
    hits = ap.colliding(contacts, 0)
    assert {(b, fingers) for b, fingers, _ in hits} == (set() if pad else {("left.bodies[0]", "closed"), ("right.bodies[0]", "closed")})
    # open, the same boxes meet an object wider than the opening between them: checked whatever pad says
    wide = fcl.Box(0.01, 0.079, 0.01)  # faces 1.5 mm inside the open boxes' inner faces (0.04 - 0.001 each side)
    blocked = ApproachChecker(gripper(hand), wide)
    inner = make_contacts(np.array([[0, 0.0395, 0], [0, -0.0395, 0]]), np.array([[0, -1.0, 0], [0, 1.0, 0]]), SOFT)
    assert blocked.check(inner).status == BLOCKED
    assert ("left.bodies[0]", "open", 0.0) in blocked.colliding(inner, 0)


def test_the_panda_style_jaw_opens_at_its_upper_limit_without_open():
    hand, _ = load_hand(HANDS / "mimic-jaw.yaml")
    assert all(f.open_joints is None for f in hand.fingers)
    g = gripper(hand)
    assert [q.tolist() for q in g.open_joints] == [[0.04], [0.04]]
    assert np.isclose(g.opening, 2 * 0.04 + 2 * 0.008)  # pads 80 mm apart, sphere centres 96 mm
    assert np.allclose(g.approach, [0, 0, 1]) and np.allclose(g.closing, [0, -1, 0])
    # the lower limits (the old default) are the closed jaw: pad spheres touching
    lo = [f.chain.forward(f.chain.limits[:, 0])[:3, 3] for f in hand.fingers]
    assert np.isclose(np.linalg.norm(lo[1] - lo[0]), 2 * 0.008)
    # a parallel jaw that is open at its lower limits keeps them exactly
    jaw, _ = load_hand(HANDS / "parallel-jaw.yaml")
    assert [q.tolist() for q in gripper(jaw).open_joints] == [[0.0], [0.0]]


def test_the_revolute_gripper_opens_where_its_pads_swing_widest():
    hand, _ = load_hand(HANDS / "revolute-gripper.yaml")
    g = gripper(hand)
    assert np.allclose([q.tolist() for q in g.open_joints], [[0.548, 0.548]] * 2)
    grid = np.linspace(0, 0.548, 200)
    widths = [np.linalg.norm(np.subtract(*[f.chain.forward(th)[:3, 3] for f, th in
                                           zip(hand.fingers, hand.joint_values([q]).values())])) for q in grid]
    assert g.opening >= max(widths) - 1e-12


@pytest.fixture(scope="module")
def box_setup():
    spec = load_spec(str(SAMPLING / "box-revolute-gripper.yaml"))
    spec = replace(spec, sampling=replace(spec.sampling, candidates=40))
    return spec, _Setup(spec, spec.sampling.seed)


def test_the_revolute_gripper_keeps_grasps_with_the_palm_free_along_the_approach(box_setup):
    spec, setup = box_setup
    ev = setup.evaluate(0, setup.cands.n)
    assert len(ev.closed) > 0 and ev.unreached > 0
    # pinned at the grasp centre, as before: a swinging pad reaches only its open width, so no pair is taken
    pinned = ApproachChecker(setup.approach.gripper, setup.surface.collision_geometry(), spec.sampling.approaches,
                             spec.sampling.approach_distance, spec.sampling.approach_steps, palm_free=False)
    statuses = []
    for i in np.flatnonzero(setup.checker.collision_free(setup.cands.points, setup.cands.tip_normals)):
        contacts = make_contacts(setup.cands.points[i], setup.cands.normals[i], setup.contact)
        statuses.append(pinned.check(contacts).status)
    assert statuses and set(statuses) == {UNREACHED}


def test_the_revolute_gripper_end_to_end(tmp_path):
    """CLI on the shipped box spec (60 candidates): grasps kept, rejections counted, fingertips on their contacts at the moved palm."""
    doc = yaml.safe_load((SAMPLING / "box-revolute-gripper.yaml").read_text())
    doc["sampling"]["candidates"] = 60
    doc["object"]["mesh"] = str(ROOT / "meshes" / "box.stl")
    doc["hand"] = str(HANDS / "revolute-gripper.yaml")
    doc["name"] = "rev"
    path = tmp_path / "rev.yaml"
    path.write_text(yaml.safe_dump(doc))
    r = runner.invoke(app, ["analyze", str(path), "-o", str(tmp_path / "out"), "-q"])
    assert r.exit_code == 0, r.output
    rep = json.loads((tmp_path / "out" / "rev.report.json").read_text())
    c = rep["sampling"]["counts"]
    assert c["kept"] > 0 and c["rejected_reach"] > 0
    assert c["tried"] == c["rejected_collision"] + c["rejected_reach"] + c["rejected_approach"] + c["not_force_closure"] + c["force_closure"]
    hand, _ = load_hand(HANDS / "revolute-gripper.yaml")
    prof = yaml.safe_load((tmp_path / "out" / "rev.profile.yaml").read_text())
    assert prof["joint_order"] == ["l_finger_joint"] and len(prof["coupled_joints"]) == 3
    moved = 0
    for g in rep["grasps"]:
        assert g["hand"]["status"] == "feasible"
        moved += "palm_offset" in g["approach"]
        palm = np.eye(4)
        from graspcli.geometry.se3 import rpy_matrix

        palm[:3, :3] = rpy_matrix(g["approach"]["palm_pose"]["rpy"])
        palm[:3, 3] = g["approach"]["palm_pose"]["position"]
        q = g["hand"]["fingers"][0]["joint_positions"][0]
        for f, th, contact in zip(hand.fingers, hand.joint_values([q]).values(), g["contacts"]):
            centre = palm[:3, :3] @ f.chain.forward(th)[:3, 3] + palm[:3, 3]
            want = np.array(contact["position"]) - f.radius * np.array(contact["normal"])
            assert np.linalg.norm(centre - want) <= PLACEMENT_TOL
    assert moved > 0


def test_a_jaw_without_an_upper_limit_needs_an_opening():
    """A free joint with no upper limit has no widest opening: a GripperError naming it (one line under validate)."""
    from graspcli.hands.chain import Chain, Joint, JointType
    from graspcli.hands.gripper import GripperError
    from graspcli.hands.model import Finger, Hand
    from graspcli.geometry.se3 import pose, prismatic_twist

    fingers = [Finger(n, Chain((Joint(f"j{n}", JointType.PRISMATIC, prismatic_twist([0, s, 0]), 0.0, hi, 10.0),),
                               pose(None, [0, -s * 0.05, 0.1])), 0.005, 10.0)
               for n, s, hi in (("a", 1.0, 0.04), ("b", -1.0, np.inf))]
    with pytest.raises(GripperError, match=r"joints \['jb'\] have no upper limit") as exc:
        gripper(Hand("h", tuple(fingers)))
    assert exc.value.field == "fingers"
    fingers[1] = replace(fingers[1], open_joints=np.array([0.0]))
    assert gripper(Hand("h", tuple(fingers))).open_joints[1].tolist() == [0.0]


def test_sampled_grasps_rejected_by_urdf_boxes_that_spheres_alone_pass(tmp_path):
    """Antipodal sampling on a 200 x 50 x 200 mm slab: the pairs the URDF gripper loses to its boxes are kept by the same
    gripper with fingertip spheres only, and the body that blocks them is one of the URDF's."""
    doc = yaml.safe_load((HANDS / "mimic-jaw.yaml").read_text())
    doc["urdf"] = str(HANDS / "mimic-jaw.urdf")
    doc["palm"] = {"bodies": []}
    for f in doc["fingers"]:
        f["bodies"] = []
    (tmp_path / "bare.yaml").write_text(yaml.safe_dump(doc))
    evs, setups = [], []
    for hand in (HANDS / "mimic-jaw.yaml", tmp_path / "bare.yaml"):
        spec = {"name": "slab", "object": {"shape": {"box": [0.2, 0.05, 0.2]}, "mass": 0.2}, "hand": str(hand),
                "sampling": {"method": "antipodal", "candidates": 24, "keep": 5, "seed": 1}}
        (tmp_path / "slab.yaml").write_text(yaml.safe_dump(spec))
        s = load_spec(str(tmp_path / "slab.yaml"))
        setup = _Setup(s, 1)
        setups.append(setup)
        evs.append(setup.evaluate(0, setup.cands.n))
    urdf, bare = evs
    assert urdf.free == bare.free  # the same fingertip-sphere verdicts
    lost = sorted(set(bare.closed) - set(urdf.closed))
    assert urdf.blocked > 0 and lost and bare.blocked == 0
    ap = setups[0].approach
    bodies = {b.name: b for b in ap.gripper.hand.bodies} | {b.name: b for f in ap.gripper.hand.fingers for b in f.bodies}
    for i in lost:
        contacts = make_contacts(setups[0].cands.points[i], setups[0].cands.normals[i], setups[0].contact)
        hits = ap.colliding(contacts, 0)
        assert hits and all(bodies[b].source == "urdf" for b, _, _ in hits if b in bodies)


def test_a_tie_in_clearance_names_the_first_body_whatever_the_rounding(monkeypatch):
    # The open fingertips of a symmetric jaw are at one distance from the mug but for the rounding of
    # their poses (~1e-18 m); the smaller won, so another BLAS named the other fingertip. A rounding-sized
    # change of every distance must leave the named body as it is.
    spec = load_spec(str(SAMPLING / "mug-mimic-jaw.yaml"))
    spec = replace(spec, sampling=replace(spec.sampling, candidates=60))
    setup = _Setup(spec, spec.sampling.seed)
    poses = []
    for i in np.flatnonzero(setup.checker.collision_free(setup.cands.points, setup.cands.tip_normals)):
        contacts = make_contacts(setup.cands.points[i], setup.cands.normals[i], setup.contact)
        result = setup.approach.check(contacts)
        if result.status == FREE:
            poses.append((contacts, result.angle_index))
    exact = fcl.distance
    seen: list[float] = []
    nudge = [0.0]

    def distance(*args):  # with nudge on, every other distance a rounding step (1e-15 relative) longer
        d = exact(*args)
        seen.append(d)
        return d * (1.0 + nudge[0] * (len(seen) % 2))

    monkeypatch.setattr(fcl, "distance", distance)
    plain, ties = [], 0
    for c, k in poses:
        seen.clear()
        plain.append(setup.approach.pose(c, k))
        d = sorted(seen)
        ties += d[1] - d[0] <= 1e-15
    assert len(poses) >= 5 and ties >= 2  # the case holds ties
    nudge[0] = 1e-15
    for (c, k), a in zip(poses, plain):
        b = setup.approach.pose(c, k)
        assert (b.clearance_body, b.clearance_at, b.clearance_offset) == (a.clearance_body, a.clearance_at, a.clearance_offset)
        assert b.clearance == pytest.approx(a.clearance, rel=1e-12)
