"""Messages located at the key the user wrote, naming the spec at fault, for a reason that applies."""
from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from graspcli.errors import SpecError
from graspcli.spec import load_spec
from graspcli.spec.hand import load_hand

from conftest import ROOT, SPECS


def _lines(err: pytest.ExceptionInfo) -> list[str]:
    return [p.line() for p in err.value.problems]


def _hand_lines(tmp_path: Path, max_torque) -> list[str]:
    shutil.copytree(ROOT / "hands", tmp_path / "hands")
    hand = tmp_path / "hands" / "revolute-gripper.yaml"
    raw = yaml.safe_load(hand.read_text())
    raw["fingers"][0]["max_torque"] = max_torque
    hand.write_text(yaml.safe_dump(raw))
    with pytest.raises(SpecError) as err:
        load_hand(hand)
    return [f"{p.field}: {p.message}" for p in err.value.problems]


# -- a key of several forms (a number or a mapping) ---------------------------------------

def test_a_value_no_form_takes_is_one_line_at_its_key_naming_both_forms(tmp_path):
    assert _hand_lines(tmp_path, -3) == [
        "fingers[0].max_torque: expected a positive number or a mapping of names to positive numbers, got -3"]


def test_a_mapping_with_a_bad_entry_is_located_at_the_entry(tmp_path):
    assert _hand_lines(tmp_path, {"l_finger_joint": -3}) == [
        "fingers[0].max_torque.l_finger_joint: expected a positive number, got -3"]


def test_a_kinematics_speed_limit_is_located_at_its_key(tmp_path):
    spec = tmp_path / "specs" / "kinematics" / "k.yaml"
    for d in ("specs", "hands", "meshes"):
        shutil.copytree(ROOT / d, tmp_path / d)
    raw = yaml.safe_load((SPECS / "kinematics" / "three-finger-sphere-turn.yaml").read_text())
    raw["manipulation"]["joint_speed_limit"] = 0.0
    spec.write_text(yaml.safe_dump(raw))
    with pytest.raises(SpecError) as err:
        load_spec(spec)
    assert [f"{p.field}: {p.message}" for p in err.value.problems] == [
        "manipulation.joint_speed_limit: expected a positive number or a mapping of names to positive numbers, got 0"]


# -- hand: naming a file that is no hand file ---------------------------------------------

def _spec_naming(tmp_path: Path, target: Path) -> Path:
    raw = yaml.safe_load((SPECS / "parallel-jaw-box.yaml").read_text())
    raw["hand"] = str(target)
    raw["name"] = "wrong-hand"
    raw["object"]["mesh"] = str((SPECS / raw["object"]["mesh"]).resolve()) if "mesh" in raw["object"] else None
    if raw["object"]["mesh"] is None:
        del raw["object"]["mesh"]
    p = tmp_path / "wrong-hand.yaml"
    p.write_text(yaml.safe_dump(raw))
    return p


def test_a_spec_named_as_the_hand_blames_the_spec_that_names_it(tmp_path):
    target = SPECS / "mls-soft-box.yaml"
    p = _spec_naming(tmp_path, target)
    with pytest.raises(SpecError) as err:
        load_spec(p)
    assert _lines(err) == [f"{p}: hand: {target} is a spec, not a hand file (a hand file has fingers:)"]


def test_a_urdf_named_as_the_hand_says_to_name_a_hand_file(tmp_path):
    target = ROOT / "hands" / "mimic-jaw.urdf"
    p = _spec_naming(tmp_path, target)
    with pytest.raises(SpecError) as err:
        load_spec(p)
    assert _lines(err) == [f"{p}: hand: {target} is a URDF; name a hand file (which may point at it with urdf:)"]


def test_a_hand_file_given_as_a_spec_says_what_it_is(tmp_path):
    hand = tmp_path / "x.yaml"
    shutil.copy(ROOT / "hands" / "parallel-jaw.yaml", hand)
    with pytest.raises(SpecError) as err:
        load_spec(hand)
    assert _lines(err) == [f"{hand}: this is a hand file (it has fingers:), not a spec; name it from a spec's hand:"]


# -- legged torque limits: null sides, not a null pair ----------------------------------------

LEGGED = """system: legged
name: legs
body: {mass: 10.0, center_of_mass: [0.0, 0.0, 0.3]}
defaults: {model: point, mu: 0.6}
feet:
  - {name: A, position: [0.2, 0.0, 0.0], normal: [0, 0, 1], jacobian: [[1, 0], [0, 1], [0, 0]], torque_limits: LIMITS}
  - {name: B, position: [-0.2, 0.1, 0.0], normal: [0, 0, 1]}
  - {name: C, position: [0.0, -0.2, 0.0], normal: [0, 0, 1]}
task: {gravity: [0, 0, -9.81]}
"""


def test_a_null_torque_limit_pair_says_how_to_write_no_limit(tmp_path):
    p = tmp_path / "legs.yaml"
    p.write_text(LEGGED.replace("LIMITS", "[[-100, 100], null]"))
    with pytest.raises(SpecError) as err:
        load_spec(p)
    assert _lines(err) == [f"{p}: feet[0].torque_limits[1]: expected a [lo, hi] pair, got null; "
                           "write [null, null] for a joint without limits"]
    p.write_text(LEGGED.replace("LIMITS", "[[-100, 100], [null, null]]"))
    limits = load_spec(p).legs[0].torque_limits
    assert limits[1].tolist() == [-np.inf, np.inf]


def test_the_legged_doc_says_what_the_schema_takes():
    doc = (ROOT / "docs" / "systems" / "legged.md").read_text()
    assert "null = no limit" not in doc
    assert "[null, null]" in doc


# -- names ----------------------------------------------------------------------------------

@pytest.mark.parametrize("name", [".", ".."])
def test_a_dot_name_is_refused_for_naming_a_folder(tmp_path, name):
    raw = yaml.safe_load((SPECS / "mls-soft-box.yaml").read_text())
    raw["name"] = name
    p = tmp_path / "s.yaml"
    p.write_text(yaml.safe_dump(raw))
    with pytest.raises(SpecError) as err:
        load_spec(p)
    assert [f"{q.field}: {q.message}" for q in err.value.problems] == [
        f"name: expected a name usable as a file name (not '.' or '..', which name folders), got {name!r}"]


# -- cables: an explicit null max_tension --------------------------------------------------

CABLES = """system: cable
name: six
planar: false
platform: {mass: 2.0, center_of_mass: [0, 0, 0]}
pose: {position: [0.0, 0.0, 1.0], rpy: [0, 0, 0]}
defaults: {min_tension: 5, max_tension: 400}
cables:
  - {name: c1, anchor: [-1, -1, 2], attachment: [-0.1, -0.1, 0.05], max_tension: null}
  - {name: c2, anchor: [1, -1, 2], attachment: [0.1, -0.1, 0.05]}
  - {name: c3, anchor: [1, 1, 2], attachment: [0.1, 0.1, 0.05]}
  - {name: c4, anchor: [-1, 1, 2], attachment: [-0.1, 0.1, 0.05]}
  - {name: c5, anchor: [-1, 0, 0], attachment: [-0.1, 0, -0.05]}
  - {name: c6, anchor: [1, 0, 0], attachment: [0.1, 0, -0.05]}
task: {gravity: [0, 0, -9.81]}
forces: {objective: OBJECTIVE}
"""


def test_an_explicit_null_max_tension_is_no_bound_not_the_default(tmp_path):
    p = tmp_path / "six.yaml"
    p.write_text(CABLES.replace("OBJECTIVE", "min_norm"))
    assert load_spec(p).t_max.tolist() == [np.inf, 400.0, 400.0, 400.0, 400.0, 400.0]


def test_an_explicit_null_max_tension_is_refused_where_a_bound_is_needed(tmp_path):
    p = tmp_path / "six.yaml"
    p.write_text(CABLES.replace("OBJECTIVE", "closed_form"))
    with pytest.raises(SpecError) as err:
        load_spec(p)
    assert _lines(err) == [f"{p}: cables[0].max_tension: required by objective 'closed_form' (it starts from the "
                           "medium tension (min + max)/2)"]
