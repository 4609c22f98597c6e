"""Coupled (URDF mimic) joints: kinematics, folded Jacobians against finite differences, limits
through the map, and a hardware profile that commands the actuated joints only."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from graspcli.cli.app import app
from graspcli.errors import SpecError
from graspcli.hands.chain import Chain, Joint, JointType
from graspcli.hands.gripper import gripper
from graspcli.hands.model import Coupling, Finger, Hand
from graspcli.geometry.se3 import pose, prismatic_twist
from graspcli.spec.hand import load_hand

ROOT = Path(__file__).resolve().parents[2]
HANDS = ROOT / "hands"
runner = CliRunner()


@pytest.fixture(scope="module", params=["mimic-jaw", "revolute-gripper"])
def coupled(request):
    return load_hand(HANDS / f"{request.param}.yaml")[0]


def test_urdf_mimic_joints_become_couplings():
    """The Panda-style jaw is read (it used to be refused) with finger_joint2 = 1·finger_joint1 + 0."""
    jaw, _ = load_hand(HANDS / "mimic-jaw.yaml")
    assert jaw.joint_names == ("finger_joint1", "finger_joint2")
    assert jaw.actuated_names == ("finger_joint1",) and jaw.dof == 1
    assert jaw.couplings == (Coupling("finger_joint2", "finger_joint1", 1.0, 0.0),)
    pr2, _ = load_hand(HANDS / "revolute-gripper.yaml")
    assert pr2.actuated_names == ("l_finger_joint",)
    assert {c.joint: c.master for c in pr2.couplings} == {"l_finger_tip_joint": "l_finger_joint", "r_finger_joint": "l_finger_joint",
                                                         "r_finger_tip_joint": "l_finger_joint"}


def _coupled_tips(hand, q):
    th = hand.joint_values(q)
    return np.concatenate([f.chain.forward(th[f.name])[:3, 3] for f in hand.fingers])


def _coupled_twists(hand, q, h):
    """(6 per finger, n_a) spatial twists (ġ g⁻¹)^∨ of every fingertip per actuated rate, by central differences."""
    cols = []
    for a in range(hand.dof):
        d = np.zeros(hand.dof)
        d[a] = h
        tp, tm, t0 = hand.joint_values(q + d), hand.joint_values(q - d), hand.joint_values(q)
        col = []
        for f in hand.fingers:
            g = f.chain.forward(t0[f.name])
            xi = (f.chain.forward(tp[f.name]) - f.chain.forward(tm[f.name])) / (2 * h) @ np.linalg.inv(g)
            col.append([xi[0, 3], xi[1, 3], xi[2, 3], xi[2, 1], xi[0, 2], xi[1, 0]])
        cols.append(np.concatenate(col))
    return np.array(cols).T


def test_folded_jacobians_match_finite_differences_of_the_coupled_kinematics(coupled):
    """J_f E_f (the coupled columns folded into the master's) against differences of p_f(E_f q + o_f), 20 seeded configurations."""
    hand = coupled
    lim = hand.actuated_limits()
    rng = np.random.default_rng(0)
    h = 1e-6
    for _ in range(20):
        q = rng.uniform(lim[:, 0] + 2 * h, lim[:, 1] - 2 * h)
        th = hand.joint_values(q)
        J_tip = np.vstack([f.chain.tip_jacobian(th[f.name]) @ hand.coupling_map(f)[0] for f in hand.fingers])
        J_sp = np.vstack([f.chain.spatial_jacobian(th[f.name]) @ hand.coupling_map(f)[0] for f in hand.fingers])
        fd_tip = np.column_stack([(_coupled_tips(hand, q + h * e) - _coupled_tips(hand, q - h * e)) / (2 * h) for e in np.eye(hand.dof)])
        assert np.allclose(J_tip, fd_tip, atol=1e-6), np.abs(J_tip - fd_tip).max()
        assert np.allclose(J_sp, _coupled_twists(hand, q, h), atol=1e-6)


def _two_jaws(slave_limits, multiplier=1.0, offset=0.0, master_limits=(0.0, 0.04)):
    fingers = []
    for name, sign, lim in (("a", 1.0, master_limits), ("b", -1.0, slave_limits)):
        j = Joint(f"j{name}", JointType.PRISMATIC, prismatic_twist([0, sign, 0]), *lim, 20.0)
        fingers.append(Finger(name, Chain((j,), pose(None, [0, sign * 0.01, 0.1])), 0.005, 10.0))
    return Hand("jaws", tuple(fingers), couplings=(Coupling("jb", "ja", multiplier, offset),))


@pytest.mark.parametrize("slave, mult, off, expected", [
    ((0.0, 0.03), 1.0, 0.0, (0.0, 0.03)),          # the slave's narrower range bounds the master
    ((-0.05, 0.01), -2.0, 0.01, (0.0, 0.03)),      # through a negative multiplier and an offset: q ∈ [(0.01-0.01)/-2, (-0.05-0.01)/-2]
    ((-1.0, 1.0), 0.5, 0.0, (0.0, 0.04)),          # a wider slave leaves the master's own limits
])
def test_limits_through_the_map(slave, mult, off, expected):
    hand = _two_jaws(slave, mult, off)
    assert np.allclose(hand.actuated_limits(), [expected])
    g = gripper(hand)  # the widest opening stays within both joints' limits
    qa, qb = g.open_joints[0][0], g.open_joints[1][0]
    assert expected[0] <= qa <= expected[1] and slave[0] - 1e-12 <= qb <= slave[1] + 1e-12
    assert np.isclose(qb, mult * qa + off)


def test_coupled_limits_that_leave_no_value_are_one_line_in_the_hand_file(tmp_path):
    text = (HANDS / "mimic-jaw.urdf").read_text()
    # finger_joint2 = finger_joint1 + 0.05 with both in [0, 0.04]: no value of finger_joint1 keeps both within limits
    text = text.replace('<mimic joint="finger_joint1" multiplier="1" offset="0"/>', '<mimic joint="finger_joint1" multiplier="1" offset="0.05"/>')
    (tmp_path / "mimic-jaw.urdf").write_text(text)
    (tmp_path / "h.yaml").write_text((HANDS / "mimic-jaw.yaml").read_text())
    with pytest.raises(SpecError) as exc:
        load_hand(tmp_path / "h.yaml")
    (p,) = exc.value.problems
    assert p.field == "fingers" and "finger_joint1" in p.message and "coupled joints" in p.message


def test_mimic_chains_resolve_to_the_actuated_joint(tmp_path):
    text = (HANDS / "revolute-gripper.urdf").read_text()
    # r_finger_tip_joint mimics r_finger_joint (itself mimicking l_finger_joint) with multiplier -1, offset 0.1
    head, _, tail = text.partition('<joint name="r_finger_tip_joint"')
    tail = tail.replace('<mimic joint="l_finger_joint" multiplier="1" offset="0"/>', '<mimic joint="r_finger_joint" multiplier="-1" offset="0.6"/>', 1)
    text = head + '<joint name="r_finger_tip_joint"' + tail
    text = text.replace('<limit lower="0" upper="0.548" effort="1000" velocity="0.5"/>\n    <mimic joint="r_finger_joint"',
                        '<limit lower="0" upper="0.7" effort="1000" velocity="0.5"/>\n    <mimic joint="r_finger_joint"')
    (tmp_path / "revolute-gripper.urdf").write_text(text)
    (tmp_path / "h.yaml").write_text((HANDS / "revolute-gripper.yaml").read_text())
    hand, _ = load_hand(tmp_path / "h.yaml")
    assert hand.coupling("r_finger_tip_joint") == Coupling("r_finger_tip_joint", "l_finger_joint", -1.0, 0.6)
    assert np.allclose(hand.joint_values([0.3])["right"], [0.3, 0.3])


def test_a_mimic_of_a_joint_on_no_finger_is_refused(tmp_path):
    text = (HANDS / "mimic-jaw.urdf").read_text().replace('<mimic joint="finger_joint1"', '<mimic joint="elsewhere"')
    text = text.replace("</robot>", '  <link name="aux"/>\n  <joint name="elsewhere" type="prismatic"><parent link="hand"/><child link="aux"/>'
                        '<axis xyz="1 0 0"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>\n</robot>')
    (tmp_path / "mimic-jaw.urdf").write_text(text)
    (tmp_path / "h.yaml").write_text((HANDS / "mimic-jaw.yaml").read_text())
    with pytest.raises(SpecError) as exc:
        load_hand(tmp_path / "h.yaml")
    (p,) = exc.value.problems
    assert p.field == "fingers[1].tip_link" and "mimics 'elsewhere', which is on no finger of the hand" in p.message


def test_profile_commands_the_actuated_joint_with_both_jaws_torques_folded(tmp_path):
    """A box squeezed by the mimic jaw: the profile has one set-point, finger_joint1, τ = τ_left + 1·τ_right."""
    spec = {
        "name": "jaw-box", "object": {"shape": {"box": [0.04, 0.05, 0.04]}, "mass": 0.2},
        "hand": str(HANDS / "mimic-jaw.yaml"),
        "object_pose": {"position": [0, 0, 0.1034]},
        "contacts": [{"position": [0, 0.025, 0], "normal": [0, -1, 0], "finger": "left"},
                     {"position": [0, -0.025, 0], "normal": [0, 1, 0], "finger": "right"}],
        "task": {"gravity": [0, 0, -9.81]}, "forces": {"objective": "min_normal_sum"},
    }
    path = tmp_path / "jaw-box.yaml"
    path.write_text(yaml.safe_dump(spec))
    r = runner.invoke(app, ["analyze", str(path), "-o", str(tmp_path / "out"), "-q"])
    assert r.exit_code == 0, r.output
    prof = yaml.safe_load((tmp_path / "out" / "jaw-box.profile.yaml").read_text())
    rep = json.loads((tmp_path / "out" / "jaw-box.report.json").read_text())
    assert prof["joint_order"] == ["finger_joint1"]
    assert prof["coupled_joints"] == [{"joint": "finger_joint2", "mimics": "finger_joint1", "multiplier": 1.0, "offset": 0.0}]
    (g,) = prof["grasps"]
    assert g["feasible"] and len(g["joint_positions"]) == len(g["joint_torques"]) == 1
    assert np.isclose(g["joint_positions"][0], 0.025, atol=1e-9)  # each jaw 25 mm out
    left, right = g["fingers"]
    assert left["joints"] == ["finger_joint1"] and right["joints"] == []  # the right jaw has no actuator of its own
    assert right["coupled"] == [{"joint": "finger_joint2", "mimics": "finger_joint1", "position": pytest.approx(0.025, abs=1e-9)}]
    # independent: a prismatic jaw's torque is the force it applies along its axis (left +y, right -y)
    fl, fr = (np.array(f["force"]["object_frame"]) for f in (left, right))
    assert np.isclose(g["joint_torques"][0], fl[1] - fr[1], rtol=1e-9)
    assert np.isclose(left["margins"]["torque"][0], 20.0 - abs(g["joint_torques"][0]))
    # Table 5.4 over the one actuated joint: J_h has one column
    jh = rep["grasps"][0]["grasp_properties"]["hand_jacobian"]
    assert jh["joints"] == ["finger_joint1"] and jh["shape"][1] == 1


def test_given_joints_off_the_coupling_are_one_line(tmp_path):
    spec = {
        "name": "jaw-off", "object": {"shape": {"box": [0.04, 0.05, 0.04]}},
        "hand": str(HANDS / "mimic-jaw.yaml"), "object_pose": {"position": [0, 0, 0.1034]},
        "contacts": [{"position": [0, 0.025, 0], "normal": [0, -1, 0], "finger": "left", "joints": [0.025]},
                     {"position": [0, -0.025, 0], "normal": [0, 1, 0], "finger": "right", "joints": [0.03]}],
    }
    path = tmp_path / "jaw-off.yaml"
    path.write_text(yaml.safe_dump(spec))
    r = runner.invoke(app, ["validate", str(path), "-q"])
    assert r.exit_code == 2
    lines = [ln for ln in r.output.splitlines() if ln.strip()]
    assert lines == [f"{path}: contacts[1].joints: joint 'finger_joint2' mimics 'finger_joint1' "
                     "(finger_joint2 = 1·finger_joint1 + 0): expected 0.025, got 0.03"]
    spec["contacts"][1]["joints"] = "ik"  # the right jaw then follows the given left one
    path.write_text(yaml.safe_dump(spec))
    assert runner.invoke(app, ["analyze", str(path), "-o", str(tmp_path / "out"), "-q"]).exit_code == 0
    rep = json.loads((tmp_path / "out" / "jaw-off.report.json").read_text())
    right = rep["grasps"][0]["hand"]["fingers"][1]
    assert right["reached"] and np.isclose(right["joint_positions"][0], 0.025)


@pytest.mark.parametrize("old, new, words", [
    ('<mimic joint="finger_joint1" multiplier="1" offset="0"/>', '<mimic joint="finger_joint1" multiplier="0" offset="0.1"/>',
     "joint 'finger_joint2' is held at 0.1 by its mimic multiplier 0, outside its limits [0, 0.04]"),
    ('<mimic joint="finger_joint1" multiplier="1" offset="0"/>', '<mimic joint="finger_joint2" multiplier="1" offset="0"/>',
     "joint 'finger_joint2': its mimic joints form a loop through 'finger_joint2'"),
])
def test_bad_mimic_joints_are_one_line(tmp_path, old, new, words):
    (tmp_path / "mimic-jaw.urdf").write_text((HANDS / "mimic-jaw.urdf").read_text().replace(old, new))
    (tmp_path / "h.yaml").write_text((HANDS / "mimic-jaw.yaml").read_text())
    with pytest.raises(SpecError) as exc:
        load_hand(tmp_path / "h.yaml")
    (p,) = exc.value.problems
    assert p.field == "fingers[1].tip_link" and words in p.message, p.message


def test_kinematics_refuses_a_hand_with_mimic_joints(tmp_path):
    """`graspcli kinematics` moves every joint freely, so a coupled hand is an input error there, not a silent decoupling."""
    doc = yaml.safe_load((ROOT / "specs" / "kinematics" / "three-finger-sphere-turn.yaml").read_text())
    doc["hand"] = str(HANDS / "mimic-jaw.yaml")
    path = tmp_path / "k.yaml"
    path.write_text(yaml.safe_dump(doc))
    r = runner.invoke(app, ["validate", str(path), "-q"])
    lines = [ln for ln in r.output.splitlines() if ln.strip()]
    assert r.exit_code == 2 and lines == [f"{path}: hand: hand 'mimic-jaw' has coupled (mimic) joints (finger_joint2); "
                                          "`graspcli kinematics` takes hands without them"], lines


def test_hand_file_joints_may_mimic(tmp_path):
    """A product-of-exponentials hand file couples its joints with `mimic:` as a URDF does."""
    doc = yaml.safe_load((HANDS / "parallel-jaw.yaml").read_text())
    doc["fingers"][1]["joints"][0]["mimic"] = {"joint": "left_jaw", "multiplier": 1.0}
    (tmp_path / "h.yaml").write_text(yaml.safe_dump(doc))
    hand, _ = load_hand(tmp_path / "h.yaml")
    assert hand.actuated_names == ("left_jaw",) and hand.couplings == (Coupling("right_jaw", "left_jaw", 1.0, 0.0),)
    doc["fingers"][1]["joints"][0]["mimic"] = {"joint": "nowhere"}
    (tmp_path / "h.yaml").write_text(yaml.safe_dump(doc))
    with pytest.raises(SpecError) as exc:
        load_hand(tmp_path / "h.yaml")
    (p,) = exc.value.problems
    assert p.field == "fingers[1].joints[0].mimic.joint" and "mimics 'nowhere', which is on no finger of the hand" in p.message


def test_an_opening_off_the_coupling_is_one_line_in_the_hand_file(tmp_path):
    doc = yaml.safe_load((HANDS / "mimic-jaw.yaml").read_text())
    doc["urdf"] = str(HANDS / "mimic-jaw.urdf")
    doc["fingers"][0]["open"] = [0.02]
    doc["fingers"][1]["open"] = [0.03]
    (tmp_path / "h.yaml").write_text(yaml.safe_dump(doc))
    spec = {"object": {"shape": {"box": [0.05, 0.04, 0.05]}}, "hand": "h.yaml", "sampling": {"candidates": 5, "keep": 1}}
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(spec))
    r = runner.invoke(app, ["validate", str(tmp_path / "s.yaml"), "-q"])
    lines = [ln for ln in r.output.splitlines() if ln.strip()]
    assert r.exit_code == 2 and lines == [f"{tmp_path / 'h.yaml'}: fingers[1].open: joint 'finger_joint2' mimics 'finger_joint1' "
                                          "(finger_joint2 = 1·finger_joint1 + 0): expected 0.02, got 0.03"], lines
    doc["fingers"][1].pop("open")  # one jaw's opening sets the other's through the coupling
    (tmp_path / "h.yaml").write_text(yaml.safe_dump(doc))
    assert [q.tolist() for q in gripper(load_hand(tmp_path / "h.yaml")[0]).open_joints] == [[0.02], [0.02]]
