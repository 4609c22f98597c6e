"""Kinematics reports say what is doubtful: an inaccurate or diverged integration, bodies that interpenetrate
near the contact, a posture set that does not vary or leaves the hand's joint limits. The keys added for them
appear only when they apply, so the reports of the shipped specs are unchanged."""
from __future__ import annotations

import json

import numpy as np
import pytest

from graspcli.spec import load_spec
from graspcli.systems.kinematics import run
from hand_helpers import HANDS, ROOT

FAST = """\
system: kinematics
name: fast
rolling:
  finger: {sphere: 0.02}
  object: {plane: true}
  start: {finger: [0.5, 0.0], object: [0.0, 0.0], psi: 0.0}
  profile:
    knots:
      - {time: 0.0, rolling: [1.0e+6, 0.0]}
      - {time: 1.0}
  step: 0.01
"""
SADDLE = """\
system: kinematics
name: saddle
rolling:
  finger: {sphere: 0.05}
  object: {torus: [0.06, 0.02]}
  start: {finger: [0.0, 0.0], object: [3.14159265, 0.0], psi: 0.0}
  profile:
    knots:
      - {time: 0.0, rolling: [1.0, 0.5]}
      - {time: 1.0}
  step: 0.01
"""
SYNERGIES = """\
system: kinematics
name: syn
hand: {hands}/anthropomorphic.yaml
synergies:
  postures: postures.csv
  components: 3
  project:
    - {{name: flat, joints: [0, 0.2, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]}}
"""
HEADER = ("posture,thumb_rot,thumb_abd,thumb_mcp,thumb_ip,index_abd,index_mcp,index_pip,index_dip,middle_abd,"
          "middle_mcp,middle_pip,middle_dip,ring_abd,ring_mcp,ring_pip,ring_dip")
POWER = "0.834380,0.450314,1.168132,1.251570,0,0.856060,0.936315,0.668797,0,0.790337,0.864431,0.617450,0,0.856060,0.936315,0.668797"


def _report(tmp_path, text, name="spec.yaml"):
    (tmp_path / name).write_text(text)
    rep = run(load_spec(tmp_path / name)).report
    return json.loads(json.dumps(rep, allow_nan=False))  # strict JSON, as written


def test_a_diverged_rolling_integration_is_flagged(tmp_path):
    rep = _report(tmp_path, FAST)
    checks = rep["rolling"]["checks"]
    assert rep["rolling"]["status"] == "complete"  # it reached the profile's end
    assert checks["within_tolerance"] is False
    assert checks["tolerance"] == {"length": pytest.approx(0.02), "position": pytest.approx(2e-5), "angle": 1e-3,
                                   "exceeded_at": pytest.approx(0.01)}
    assert checks["pose_position_error"] > 1e6
    (w,) = rep["warnings"]
    assert w.startswith("rolling: the integration error exceeds its tolerance from t = 0.01 s (position error ")


def test_a_ball_in_a_torus_saddle_is_flagged(tmp_path):
    rep = _report(tmp_path, SADDLE)
    ip = rep["rolling"]["checks"]["interpenetration"]
    assert ip["at_start"] is True and ip["time"] == 0.0
    assert ip["relative_curvature_eigenvalues"] == [pytest.approx(-5.0), pytest.approx(70.0)]
    assert rep["warnings"] == ["rolling: the bodies interpenetrate near the contact at the start: the relative curvature "
                               "K_f + K~_o is not positive semidefinite (eigenvalues -5, 70 1/m); the motion is "
                               "integrated as asked"]
    assert "within_tolerance" not in rep["rolling"]["checks"]


def test_identical_postures_have_no_synergies(tmp_path):
    (tmp_path / "postures.csv").write_text(HEADER + "\n" + "".join(f"p{i},{POWER}\n" for i in range(5)))
    rep = _report(tmp_path, SYNERGIES.format(hands=HANDS))
    syn = rep["synergies"]
    assert rep["status"] == "ok"
    assert syn["variance"] == [0.0] * 4
    assert syn["explained"] == [None] * 4 and syn["cumulative"] == [None] * 4
    assert syn["eigenpostures"] == [None] * 3
    assert all(r["explained"] is None for r in syn["reconstruction"])
    np.testing.assert_allclose(syn["projections"][0]["approximation"], syn["mean"])  # onto the mean
    (w,) = rep["warnings"]
    assert w.startswith("synergies: the postures do not vary (variance 3.08e-32 rad², 5 postures)")


def test_postures_outside_the_limits_are_used_and_named(tmp_path):
    rows = [f"p{i}," + ",".join(str(float(x) * (1.0 + 0.01 * i)) for x in POWER.split(",")) for i in range(5)]
    rows[2] = "far," + ",".join(str(10.0 * float(x)) for x in POWER.split(","))
    (tmp_path / "postures.csv").write_text(HEADER + "\n" + "\n".join(rows) + "\n")
    rep = _report(tmp_path, SYNERGIES.format(hands=HANDS))
    assert rep["synergies"]["samples"] == 5 and None not in rep["synergies"]["explained"]
    (w,) = rep["warnings"]
    assert w.startswith("synergies: 1 of 5 postures are outside the hand's joint limits (used as given): "
                        "row 3 'far': thumb_rot = 8.3438 rad not in [")


@pytest.mark.parametrize("name", ["sphere-on-plane", "sphere-on-sphere", "ellipsoid-on-torus", "anthropomorphic-synergies"])
def test_shipped_specs_get_no_warning_and_no_new_key(name):
    rep = run(load_spec(ROOT / "specs" / "kinematics" / f"{name}.yaml")).report
    assert rep["warnings"] == []
    if "rolling" in rep:
        assert set(rep["rolling"]["checks"]) == {"pose_position_error", "pose_angle_error", "error_estimate",
                                                 "arc_length_difference"}
    else:
        assert None not in rep["synergies"]["explained"]
