"""A hand's URDF is checked where it is read: its numbers, its elements and the tree its joints form.

Each bad file is one located line per problem in the hand file (``PATH: urdf: URDF FILE: where: what``),
naming the link or joint and the element at fault; none is a traceback or a Python class name.
"""
from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from graspcli.cli.app import app
from graspcli.errors import SpecError
from graspcli.spec.hand import load_hand

ROOT = Path(__file__).resolve().parents[2]
HANDS = ROOT / "hands"
JAW = (HANDS / "mimic-jaw.urdf").read_text()
runner = CliRunner()

HAND_BOX = '<box size="0.06 0.2 0.06"/>'
J1_ORIGIN = '<origin xyz="0 0 0.0584" rpy="0 0 0"/>'
J1_AXIS = '<axis xyz="0 1 0"/>'
J1_LIMIT = '<limit lower="0" upper="0.04" effort="20" velocity="0.2"/>'
MIMIC = '<mimic joint="finger_joint1" multiplier="1" offset="0"/>'


def jaw(old: str, new: str, count: int = 1) -> str:
    assert old in JAW, old
    return JAW.replace(old, new, count)


def added(xml: str) -> str:
    """The jaw with ``xml`` added before ``</robot>``."""
    return JAW.replace("</robot>", f"  {xml}\n</robot>")


def hand_problems(tmp_path, urdf: str) -> tuple[Path, list]:
    (tmp_path / "mimic-jaw.urdf").write_text(urdf)
    (tmp_path / "h.yaml").write_text((HANDS / "mimic-jaw.yaml").read_text())
    with pytest.raises(SpecError) as exc:
        load_hand(tmp_path / "h.yaml")
    return tmp_path / "mimic-jaw.urdf", exc.value.problems


def only_urdf_line(tmp_path, urdf: str) -> str:
    """The one problem of a hand with this URDF: at ``urdf``, prefixed by the URDF's path; its text after the prefix."""
    upath, problems = hand_problems(tmp_path, urdf)
    assert len(problems) == 1, [p.line() for p in problems]
    (p,) = problems
    assert p.path == str(tmp_path / "h.yaml") and p.field == "urdf", p.line()
    assert p.message.startswith(f"URDF {upath}: "), p.line()
    assert "Error" not in p.message and "Traceback" not in p.message, p.line()
    return p.message[len(f"URDF {upath}: "):]


# -- numbers ------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("urdf, message", [
    (jaw(HAND_BOX, '<box size="nan 0.2 0.06"/>'), "link 'hand' collision[0] box size: expected 3 positive numbers [m], got 'nan 0.2 0.06'"),
    (jaw(HAND_BOX, '<box size="-0.06 0.2 0.06"/>'), "link 'hand' collision[0] box size: expected 3 positive numbers [m], got '-0.06 0.2 0.06'"),
    (jaw(HAND_BOX, '<box size="0 0.2 0.06"/>'), "link 'hand' collision[0] box size: expected 3 positive numbers [m], got '0 0.2 0.06'"),
    (jaw(HAND_BOX, '<box size="0.2 0.06"/>'), "link 'hand' collision[0] box size: expected 3 positive numbers [m], got '0.2 0.06'"),
    (jaw(HAND_BOX, '<box size="abc 0.2 0.06"/>'), "link 'hand' collision[0] box size: expected 3 positive numbers [m], got 'abc 0.2 0.06'"),
    (jaw(HAND_BOX, '<box size="1e13 0.2 0.06"/>'),
     "link 'hand' collision[0] box size: expected 3 positive numbers of magnitude at most 1e+12 [m], got '1e13 0.2 0.06'"),
    (jaw(HAND_BOX, "<box/>"), "link 'hand' collision[0] box has no size"),
    (jaw(J1_ORIGIN, '<origin xyz="nan 0 0.0584" rpy="0 0 0"/>'), "joint 'finger_joint1' origin xyz: expected 3 finite numbers [m], got 'nan 0 0.0584'"),
    (jaw(J1_ORIGIN, '<origin xyz="inf 0 0.0584" rpy="0 0 0"/>'), "joint 'finger_joint1' origin xyz: expected 3 finite numbers [m], got 'inf 0 0.0584'"),
    (jaw(J1_ORIGIN, '<origin xyz="0 0.0584" rpy="0 0 0"/>'), "joint 'finger_joint1' origin xyz: expected 3 finite numbers [m], got '0 0.0584'"),
    (jaw(J1_ORIGIN, '<origin xyz="0 0 0.0584" rpy="0 nan 0"/>'), "joint 'finger_joint1' origin rpy: expected 3 finite numbers [rad], got '0 nan 0'"),
    (jaw('<origin xyz="0 0 0.03"/>', '<origin xyz="0 0 0.03" rpy="0 0 -inf"/>'),
     "link 'hand' collision[0] origin rpy: expected 3 finite numbers [rad], got '0 0 -inf'"),
    (jaw(J1_AXIS, '<axis xyz="0 nan 0"/>'), "joint 'finger_joint1' axis xyz: expected 3 finite numbers, got '0 nan 0'"),
    (jaw(J1_AXIS, '<axis xyz="0 1"/>'), "joint 'finger_joint1' axis xyz: expected 3 finite numbers, got '0 1'"),
    (jaw(J1_AXIS, '<axis xyz="0 0 0"/>'), "joint 'finger_joint1' axis xyz: expected a non-zero 3-vector, got '0 0 0'"),
    (jaw(J1_LIMIT, '<limit lower="nan" upper="0.04" effort="20" velocity="0.2"/>'),
     "joint 'finger_joint1' limit lower: expected a number (or -inf), got 'nan'"),
    (jaw(J1_LIMIT, '<limit lower="0" upper="-inf" effort="20" velocity="0.2"/>'),
     "joint 'finger_joint1' limit upper: expected a number (or inf), got '-inf'"),
    (jaw(J1_LIMIT, '<limit lower="abc" upper="0.04" effort="20" velocity="0.2"/>'),
     "joint 'finger_joint1' limit lower: expected a number (or -inf), got 'abc'"),
    (jaw(J1_LIMIT, '<limit lower="0.04" upper="0" effort="20" velocity="0.2"/>'),
     "joint 'finger_joint1' has lower limit 0.04 above upper limit 0"),
    (jaw(J1_LIMIT, '<limit lower="0" upper="0.04" effort="nan" velocity="0.2"/>'), "joint 'finger_joint1' limit effort: expected a number, got 'nan'"),
    (jaw(J1_LIMIT, '<limit lower="0" upper="0.04" effort="20" velocity="fast"/>'), "joint 'finger_joint1' limit velocity: expected a number, got 'fast'"),
    (jaw(MIMIC, '<mimic joint="finger_joint1" multiplier="nan" offset="0"/>'), "joint 'finger_joint2' mimic multiplier: expected a finite number, got 'nan'"),
    (jaw(MIMIC, '<mimic joint="finger_joint1" multiplier="1" offset="inf"/>'), "joint 'finger_joint2' mimic offset: expected a finite number, got 'inf'"),
    (jaw(HAND_BOX, '<sphere radius="-0.01"/>'), "link 'hand' collision[0] sphere radius: expected a positive number [m], got '-0.01'"),
    (jaw(HAND_BOX, '<sphere radius="0"/>'), "link 'hand' collision[0] sphere radius: expected a positive number [m], got '0'"),
    (jaw(HAND_BOX, "<sphere/>"), "link 'hand' collision[0] sphere has no radius"),
    (jaw(HAND_BOX, '<cylinder radius="0.03" length="nan"/>'), "link 'hand' collision[0] cylinder length: expected a positive number [m], got 'nan'"),
    (jaw(HAND_BOX, '<cylinder radius="0.03"/>'), "link 'hand' collision[0] cylinder has no length"),
    (jaw(HAND_BOX, '<mesh filename="hand.stl" scale="0 1 1"/>'), "link 'hand' collision[0] mesh scale: expected 1 or 3 non-zero finite numbers, got '0 1 1'"),
    (jaw(HAND_BOX, '<mesh filename="hand.stl" scale="nan"/>'), "link 'hand' collision[0] mesh scale: expected 1 or 3 non-zero finite numbers, got 'nan'"),
    (jaw(HAND_BOX, '<mesh filename="hand.stl" scale="1 1"/>'), "link 'hand' collision[0] mesh scale: expected 1 or 3 non-zero finite numbers, got '1 1'"),
    (jaw(HAND_BOX, "<mesh/>"), "link 'hand' collision[0] mesh has no filename"),
    (jaw('<link name="hand">', '<link name="hand"><inertial><mass value="nan"/></inertial>'),
     "link 'hand' inertial mass: expected a non-negative number [kg], got 'nan'"),
    (jaw('<link name="hand">', '<link name="hand"><inertial><mass value="-1"/></inertial>'),
     "link 'hand' inertial mass: expected a non-negative number [kg], got '-1'"),
    (jaw('<link name="hand">', '<link name="hand"><inertial><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="inf"/></inertial>'),
     "link 'hand' inertial inertia izz: expected a finite number [kg·m²], got 'inf'"),
    (jaw('<link name="hand">', '<link name="hand"><inertial><origin xyz="nan 0 0"/></inertial>'),
     "link 'hand' inertial origin xyz: expected 3 finite numbers [m], got 'nan 0 0'"),
    (jaw('<link name="hand">', '<link name="hand"><visual><geometry><box size="nan 1 1"/></geometry></visual>'),
     "link 'hand' visual[0] box size: expected 3 finite numbers [m], got 'nan 1 1'"),
], ids=[
    'box-nan', 'box-negative', 'box-zero', 'box-two-numbers', 'box-text', 'box-huge', 'box-no-size',
    'origin-xyz-nan', 'origin-xyz-inf', 'origin-xyz-two-numbers', 'origin-rpy-nan', 'collision-origin-rpy-inf',
    'axis-nan', 'axis-two-numbers', 'axis-zero', 'limit-lower-nan', 'limit-upper-minus-inf', 'limit-lower-text',
    'limit-lower-above-upper', 'limit-effort-nan', 'limit-velocity-text', 'mimic-multiplier-nan', 'mimic-offset-inf',
    'sphere-negative', 'sphere-zero', 'sphere-no-radius', 'cylinder-length-nan', 'cylinder-no-length',
    'mesh-scale-zero', 'mesh-scale-nan', 'mesh-scale-two-numbers', 'mesh-no-filename', 'mass-nan', 'mass-negative',
    'inertia-inf', 'inertial-origin-nan', 'visual-box-nan',
])
def test_a_bad_number_is_located_at_its_link_or_joint_and_element(tmp_path, urdf, message):
    assert only_urdf_line(tmp_path, urdf) == message


# -- elements -----------------------------------------------------------------------------------------------

@pytest.mark.parametrize("urdf, message", [
    (jaw("<geometry>" + HAND_BOX + "</geometry>", ""), "link 'hand' collision[0] has no <geometry>"),
    (jaw("<geometry>" + HAND_BOX + "</geometry>", "<geometry/>"),
     "link 'hand' collision[0] geometry: expected one of box, cylinder, sphere, mesh; got none"),
    (jaw(HAND_BOX, '<capsule radius="0.01" length="0.1"/>'),
     "link 'hand' collision[0] geometry: expected one of box, cylinder, sphere, mesh; got <capsule>"),
    (jaw(HAND_BOX, HAND_BOX + '<sphere radius="0.01"/>'),
     "link 'hand' collision[0] geometry: expected one shape, got box and sphere"),
    (jaw('<parent link="hand"/>', ""), "joint 'finger_joint1' has no parent link (<parent link=\"...\"/>)"),
    (jaw('<child link="leftfinger"/>', "<child/>"), "joint 'finger_joint1' has no child link (<child link=\"...\"/>)"),
    (jaw('<joint name="finger_joint2" type="prismatic">', '<joint type="prismatic">'), "joint number 2 has no name"),
    (jaw('<link name="rightfinger">', "<link>"), "link number 3 has no name"),
    (jaw('<link name="rightfinger">', '<link name="leftfinger">'), "two links are named 'leftfinger'; link names must be unique"),
    (jaw('name="finger_joint2"', 'name="finger_joint1"'), "two joints are named 'finger_joint1'; joint names must be unique"),
    (jaw('type="prismatic"', 'type="ball"'),
     "joint 'finger_joint1' type: expected one of revolute, continuous, prismatic, fixed, floating, planar; got 'ball'"),
    (jaw('type="prismatic"', ""),
     "joint 'finger_joint1' has no type (one of revolute, continuous, prismatic, fixed, floating, planar)"),
    (jaw(MIMIC, '<mimic multiplier="1" offset="0"/>'), "joint 'finger_joint2' mimic has no joint (<mimic joint=\"...\"/>)"),
    (jaw('<robot name="mimic-jaw">', "<robot>"), "the <robot> has no name"),
    ('<?xml version="1.0"?>\n<robot name="empty"/>\n', "the <robot> has no <link>"),
], ids=[
    'no-geometry', 'empty-geometry', 'unknown-shape', 'two-shapes', 'joint-no-parent', 'joint-no-child',
    'joint-no-name', 'link-no-name', 'duplicate-link', 'duplicate-joint', 'unknown-joint-type', 'no-joint-type',
    'mimic-no-joint', 'robot-no-name', 'robot-no-link',
])
def test_a_missing_or_unknown_element_is_located(tmp_path, urdf, message):
    assert only_urdf_line(tmp_path, urdf) == message


def test_a_mesh_with_non_finite_vertices_is_a_located_problem(tmp_path):
    (tmp_path / "hand.obj").write_text("v nan 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\n")
    upath, problems = hand_problems(tmp_path, jaw(HAND_BOX, '<mesh filename="hand.obj"/>'))
    assert [p.line() for p in problems] == [
        f"{tmp_path / 'h.yaml'}: palm.bodies: link 'hand' collision[0] in {upath}: mesh {str(tmp_path / 'hand.obj')!r} "
        "has non-finite vertices; give the bodies in the hand file instead"]


def test_an_infinite_effort_of_an_actuated_joint_asks_for_max_torque(tmp_path):
    urdf = jaw(J1_LIMIT, '<limit lower="0" upper="0.04" effort="inf" velocity="0.2"/>')
    upath, problems = hand_problems(tmp_path, urdf)
    assert [p.line() for p in problems] == [
        f"{tmp_path / 'h.yaml'}: fingers[0].max_torque: joint 'finger_joint1' has an infinite effort limit in {upath}; give max_torque for it"]
    hand = yaml.safe_load((HANDS / "mimic-jaw.yaml").read_text())
    hand["fingers"][0]["max_torque"] = 20
    (tmp_path / "h.yaml").write_text(yaml.safe_dump(hand))
    loaded, _ = load_hand(tmp_path / "h.yaml")  # the hand file's max_torque stands in for it, as for a missing effort
    assert loaded.finger("left").chain.max_torques.tolist() == [20.0]


# -- the joints' tree ---------------------------------------------------------------------------------------

def test_a_kinematic_loop_is_refused(tmp_path):
    line = only_urdf_line(tmp_path, added('<joint name="cyc" type="fixed"><parent link="leftfinger"/><child link="hand"/></joint>'))
    assert line == "the joints 'finger_joint1' -> 'cyc' -> 'finger_joint1' form a loop; a URDF's joints must form a tree"


def test_a_joint_that_is_its_own_parent_is_a_loop(tmp_path):
    line = only_urdf_line(tmp_path, added('<link name="aux"/><joint name="self" type="fixed"><parent link="aux"/><child link="aux"/></joint>'))
    assert line == "the joints 'self' -> 'self' form a loop; a URDF's joints must form a tree"


def test_a_link_with_two_parent_joints_is_refused(tmp_path):
    line = only_urdf_line(tmp_path, added('<joint name="cyc" type="fixed"><parent link="rightfinger"/><child link="leftfinger"/></joint>'))
    assert line == "link 'leftfinger' is the child of two joints, 'finger_joint1' and 'cyc'; a URDF's joints must form a tree"


def test_a_link_with_three_parent_joints_names_them_all(tmp_path):
    line = only_urdf_line(tmp_path, added('<link name="aux"/>'
                                          '<joint name="c1" type="fixed"><parent link="rightfinger"/><child link="leftfinger"/></joint>'
                                          '<joint name="c2" type="fixed"><parent link="aux"/><child link="leftfinger"/></joint>'))
    assert line == ("link 'leftfinger' is the child of 3 joints, 'finger_joint1', 'c1' and 'c2'; "
                    "a URDF's joints must form a tree")


def test_a_second_root_link_is_refused(tmp_path):
    line = only_urdf_line(tmp_path, added('<link name="stray"/>'))
    assert line == ("links 'hand' and 'stray' are the child of no joint; a URDF's joints must form a tree "
                    "with one root link")


def test_the_repro_specs_are_each_one_clear_line(tmp_path):
    """`graspcli validate` on hands whose URDF has a NaN box, a negative box, a NaN origin, a loop or two parents."""
    for name, urdf in {
        "nan_box": jaw(HAND_BOX, '<box size="nan 0.2 0.06"/>'),
        "neg_box": jaw(HAND_BOX, '<box size="-0.06 0.2 0.06"/>'),
        "nan_origin": jaw(J1_ORIGIN, '<origin xyz="nan 0 0.0584" rpy="0 0 0"/>'),
        "cycle": added('<joint name="cyc" type="fixed"><parent link="leftfinger"/><child link="hand"/></joint>'),
        "two_parents": added('<joint name="cyc" type="fixed"><parent link="rightfinger"/><child link="leftfinger"/></joint>'),
    }.items():
        (tmp_path / f"{name}.urdf").write_text(urdf)
        hand = yaml.safe_load((HANDS / "mimic-jaw.yaml").read_text()) | {"name": f"h_{name}", "urdf": f"{name}.urdf"}
        (tmp_path / f"h_{name}.yaml").write_text(yaml.safe_dump(hand))
        spec = {"name": name, "object": {"shape": {"box": [0.05, 0.04, 0.05]}, "mass": 0.3}, "hand": f"h_{name}.yaml",
                "object_pose": {"position": [0, 0, 0.1034]},
                "contacts": [{"position": [0, -0.02, 0], "normal": [0, 1, 0], "finger": "right"},
                             {"position": [0, 0.02, 0], "normal": [0, -1, 0], "finger": "left"}],
                "task": {"gravity": [0, 0, -9.81]}, "forces": {"objective": "min_normal_sum"}}
        (tmp_path / f"s_{name}.yaml").write_text(yaml.safe_dump(spec))
    specs = [str(tmp_path / f"s_{n}.yaml") for n in ("nan_box", "neg_box", "nan_origin", "cycle", "two_parents")]
    r = runner.invoke(app, ["validate", *specs])
    assert r.exit_code == 2, r.output
    assert "Error" not in r.output and "Traceback" not in r.output and "mimic" not in r.output, r.output
    lines = [ln for ln in r.output.splitlines() if ln.strip()]
    expected = {
        "nan_box": "link 'hand' collision[0] box size: expected 3 positive numbers [m], got 'nan 0.2 0.06'",
        "neg_box": "link 'hand' collision[0] box size: expected 3 positive numbers [m], got '-0.06 0.2 0.06'",
        "nan_origin": "joint 'finger_joint1' origin xyz: expected 3 finite numbers [m], got 'nan 0 0.0584'",
        "cycle": "the joints 'finger_joint1' -> 'cyc' -> 'finger_joint1' form a loop; a URDF's joints must form a tree",
        "two_parents": "link 'leftfinger' is the child of two joints, 'finger_joint1' and 'cyc'; a URDF's joints must form a tree",
    }
    for name, message in expected.items():
        want = (f"{tmp_path / f'h_{name}.yaml'}: urdf: URDF {tmp_path / f'{name}.urdf'}: {message}"
                f" (the hand file of {tmp_path / f's_{name}.yaml'})")
        assert want in lines, (want, lines)
    assert lines[-1] == "graspcli validate: 5 specs: 0 ok, 5 invalid, 0 failed"


# -- what stays valid ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("urdf", [
    jaw(HAND_BOX, '<box size="0.06,0.2,0.06"/>'),  # a comma as the separator, as yourdfpy reads it
    jaw(J1_LIMIT, '<limit lower="0" upper="inf" effort="20" velocity="0.2"/>'),
    jaw(J1_LIMIT, '<limit lower="0" upper="0" effort="20" velocity="0.2"/>', 2),  # a locked jaw
    jaw('<link name="hand">', '<link name="hand"><inertial><mass value="0.5"/>'
        '<inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial>'
        '<visual><geometry><box size="0.06 0.2 0.06"/></geometry></visual>'),
], ids=["comma-separated", "unbounded-upper", "locked", "inertial-and-visual"])
def test_good_urdfs_still_load(tmp_path, urdf):
    (tmp_path / "mimic-jaw.urdf").write_text(urdf)
    (tmp_path / "h.yaml").write_text((HANDS / "mimic-jaw.yaml").read_text())
    hand, _ = load_hand(tmp_path / "h.yaml")
    assert hand.finger_names == ("left", "right")


def test_a_mirrored_mesh_scale_stays_accepted(tmp_path):
    (tmp_path / "hand.obj").write_text("v 0 0 0\nv 0.06 0 0\nv 0 0.2 0\nv 0 0 0.06\nf 1 2 3\nf 1 3 4\nf 1 2 4\nf 2 3 4\n")
    (tmp_path / "mimic-jaw.urdf").write_text(jaw(HAND_BOX, '<mesh filename="hand.obj" scale="-1 1 1"/>'))
    (tmp_path / "h.yaml").write_text((HANDS / "mimic-jaw.yaml").read_text())
    hand, files = load_hand(tmp_path / "h.yaml")
    (body,) = hand.bodies
    assert body.shape == "mesh" and body.vertices[:, 0].min() == pytest.approx(-0.06)
    assert files == [str(tmp_path / "mimic-jaw.urdf"), str(tmp_path / "hand.obj")]


@pytest.mark.parametrize("name", ["mimic-jaw", "revolute-gripper", "anthropomorphic"])
def test_the_shipped_urdf_hands_load(name):
    hand, files = load_hand(HANDS / f"{name}.yaml")
    assert files[0] == str(HANDS / f"{name}.urdf")
