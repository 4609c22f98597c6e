"""A legged stance without gravity is drawn: no support polygon, no margin, the ground seen along its normal.

The analysis reports ``stability_margin: null`` and no ``support_polygon`` when ``task.gravity`` is
zero (docs/systems/legged.md); the picture follows the report instead of failing on the zero vector.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from graspcli.batch import RunOptions, run_batch
from graspcli.render import render_report
from graspcli.render.legged import ground_normal, legged_caption, legged_picture, stance
from graspcli.render.scene import ReportContext

from render_fixtures import legged_report, planar_legged_report

STANCE = """\
system: legged
name: {name}
body: {{mass: 10.0, center_of_mass: [0.0, 0.0, 0.3]}}
defaults: {{model: point, mu: 0.6}}
feet:
  - {{name: A, position: [0.2, 0.15, 0.0], normal: [0, 0, 1]}}
  - {{name: B, position: [0.2, -0.15, 0.0], normal: [0, 0, 1]}}
  - {{name: C, position: [-0.2, 0.15, 0.0], normal: [0, 0, 1]}}
task: {{gravity: [0, 0, 0]{wrench}}}
forces: {{objective: min_norm}}
"""


def _ctx(report: dict) -> ReportContext:
    return ReportContext(Path(f"{report['name']}.report.json"), report)


def _weightless(report: dict) -> dict:
    r = json.loads(json.dumps(report))
    r["gravity"] = [0.0] * len(r["gravity"])
    r["stability_margin"] = None
    r.pop("support_polygon", None)
    return r


@pytest.mark.parametrize("wrench", ["", ", wrench: [0, 0, -50, 0, 0, 0]"], ids=["no-load", "push"])
def test_analyze_render_draws_a_zero_gravity_stance(tmp_path, wrench):
    name = "zerog-push" if wrench else "zerog"
    spec = tmp_path / f"{name}.yaml"
    spec.write_text(STANCE.format(name=name, wrench=wrench))
    out = tmp_path / "out"
    assert run_batch([str(spec)], RunOptions(command="analyze", out_dir=out)).exit_code == 0
    report = json.loads((out / f"{name}.report.json").read_text())
    assert report["stability_margin"] is None and "support_polygon" not in report
    outcome = render_report(out / f"{name}.report.json")
    assert outcome.state == "ok", outcome.lines
    assert (out / f"{name}.legged.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_zero_gravity_stance_has_no_polygon_and_no_margin():
    r = _weightless(legged_report())
    st = stance(_ctx(r))
    assert not st.has_gravity and st.hull.size == 0
    assert st.margin() is None  # undefined, as in the report: never recomputed
    np.testing.assert_array_equal(st.up, [0.0, 0.0, 1.0])  # the feet's common normal
    np.testing.assert_allclose(st.basis @ st.up, 0.0, atol=1e-15)  # the plane drawn is the ground
    np.testing.assert_allclose(st.basis @ st.basis.T, np.eye(2), atol=1e-15)
    np.testing.assert_allclose(st.com_projection(), [0.03, 0.01, 0.0], atol=1e-15)  # along the normal
    caption = legged_caption(r, st, None, 1.0, 1.0)
    assert "no gravity: no support polygon, stability margin undefined" in caption[1]
    assert "stability margin –" not in " ".join(caption)
    assert legged_picture(_ctx(r))[:4] == b"\x89PNG"


def test_zero_gravity_ground_normal_is_the_feet_normal_or_world_up():
    slope = np.array([0.0, -math.sin(0.3), math.cos(0.3)])
    np.testing.assert_allclose(ground_normal(np.tile(slope, (4, 1))), slope, atol=1e-15)
    walls = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])  # braced between two walls: the normals cancel
    np.testing.assert_array_equal(ground_normal(walls), [0.0, 0.0, 1.0])
    np.testing.assert_array_equal(ground_normal(np.array([[1.0, 0.0], [-1.0, 0.0]])), [0.0, 1.0])


def test_zero_gravity_planar_stance_is_drawn():
    r = _weightless(planar_legged_report())
    st = stance(_ctx(r))
    assert st.hull.size == 0 and st.margin() is None
    np.testing.assert_array_equal(st.up, [0.0, 1.0])
    assert legged_picture(_ctx(r))[:4] == b"\x89PNG"


def test_a_stance_with_gravity_is_unchanged():
    st = stance(_ctx(legged_report()))
    assert st.has_gravity and sorted(st.hull.tolist()) == [0, 1, 2, 3]
    assert math.isclose(st.margin(), 0.14, rel_tol=1e-12)
    np.testing.assert_array_equal(st.up, [0.0, 0.0, 1.0])


def test_a_gravity_too_small_for_a_direction_is_no_gravity_in_the_analysis_and_the_picture_alike(tmp_path):
    """|g| = 1e-13 m/s² (below ZERO_NORMAL): the analysis failed on it ("expected a non-zero vector", its test
    was np.any) while the picture took it as no gravity; both now ask geometry.support.has_gravity."""
    spec = tmp_path / "tinyg.yaml"
    spec.write_text(STANCE.format(name="tinyg", wrench="").replace("gravity: [0, 0, 0]", "gravity: [0, 0, -1.0e-13]"))
    out = tmp_path / "out"
    assert run_batch([str(spec)], RunOptions(command="analyze", out_dir=out)).exit_code == 0
    report = json.loads((out / "tinyg.report.json").read_text())
    assert report["stability_margin"] is None
    assert "no gravity: the static stability margin is undefined" in report["warnings"]
    assert render_report(out / "tinyg.report.json").state == "ok"
