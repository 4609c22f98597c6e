"""``graspcli kinematics``: shipped specs, reports and tables, the other commands, bad specs."""
from __future__ import annotations

import csv
import textwrap
from pathlib import Path

import pytest
from typer.testing import CliRunner

from graspcli.cli.app import app

from conftest import ROOT, SPECS, load_report, normalise

runner = CliRunner()
KIN = sorted(str(p.relative_to(ROOT)) for p in (SPECS / "kinematics").glob("*.yaml"))
FAST = ["specs/kinematics/sphere-on-sphere.yaml", "specs/kinematics/mls-scara-box-roll.yaml",
        "specs/kinematics/mls-scara-box-spin.yaml", "specs/kinematics/anthropomorphic-synergies.yaml"]


def run(*args):
    return runner.invoke(app, [str(a) for a in args])


@pytest.fixture
def in_root(monkeypatch):
    monkeypatch.chdir(ROOT)


@pytest.fixture(scope="module")
def reports(tmp_path_factory):
    """The fast shipped kinematics specs, run once."""
    import os

    out = tmp_path_factory.mktemp("kin")
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        r = run("kinematics", *FAST, "-o", out, "-q")
    finally:
        os.chdir(cwd)
    assert r.exit_code == 0, r.output
    return out


def _table(path: Path) -> list[dict]:
    return list(csv.DictReader(path.open()))


def test_every_shipped_kinematics_spec_validates(in_root):
    assert len(KIN) >= 6
    r = run("validate", *KIN)
    assert r.exit_code == 0, r.output


def test_rolling_report_and_trajectory_table(reports):
    rep = load_report(reports / "sphere-on-sphere.report.json")
    assert rep["system"] == "kinematics" and rep["command"] == "kinematics" and rep["status"] == "ok"
    ro = rep["rolling"]
    assert ro["status"] == "complete" and ro["integrator"] == {"method": "rk4", "order": 4, "step": 0.01, "steps": 200}
    assert ro["checks"]["pose_position_error"] < 1e-8 and ro["checks"]["error_estimate"] < 1e-6
    assert ro["checks"]["arc_length_difference"] < 1e-12 and ro["motion"]["max_sliding"] == 0.0
    rows = _table(reports / "sphere-on-sphere.rolling.csv")
    assert len(rows) == 201 and rows[0]["time"] == "0.0" and float(rows[-1]["time"]) == 2.0
    assert float(rows[-1]["psi"]) == pytest.approx(ro["end"]["eta"][4])


def test_manipulation_reports_every_step(reports):
    rep = load_report(reports / "mls-scara-box-roll.report.json")
    m = rep["manipulation"]
    assert m["status"] == "complete" and m["summary"]["snapshots"] == 21 == m["summary"]["feasible"]
    assert m["summary"]["max_contact_gap"] < 1e-9 and m["summary"]["error_estimate"] < 1e-8
    assert m["start"]["force_closure"] is False and m["start"]["manipulable"]["value"] is True
    assert m["grasp_properties"]["hand_jacobian"]["joints"] == m["joints"]
    rows = _table(reports / "mls-scara-box-roll.manipulation.csv")
    assert len(rows) == 21 and {"c0_u_f", "c1_rolling", "feasible", "manipulable", "left_z"} <= set(rows[0])
    assert float(rows[-1]["c0_rolling"]) > 0.4 and float(rows[-1]["c0_sliding"]) < 1e-12


def test_an_unfollowable_twist_is_a_result_with_its_evidence(reports):
    m = load_report(reports / "mls-scara-box-spin.report.json")["manipulation"]
    assert m["status"] == "stopped" and "not manipulable" in m["message"]
    c = m["start"]["coordination"]
    assert c["feasible"] is False and c["direction_feasible"] is False and c["max_scale"] == 0.0
    gp = m["grasp_properties"]["manipulable"]
    assert gp["value"] is False and c["direction_residual"] == pytest.approx(gp["residual"], rel=1e-6)


def test_synergies_report_and_table(reports):
    s = load_report(reports / "anthropomorphic-synergies.report.json")["synergies"]
    assert s["samples"] == 32 and s["components"] == 3 and len(s["eigenpostures"]) == 3
    assert s["cumulative"][2] > 0.96 and [r["synergies"] for r in s["reconstruction"]][:3] == [1, 2, 3]
    errs = [r["max_fingertip_error"] for r in s["reconstruction"]]
    assert errs[0] > errs[2] > errs[-1] and errs[-1] < 1e-9  # all 16 components: exact
    assert {p["name"] for p in s["projections"]} >= {"pinch-3", "flat-hand"}
    rows = _table(reports / "anthropomorphic-synergies.synergies.csv")
    assert len(rows) == 32 and {"alpha_3", "fingertip_error_thumb", "max_fingertip_error"} <= set(rows[0])


def test_summary_has_one_row_per_spec(reports):
    rows = _table(reports / "summary.csv")
    assert [r["spec"] for r in rows] == FAST and {r["system"] for r in rows} == {"kinematics"}


def test_reports_are_deterministic(tmp_path, in_root):
    spec = "specs/kinematics/mls-scara-box-spin.yaml"
    for out in ("a", "b"):
        assert run("kinematics", spec, "-o", tmp_path / out, "-q").exit_code == 0
    for f in ("mls-scara-box-spin.report.json", "mls-scara-box-spin.manipulation.csv"):
        assert (tmp_path / "a" / f).read_bytes() == (tmp_path / "b" / f).read_bytes()


def test_other_commands_name_the_right_one(tmp_path, in_root):
    r = run("analyze", "specs/kinematics/sphere-on-plane.yaml", "specs/cube-four-point.yaml", "-o", tmp_path, "-q")
    assert r.exit_code == 2
    assert ("specs/kinematics/sphere-on-plane.yaml: system: a 'kinematics' spec runs with 'graspcli kinematics', "
            "not 'graspcli analyze'") in r.output
    assert (tmp_path / "cube-four-point.report.json").exists()  # the other spec is still done
    assert not (tmp_path / "sphere-on-plane.report.json").exists()
    r = run("kinematics", "specs/mls-scara-box.yaml", "-o", tmp_path / "k", "-q")
    assert r.exit_code == 2 and "'graspcli analyze' or 'graspcli optimize', not 'graspcli kinematics'" in r.output


BASE_ROLL = """
system: kinematics
rolling:
  finger: {sphere: 0.02}
  object: {plane: true}
  start: {finger: [0.5, 0.0], object: [0.0, 0.0]}
  profile: {knots: [{time: 0.0, rolling: [1.0, 0.0]}, {time: 1.0}]}
  step: 0.1
"""
BASE_MANIP = """
system: kinematics
hand: {hands}/three-finger.yaml
object: {{shape: {{sphere: 0.035}}}}
object_pose: {{position: [0, 0, 0.1]}}
contacts:
  - {{finger: F1, position: [0.035, 0, 0]}}
manipulation:
  profile: {{knots: [{{time: 0.0, angular: [0, 0, 0.5]}}]}}
  step: 0.1
"""

BAD = {
    "two-surfaces": (BASE_ROLL.replace("{sphere: 0.02}", "{sphere: 0.02, plane: true}"),
                     "rolling.finger: expected exactly one of sphere, ellipsoid, cylinder, torus, plane, got sphere and plane"),
    "bad-torus": (BASE_ROLL.replace("{plane: true}", "{torus: [0.01, 0.02]}"), "rolling.object.torus: expected R > r"),
    "knots": (BASE_ROLL.replace("{time: 1.0}", "{time: 0.0}"),
              "rolling.profile.knots[1].time: expected a time after knots[0] (0 s), got 0 s"),
    "step": (BASE_ROLL.replace("step: 0.1", "step: 1.0e-9"), "rolling.step: step 1e-09 s over 1 s means"),
    "start-box": (BASE_ROLL.replace("finger: [0.5, 0.0]", "finger: [2.0, 0.0]"), "rolling.start.finger: expected coordinates in the chart's box"),
    "singular": (BASE_ROLL.replace("{sphere: 0.02}", "{cylinder: 0.02}"), "rolling.start: cannot start there: the relative curvature"),
    "knot-key": (BASE_ROLL.replace("rolling: [1.0, 0.0]", "rolling: [1.0, 0.0], slide: [0, 0]"),
                 "rolling.profile.knots[0].slide: unknown key 'slide'; did you mean 'sliding'?"),
    "no-section": ("system: kinematics\n", "expected at least one of the sections rolling, manipulation, synergies"),
    "finger": (BASE_MANIP.replace("finger: F1", "finger: F9"), "contacts[0].finger: hand 'three-finger' has no finger 'F9'"),
    "off-surface": (BASE_MANIP.replace("[0.035, 0, 0]", "[0.05, 0, 0]"), "contacts[0].position: contact is 0.015 m from the object's surface"),
    "mesh": (BASE_MANIP.replace("{{shape: {{sphere: 0.035}}}}", "{{mesh: ../meshes/box.stl}}"), "object.mesh: rolling contacts move on a chart"),
    "box-coordinates": (BASE_MANIP.replace("{sphere: 0.035}", "{box: [0.07, 0.07, 0.07]}").replace("position: [0.035, 0, 0]", "coordinates: [0, 0]"),
                        "contacts[0].coordinates: a box has one chart per face: give the contact's 'position'"),
    "speed-joint": (BASE_MANIP.replace("  step: 0.1", "  step: 0.1\n  joint_speed_limit: {F1_distl: 1.0}"),
                    "manipulation.joint_speed_limit.F1_distl: no joint 'F1_distl' moves in this manipulation (did you mean 'F1_distal'?)"),
    "contacts-without-section": (BASE_ROLL + "contacts: [{finger: F1, position: [0, 0, 0]}]\n",
                                 "contacts: is used by a manipulation section only"),
    "synergies-components": ("system: kinematics\nhand: {hands}/anthropomorphic.yaml\nsynergies: {{postures: {hands}/anthropomorphic-postures.csv, components: 40}}\n",
                             "synergies.components: 32 postures of 16 joints have at most 16 principal components, got 40"),
    "synergies-posture": ("system: kinematics\nhand: {hands}/anthropomorphic.yaml\nsynergies: {{postures: {hands}/anthropomorphic-postures.csv, project: [{{posture: pinch-9}}]}}\n",
                          "synergies.project[0].posture: no posture 'pinch-9' in anthropomorphic-postures.csv (did you mean 'pinch-5'?)"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_kinematics_specs_give_one_located_line(tmp_path, case):
    text, msg = BAD[case]
    spec = tmp_path / "specs" / f"{case}.yaml"
    spec.parent.mkdir()
    (tmp_path / "meshes").mkdir()
    (ROOT / "meshes" / "box.stl").exists() and (tmp_path / "meshes" / "box.stl").write_bytes((ROOT / "meshes" / "box.stl").read_bytes())
    spec.write_text(textwrap.dedent(text).replace("{hands}", str(ROOT / "hands")).replace("{{", "{").replace("}}", "}"))
    r = run("kinematics", spec, "-o", tmp_path / "out", "-q")
    assert r.exit_code == 2, r.output
    lines = [ln for ln in r.output.splitlines() if ln.strip()]
    assert any(ln.startswith(f"{spec}: ") and msg in ln for ln in lines), (msg, r.output)
    assert not (tmp_path / "out" / f"{case}.report.json").exists()


@pytest.mark.parametrize("name", ["sphere-on-sphere", "mls-scara-box-spin"])
def test_report_snapshots(reports, snapshot, name):
    rep = load_report(reports / f"{name}.report.json")
    # 6 digits: the checks of a trajectory (an error estimate of 1e-8 is a difference of two runs) carry fewer
    # good digits than forces do
    assert normalise(rep, digits=6) == snapshot
