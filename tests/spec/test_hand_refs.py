"""The hand keys of a grasp spec checked without a hand file (graspcli.spec.hand_refs)."""
from __future__ import annotations

import pytest

from graspcli.errors import SpecError
from graspcli.spec import load_spec
from graspcli.spec.hand_refs import IK, PoseModel, finger_fallbacks


def _lines(tmp_path, text: str) -> list[str]:
    p = tmp_path / "s.yaml"
    p.write_text(text)
    with pytest.raises(SpecError) as exc:
        load_spec(p)
    return [q.line() for q in exc.value.problems]


CUBE = "object: {shape: {box: [0.06, 0.06, 0.06]}}\n"


def test_each_hand_key_of_a_spec_without_a_hand_is_one_problem_in_key_order(tmp_path):
    text = CUBE + ("object_pose: {position: [0, 0, 0.1]}\ncontacts:\n"
                   "  - {position: [0.03, 0, 0], normal: [-1, 0, 0], finger: a, joints: [0.1, 0.2]}\n"
                   "  - {position: [-0.03, 0, 0], normal: [1, 0, 0], joints: ik}\n")
    s = tmp_path / "s.yaml"
    assert _lines(tmp_path, text) == [
        f"{s}: contacts[0].finger: names a finger but the spec names no hand (set 'hand:')",
        f"{s}: contacts[0].joints: names a finger but the spec names no hand (set 'hand:')",
        f"{s}: contacts[1].joints: names a finger but the spec names no hand (set 'hand:')",
        f"{s}: object_pose: the object's pose in the palm frame needs a hand (set 'hand:')",
    ]


def test_joint_values_are_checked_by_the_schema_without_a_hand(tmp_path):
    text = CUBE + "contacts:\n  - {position: [0.03, 0, 0], normal: [-1, 0, 0], joints: [0.1, .nan]}\n"
    assert _lines(tmp_path, text) == [
        f"{tmp_path / 's.yaml'}: contacts[0].joints: expected finite joint values [rad or m], got [0.1, nan]"]


def test_the_pose_defaults_to_the_identity_and_no_hand_means_no_fallbacks():
    assert PoseModel() == PoseModel(position=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0))
    assert finger_fallbacks(None, "a") == {} and IK == "ik"


def test_the_hand_module_still_offers_the_grasp_side_names():
    import graspcli.spec.hand as hand
    import graspcli.spec.hand_refs as refs

    assert (hand.PoseModel, hand.JointValues, hand.finger_fallbacks, hand.IK) == (
        refs.PoseModel, refs.JointValues, refs.finger_fallbacks, refs.IK)


def test_the_spec_schema_names_the_two_poses_by_their_public_modules():
    from graspcli.spec.json_schema import spec_schema

    defs = spec_schema()["$defs"]
    assert {"graspcli__spec__hand__PoseModel", "graspcli__spec__cable__PoseModel"} <= set(defs)
    assert not any("hand_refs" in name for name in defs)
