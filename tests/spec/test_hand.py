"""Bad hand files and bad hand grasps: one clear line each, exit status 2, nothing written."""
from __future__ import annotations

import pytest
import yaml
from typer.testing import CliRunner

from graspcli.cli.app import app

from hand_helpers import HANDS, SPECS

runner = CliRunner()

POE_HAND = {
    "name": "two-link",
    "fingers": [{
        "name": "F",
        "joints": [
            {"name": "a", "type": "revolute", "axis": [0, 0, 1], "point": [0, 0, 0], "limits": [-2, 2], "max_torque": 1.0},
            {"name": "b", "type": "revolute", "axis": [0, 0, 1], "point": [0.05, 0, 0], "limits": [-2, 2], "max_torque": 1.0},
        ],
        "tip": {"position": [0.1, 0, 0]},
        "radius": 0.0, "max_force": 10,
    }],
}

URDF = """<?xml version="1.0"?>
<robot name="r">
  <link name="palm"/><link name="l1"/><link name="tip"/>
  <joint name="j1" type="revolute"><parent link="palm"/><child link="l1"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="2" velocity="1"/></joint>
  <joint name="t" type="fixed"><parent link="l1"/><child link="tip"/><origin xyz="0.1 0 0"/></joint>
</robot>
"""


def spec_for(tmp_path, hand: dict | None = None, urdf: str | None = None, contacts=None, **top):
    if urdf is not None:
        (tmp_path / "h.urdf").write_text(urdf)
    (tmp_path / "h.yaml").write_text(yaml.safe_dump(hand if hand is not None else POE_HAND))
    spec = {
        "object": {"shape": {"sphere": 0.02}},
        "hand": "h.yaml",
        "contacts": contacts if contacts is not None else [{"position": [0.02, 0, 0], "normal": [-1, 0, 0], "finger": "F"}],
        **top,
    }
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(spec))
    return tmp_path / "s.yaml"


def error_lines(tmp_path, spec):
    out = tmp_path / "out"
    r = runner.invoke(app, ["analyze", str(spec), "-o", str(out), "-q"])
    assert r.exit_code == 2, r.output
    assert not (out / "s.report.json").exists() and not (out / "s.profile.yaml").exists()
    lines = [ln for ln in r.output.splitlines() if ln.strip()]
    assert all("Traceback" not in ln for ln in lines)
    return lines


def edited(path: list, value):
    hand = yaml.safe_load(yaml.safe_dump(POE_HAND))
    node = hand
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value
    return hand


@pytest.mark.parametrize("hand, field, words", [
    (edited(["fingers", 0, "joints", 1, "type"], "ball"), "fingers[0].joints[1].type", "expected one of 'revolute', 'prismatic'; got 'ball'"),
    (edited(["fingers", 0, "joints", 0, "max_torque"], -1.5), "fingers[0].joints[0].max_torque", "expected a positive number, got -1.5"),
    (edited(["fingers", 0, "joints", 0, "point"], None), "fingers[0].joints[0].point", "required for a revolute joint"),
    (edited(["fingers", 0, "joints", 0, "axis"], [0, 0, 0]), "fingers[0].joints[0].axis", "expected a non-zero 3-vector"),
    (edited(["fingers", 0, "joints", 0, "limits"], [1, -1]), "fingers[0].joints[0].limits", "lower < upper"),
    (edited(["fingers", 0, "model"], "soft"), "fingers[0].mu_torsion", "positive length for model 'soft'"),
    (edited(["fingers", 0, "tip"], None), "fingers[0].tip", "required key is missing"),
    (edited(["fingers", 0, "radiuss"], 0.01), "fingers[0].radiuss", "unknown key 'radiuss'; did you mean 'radius'?"),
])
def test_bad_poe_hand_file_is_one_line_in_the_hand_file(tmp_path, hand, field, words):
    lines = error_lines(tmp_path, spec_for(tmp_path, hand))
    assert len(lines) == 1
    assert lines[0].startswith(f"{tmp_path / 'h.yaml'}: {field}: ") and words in lines[0], lines[0]


def urdf_hand(**finger):
    return {"urdf": "h.urdf", "fingers": [{"name": "F", "tip_link": "tip", "radius": 0.0, "max_force": 5, **finger}]}


@pytest.mark.parametrize("hand, urdf, field, words", [
    (urdf_hand(tip_link="fingertip"), URDF, "fingers[0].tip_link", "link 'fingertip' is not in"),
    (urdf_hand(), URDF.replace("</robot>", ""), "urdf", "does not parse: line"),
    (urdf_hand(), "<robot><link name='palm'/>", "urdf", "does not parse"),
    (urdf_hand(), URDF.replace('effort="2"', 'effort="0"'), "fingers[0].max_torque", "no positive effort limit"),
    (urdf_hand(max_torque={"j9": 1.0}), URDF, "fingers[0].max_torque.j9", "joint 'j9' is not on this finger"),
    (urdf_hand(base_link="tip"), URDF, "fingers[0].base_link", "between the palm link 'palm' and 'tip' must be fixed; 'j1' is revolute"),
    ({**urdf_hand(tip_link="palm"), "palm_link": "l1"}, URDF, "fingers[0].tip_link", "is not below the base link 'l1'"),
    ({**urdf_hand(), "urdf": "missing.urdf"}, None, "urdf", "URDF file not found"),
])
def test_bad_urdf_hand_is_one_line(tmp_path, hand, urdf, field, words):
    lines = error_lines(tmp_path, spec_for(tmp_path, hand, urdf))
    assert len(lines) == 1
    assert lines[0].startswith(f"{tmp_path / 'h.yaml'}: {field}: ") and words in lines[0], lines[0]


def test_urdf_hand_loads_and_runs(tmp_path):
    spec = spec_for(tmp_path, urdf_hand(), URDF, contacts=[{"position": [0.02, 0, 0], "normal": [-1, 0, 0], "finger": "F"}],
                    object_pose={"position": [0.06, 0.05, 0]})
    r = runner.invoke(app, ["optimize", str(spec), "-o", str(tmp_path / "out"), "-q"])
    assert r.exit_code == 0, r.output
    assert (tmp_path / "out" / "s.profile.yaml").exists()


@pytest.mark.parametrize("contacts, top, field, words", [
    ([{"position": [0.02, 0, 0], "normal": [-1, 0, 0]}], {}, "contacts[0].finger", "required when the spec names a hand"),
    ([{"position": [0.02, 0, 0], "normal": [-1, 0, 0], "finger": "G"}], {}, "contacts[0].finger", "has no finger 'G'"),
    ([{"position": [0.02, 0, 0], "normal": [-1, 0, 0], "finger": "F"},
      {"position": [-0.02, 0, 0], "normal": [1, 0, 0], "finger": "F"}], {}, "contacts[1].finger", "already makes contacts[0]"),
    ([{"position": [0.02, 0, 0], "normal": [-1, 0, 0], "finger": "F", "joints": [0.1]}], {}, "contacts[0].joints", "has 2 joints (a, b), got 1 values"),
    ([{"position": [0.02, 0, 0], "normal": [-1, 0, 0], "finger": "F", "joints": "fk"}], {}, "contacts[0].joints", "or 'ik'"),
    ([{"position": [0.02, 0, 0], "normal": [-1, 0, 0], "finger": "F"}], {"object_pose": {"rpy": [0, 0]}}, "object_pose.rpy", "expected a 3-vector"),
])
def test_bad_hand_grasp_is_one_line_in_the_spec(tmp_path, contacts, top, field, words):
    lines = error_lines(tmp_path, spec_for(tmp_path, contacts=contacts, **top))
    assert len(lines) == 1
    assert lines[0].startswith(f"{tmp_path / 's.yaml'}: {field}: ") and words in lines[0], lines[0]


def test_finger_without_a_hand_is_an_error(tmp_path):
    spec = {"object": {"shape": {"sphere": 0.02}},
            "contacts": [{"position": [0.02, 0, 0], "normal": [-1, 0, 0], "finger": "F"}]}
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(spec))
    lines = error_lines(tmp_path, tmp_path / "s.yaml")
    assert lines == [f"{tmp_path / 's.yaml'}: contacts[0].finger: names a finger but the spec names no hand (set 'hand:')"]


def test_contact_properties_come_from_the_finger_unless_the_contact_sets_them(tmp_path):
    from graspcli.spec import load_spec

    hand = edited(["fingers", 0, "mu"], 0.9)
    contacts = [{"position": [0.02, 0, 0], "normal": [-1, 0, 0], "finger": "F"}]
    spec = load_spec(spec_for(tmp_path, hand, contacts=contacts, defaults={"mu": 0.2}))
    assert spec.contacts[0].mu == 0.9
    contacts[0]["mu"] = 0.4
    assert load_spec(spec_for(tmp_path, hand, contacts=contacts, defaults={"mu": 0.2})).contacts[0].mu == 0.4


def test_validate_checks_the_shipped_hand_specs():
    specs = [str(p) for p in sorted(SPECS.glob("*.yaml")) if "hand" in yaml.safe_load(p.read_text())]
    assert len(specs) >= 4 and all((HANDS / yaml.safe_load(open(s))["hand"].split("/")[-1]).exists() for s in specs)
    r = runner.invoke(app, ["validate", *specs, "-q"])
    assert r.exit_code == 0, r.output


def test_specs_sharing_a_broken_hand_file_are_each_named_on_its_line(tmp_path):
    """A batch of specs naming one broken hand file printed the same line once per spec, naming none of them."""
    (tmp_path / "h.yaml").write_text(yaml.safe_dump(POE_HAND) + "  bogus: [1, 2\n")
    specs = []
    for name in ("a", "b"):
        spec = yaml.safe_load((SPECS / "parallel-jaw-box.yaml").read_text())
        spec.update(name=name, hand="h.yaml")
        (tmp_path / f"{name}.yaml").write_text(yaml.safe_dump(spec))
        specs.append(str(tmp_path / f"{name}.yaml"))
    r = runner.invoke(app, ["validate", *specs])
    assert r.exit_code == 2, r.output
    lines = [ln for ln in r.output.splitlines() if ln.strip()][:-1]
    assert len(lines) == 2
    for line, spec in zip(lines, specs):
        assert line.startswith(f"{tmp_path / 'h.yaml'}: ") and line.endswith(f" (the hand file of {spec})"), line


def test_specs_sharing_a_broken_posture_file_are_each_named_on_its_line(tmp_path):
    import shutil

    root = SPECS.parent
    shutil.copytree(root / "hands", tmp_path / "hands")
    csv = tmp_path / "hands" / "anthropomorphic-postures.csv"
    csv.write_text(csv.read_text().splitlines()[0] + "\n")  # a header, no postures
    (tmp_path / "k").mkdir()
    specs = []
    for name in ("a", "b"):
        text = (root / "specs" / "kinematics" / "anthropomorphic-synergies.yaml").read_text()
        (tmp_path / "k" / f"{name}.yaml").write_text(text.replace("../../hands/", "../hands/"))
        specs.append(str(tmp_path / "k" / f"{name}.yaml"))
    r = runner.invoke(app, ["validate", *specs])
    assert r.exit_code == 2, r.output
    lines = [ln for ln in r.output.splitlines() if ln.strip()][:-1]
    assert len(lines) == 2
    for line, spec in zip(lines, specs):
        assert line == f"{csv}: expected at least two postures, got 0 (the posture file of {spec})", line
