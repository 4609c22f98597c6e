#!/usr/bin/env python3
"""Write hands/mimic-jaw.urdf and hands/revolute-gripper.urdf: two real-style grippers.

Both are ours (no third-party model), laid out like the grippers robotics
datasets ship, with URDF ``<mimic>`` joints and ``<collision>`` boxes:

* ``mimic-jaw.urdf`` — a Franka-Panda-style parallel gripper: a hand link
  and two fingers on prismatic joints along ±y, closed at the lower limit 0
  and open at the upper limit 0.04 m; ``finger_joint2`` mimics
  ``finger_joint1`` with multiplier 1, so one motor drives both jaws.
* ``revolute-gripper.urdf`` — a PR2-style gripper: two fingers, each a
  proximal link on a revolute joint about x and a distal (tip) link on a
  second revolute joint that keeps the pad parallel; all three other joints
  mimic ``l_finger_joint`` (multiplier 1, the right side's axes mirrored),
  closed at 0 and open at 0.548 rad.

The palm frame is the hand link's: z is the approach (the fingers point
along +z), y the closing axis. A pad's collision box has its inner face on
the plane of its fingertip sphere's centre (the hand files put the sphere
there with ``tip_offset``), so the sphere stands half proud of the box.
Run it again to regenerate the files; its output is deterministic.

Usage: python scripts/make_gripper_urdfs.py [OUT_DIR]
"""
from __future__ import annotations

import sys
from pathlib import Path

PAD_RADIUS = 0.008  # fingertip sphere radius of both hand files [m]


def _v(x) -> str:
    return " ".join(f"{float(c):.6g}" for c in x)


def _link(name: str, boxes=()) -> str:
    if not boxes:
        return f'  <link name="{name}"/>\n'
    cols = "".join(
        f'    <collision name="{name}_{k}"><origin xyz="{_v(c)}"/><geometry><box size="{_v(s)}"/></geometry></collision>\n'
        for k, (c, s) in enumerate(boxes))
    return f'  <link name="{name}">\n{cols}  </link>\n'


def _joint(name: str, kind: str, parent: str, child: str, xyz, axis=None, limit=None, mimic=None) -> str:
    out = f'  <joint name="{name}" type="{kind}">\n    <parent link="{parent}"/>\n    <child link="{child}"/>\n'
    out += f'    <origin xyz="{_v(xyz)}" rpy="0 0 0"/>\n'
    if axis is not None:
        out += f'    <axis xyz="{_v(axis)}"/>\n'
    if limit is not None:
        lo, hi, effort, vel = limit
        out += f'    <limit lower="{lo:.6g}" upper="{hi:.6g}" effort="{effort:.6g}" velocity="{vel:.6g}"/>\n'
    if mimic is not None:
        joint, mult, off = mimic
        out += f'    <mimic joint="{joint}" multiplier="{mult:.6g}" offset="{off:.6g}"/>\n'
    return out + "  </joint>\n"


def mimic_jaw() -> str:
    r = PAD_RADIUS
    finger = 0.054  # finger length along z [m]
    plate = 0.012  # finger thickness along y [m]
    s = '<?xml version="1.0"?>\n<!-- written by scripts/make_gripper_urdfs.py -->\n<robot name="mimic-jaw">\n'
    s += _link("hand", [((0, 0, 0.03), (0.06, 0.2, 0.06))])
    s += _link("leftfinger", [((0, r + plate / 2, finger / 2), (0.02, plate, finger))])
    s += _link("rightfinger", [((0, -r - plate / 2, finger / 2), (0.02, plate, finger))])
    s += _joint("finger_joint1", "prismatic", "hand", "leftfinger", (0, 0, 0.0584), (0, 1, 0), (0.0, 0.04, 20, 0.2))
    s += _joint("finger_joint2", "prismatic", "hand", "rightfinger", (0, 0, 0.0584), (0, -1, 0), (0.0, 0.04, 20, 0.2),
                mimic=("finger_joint1", 1.0, 0.0))
    return s + "</robot>\n"


def revolute_gripper() -> str:
    proximal, distal = 0.06, 0.035  # link lengths along z [m]
    s = '<?xml version="1.0"?>\n<!-- written by scripts/make_gripper_urdfs.py -->\n<robot name="revolute-gripper">\n'
    s += _link("palm", [((0, 0, 0.035), (0.04, 0.07, 0.07))])
    for side, sign in (("l", 1.0), ("r", -1.0)):
        s += _link(f"{side}_finger_link", [((0, 0, proximal / 2), (0.016, 0.01, proximal))])
        # the pad: inner face on the sphere centre's plane (tip frame y = -sign 0.012)
        s += _link(f"{side}_finger_tip_link", [((0, sign * -0.007, distal / 2), (0.016, 0.01, distal))])
        mimic = None if side == "l" else ("l_finger_joint", 1.0, 0.0)
        s += _joint(f"{side}_finger_joint", "revolute", "palm", f"{side}_finger_link", (0, sign * 0.02, 0.07),
                    (-sign, 0, 0), (0.0, 0.548, 1000, 0.5), mimic)
        s += _joint(f"{side}_finger_tip_joint", "revolute", f"{side}_finger_link", f"{side}_finger_tip_link",
                    (0, 0, proximal), (sign, 0, 0), (0.0, 0.548, 1000, 0.5), ("l_finger_joint", 1.0, 0.0))
    return s + "</robot>\n"


def main(argv: list[str]) -> None:
    out = Path(argv[1]) if len(argv) > 1 else Path(__file__).resolve().parent.parent / "hands"
    (out / "mimic-jaw.urdf").write_text(mimic_jaw())
    (out / "revolute-gripper.urdf").write_text(revolute_gripper())


if __name__ == "__main__":
    main(sys.argv)
