"""MLS §5.5 grasp synthesis: ψ and its gradient, the ellipsoid example, meshes, the CLI."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from graspcli.cli.app import app
from graspcli.closure import force_closure, verify_internal_force, verify_separating_wrench
from graspcli.contact.models import Contact
from graspcli.geometry.surface import CylinderChart, EllipsoidChart, TorusChart, mesh_surface_geometry
from graspcli.quality.algebraic import psi as psi_metric
from graspcli.spec.meshes import load_mesh
from graspcli.synthesis import psi_and_gradient, synthesize_on_chart, synthesize_on_mesh
from graspcli.synthesis.psi import psi_value
from graspcli.wrench.system import WrenchSystem

ROOT = Path(__file__).resolve().parents[2]
START = np.array([[0.0, 0.0], [0.0, np.pi / 4], [np.pi / 8, -np.pi / 4]])  # MLS's α1, α2, α3


def _system(points, normals, lam, model="point", mu=0.5):
    contacts = tuple(Contact(p, n, model, mu) for p, n in zip(points, normals))
    return WrenchSystem(contacts, np.zeros(6), np.zeros(3), lam)


def _chart_psi(chart, uv, ref, lam):
    g = chart.geometry(uv)
    return psi_and_gradient(g.point, g.inward_normal, g.point_jacobian(), -g.normal_jacobian(), ref, lam)


@pytest.mark.parametrize("chart", [EllipsoidChart(1, 1, 3), EllipsoidChart(0.5, 0.8, 1.2), TorusChart(1.0, 0.3), CylinderChart(0.4, 2.0)])
def test_gradient_matches_finite_differences(chart):
    rng = np.random.default_rng(9)
    ref, lam = np.array([0.05, -0.02, 0.1]), 1.7
    for _ in range(3):
        uv = np.column_stack((rng.uniform(-1.2, 1.2, 4), rng.uniform(-3, 3, 4)))
        if isinstance(chart, CylinderChart):
            uv = uv[:, ::-1] * [1, 0.5]
        psi, grad = _chart_psi(chart, uv, ref, lam)
        h = 1e-6
        fd = np.zeros_like(uv)
        for i in range(uv.shape[0]):
            for j in range(2):
                e = np.zeros_like(uv)
                e[i, j] = h
                fd[i, j] = (_chart_psi(chart, uv + e, ref, lam)[0] - _chart_psi(chart, uv - e, ref, lam)[0]) / (2 * h)
        np.testing.assert_allclose(grad, fd, rtol=1e-6, atol=1e-8)


def test_psi_is_the_quality_metric():
    g = EllipsoidChart(1, 1, 3).geometry(START)
    assert psi_value(g.point, g.inward_normal, np.zeros(3), 3.0) == pytest.approx(psi_metric(_system(g.point, g.inward_normal, 3.0)), rel=1e-13)


def test_mls_ellipsoid_example_reaches_force_closure():
    """c = 3a = 3b = 3, three point contacts from MLS's α: not force closure → force closure, ψ reduced."""
    chart, lam = EllipsoidChart(1.0, 1.0, 3.0), 3.0
    res = synthesize_on_chart(chart, START, np.zeros(3), lam, max_iterations=500, tolerance=1e-12)
    np.testing.assert_allclose(res.start.coordinates, START)
    psis = [s.psi for s in res.path]
    assert all(b < a for a, b in zip(psis, psis[1:]))  # every accepted step lowers ψ
    assert res.reason == "converged" and res.final.psi <= 1e-12 < res.start.psi
    g0 = chart.geometry(res.start.coordinates)
    start = force_closure(_system(g0.point, g0.inward_normal, lam))
    assert not start.force_closure and verify_separating_wrench(_system(g0.point, g0.inward_normal, lam), start.separating_wrench).ok
    final_sys = _system(res.final.points, res.normals, lam)
    final = force_closure(final_sys)
    assert final.force_closure and verify_internal_force(final_sys, final.internal_force).ok
    # ψ = 0 on an ellipsoid of revolution: the normals balance in the equator, 120° apart
    uv = res.final.coordinates
    np.testing.assert_allclose(uv[:, 0], 0.0, atol=1e-5)
    gaps = np.sort(np.mod(np.diff(np.sort(uv[:, 1]), append=np.sort(uv[:, 1])[0] + 2 * np.pi), 2 * np.pi))
    np.testing.assert_allclose(gaps, 2 * np.pi / 3, atol=1e-5)
    np.testing.assert_allclose(np.linalg.norm(res.final.points - chart.point(uv), axis=1), 0.0, atol=1e-12)


def test_mesh_synthesis_lowers_psi_and_stays_on_the_surface():
    body = load_mesh(ROOT / "meshes" / "torus.off", 1.0)
    start = np.array([[0.052, 0.0, 0.0], [0.045, 0.02, 0.0], [0.03, 0.03, 0.01]])
    lam = body.max_distance(body.centroid)
    res = synthesize_on_mesh(body, start, body.centroid, lam, max_iterations=150, tolerance=1e-5)
    psis = [s.psi for s in res.path]
    assert all(b < a for a, b in zip(psis, psis[1:]))
    assert res.final.psi < 1e-2 * res.start.psi
    for st in res.path[:: max(1, len(res.path) // 10)]:
        assert body.surface_distance(st.points).max() <= 1e-9
    sys_final = _system(res.final.points, res.normals, lam)
    assert force_closure(sys_final).force_closure
    # the reported normals are the smoothed surface normals at the final points
    _, _, face = body.nearest_faces(res.final.points)
    m = body.mesh
    g = mesh_surface_geometry(m.vertices, m.faces, m.vertex_normals, body.shape_operators, face, res.final.points)
    np.testing.assert_allclose(res.normals, g.inward_normal, atol=1e-9)


def test_mesh_gradient_matches_finite_differences_of_psi_in_the_tangent_plane():
    """With smoothed normals and the estimated shape operator, the tangent gradient predicts ψ's change."""
    body = load_mesh(ROOT / "meshes" / "torus.off", 1.0)
    m = body.mesh
    pts = np.array([[0.052, 0.0, 0.0], [-0.03, 0.03, 0.01], [0.0, -0.05, -0.005]])
    q, _, face = body.nearest_faces(pts)
    g = mesh_surface_geometry(m.vertices, m.faces, m.vertex_normals, body.shape_operators, face, q)
    psi, grad = psi_and_gradient(g.point, g.inward_normal, g.tangents, -(g.shape @ g.tangents), body.centroid, 0.052)
    d = -grad / np.linalg.norm(grad)
    t = 2e-4
    q2, _, f2 = body.nearest_faces(q + t * np.einsum("kij,kj->ki", g.tangents, d))
    g2 = mesh_surface_geometry(m.vertices, m.faces, m.vertex_normals, body.shape_operators, f2, q2)
    actual = psi_value(g2.point, g2.inward_normal, body.centroid, 0.052) - psi
    predicted = t * float(np.sum(grad * d))
    assert actual < 0 and actual == pytest.approx(predicted, rel=0.2)


def test_cli_runs_the_shipped_ellipsoid_example(tmp_path):
    res = CliRunner().invoke(app, ["analyze", str(ROOT / "specs" / "sampling" / "ellipsoid-synthesis.yaml"), "-o", str(tmp_path), "-q"])
    assert res.exit_code == 0, res.output
    r = json.loads((tmp_path / "ellipsoid-synthesis.report.json").read_text())
    s = r["synthesis"]
    assert s["surface"] == "ellipsoid" and s["reason"] == "converged"
    start, final = r["grasps"]
    assert (start["role"], final["role"]) == ("start", "synthesized")
    assert not start["force_closure"] and final["force_closure"]
    assert final["psi"] < start["psi"]
    # the path's ψ and the metric's differ only by rounding of an O(1) sum that cancels to 1e-12
    assert s["psi"] == pytest.approx(final["psi"], abs=1e-15) and final["psi"] == final["quality"]["psi"]
    np.testing.assert_allclose(s["path"][0]["coordinates"], START, atol=1e-12)
    assert s["path"][-1]["iteration"] == s["iterations"] == len(s["path"]) - 1
    assert s["psi_start"] == pytest.approx(5.9286831, rel=1e-6)


def test_synthesis_spec_errors(tmp_path):
    spec = tmp_path / "bad.yaml"
    spec.write_text("object: {shape: {box: [0.1, 0.1, 0.1]}}\nsynthesis: {start: [[0, 0], [0.1, 0.2, 0.3]]}\n")
    res = CliRunner().invoke(app, ["validate", str(spec)])
    assert res.exit_code == 2
    assert "object.shape: synthesis moves contacts along a smooth chart" in res.output
    assert "synthesis.start: expected all starts" in res.output
