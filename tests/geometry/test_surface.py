"""Surface charts the contact kinematics needs: inverses, mirrored and placed charts, box faces.

The sphere's geometric parameters are checked as MLS gives them; the seed
notes print the torsion as T = [0, tan v/ρ], a typo for the book's
T = [0, −tan u/ρ] (the torsion of a latitude circle depends on the latitude u).
"""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.geometry.primitives import Box, Cylinder, Ellipsoid, Sphere
from graspcli.geometry.surface import (
    MirroredChart,
    PlacedChart,
    PlaneChart,
    SphereChart,
    TorusChart,
    body_chart,
    box_face_chart,
    right_handed,
)
from conftest import random_rotation
from .test_surface_forms import CHARTS, _params

RNG = np.random.default_rng(7)


def _fd_frame_derivatives(chart, uv, h=1e-5):
    """∂N/∂α and ∂x/∂α by central differences of the chart's own frame."""
    out = []
    for j in range(2):
        e = np.zeros(2)
        e[j] = h
        gp, gm = chart.geometry(uv + e), chart.geometry(uv - e)
        out.append(((gp.normal - gm.normal) / (2 * h), (gp.frame[:, :, 0] - gm.frame[:, :, 0]) / (2 * h)))
    return out


def test_sphere_parameters_as_mls_gives_them_and_the_notes_torsion_is_a_typo():
    rho = 0.05
    chart = SphereChart(rho)
    uv = np.array([[0.3, 1.2], [-0.7, 0.4], [1.1, -2.5]])  # u ≠ v, so tan u and tan v differ
    g = chart.geometry(uv)
    u, v = uv.T
    np.testing.assert_allclose(g.metric[:, 0, 0], rho, rtol=1e-14)
    np.testing.assert_allclose(g.metric[:, 1, 1], rho * np.cos(u), rtol=1e-14)
    np.testing.assert_allclose(g.curvature, np.broadcast_to(np.eye(2) / rho, (3, 2, 2)), atol=1e-12)
    np.testing.assert_allclose(g.torsion[:, 1], -np.tan(u) / rho, rtol=1e-12)
    assert np.all(np.abs(g.torsion[:, 1] - np.tan(v) / rho) > 1.0)  # the notes' "tan v / ρ"
    # T from its definition y·x_v / ‖c_v‖ with x_v by finite differences
    (_, dxu), (_, dxv) = _fd_frame_derivatives(chart, uv)
    y = g.frame[:, :, 1]
    np.testing.assert_allclose(np.einsum("ni,ni->n", y, dxv) / (rho * np.cos(u)), -np.tan(u) / rho, rtol=1e-6)
    # MLS's chart has c_u × c_v pointing inward: its frame (x, y, N_outward) is left-handed
    assert np.all(np.linalg.det(g.frame) < 0)


@pytest.mark.parametrize("name", sorted(CHARTS))
def test_coordinates_invert_the_chart(name):
    chart = CHARTS[name]
    uv = _params(chart)
    back = chart.coordinates(chart.point(uv))
    np.testing.assert_allclose(chart.project(back), chart.project(uv), atol=1e-12)
    for wrapped in (MirroredChart(chart), PlacedChart(chart, random_rotation(RNG), (0.3, -0.2, 0.1))):
        np.testing.assert_allclose(wrapped.point(wrapped.coordinates(wrapped.point(uv))), wrapped.point(uv), atol=1e-12)


def test_coordinates_project_points_off_the_surface():
    sph = SphereChart(0.5)
    np.testing.assert_allclose(sph.coordinates([[0.0, 2.0, 0.0]]), [[0.0, np.pi / 2]], atol=1e-15)
    tor = TorusChart(1.0, 0.25)
    np.testing.assert_allclose(tor.point(tor.coordinates([[1.5, 0.0, 0.0]])), [[1.25, 0.0, 0.0]], atol=1e-15)
    pl = PlaneChart()
    np.testing.assert_allclose(pl.coordinates([[0.2, -0.3, 5.0]]), [[0.2, -0.3]], atol=1e-15)


@pytest.mark.parametrize("name", ["sphere", "ellipsoid", "torus"])
def test_mirrored_chart_keeps_mkt_and_turns_the_frame_right_handed(name):
    base = CHARTS[name]
    mir = right_handed(base)
    assert isinstance(mir, MirroredChart) and mir.orientation == 1.0
    uv = _params(base)
    g, gm = base.geometry(uv), mir.geometry(uv * [1.0, -1.0])
    np.testing.assert_allclose(gm.point, g.point, atol=1e-14)
    np.testing.assert_allclose(gm.normal, g.normal, atol=1e-14)
    # c'_v = −c_v and y' = −y: with S = diag(1, −1), M' = S M S, K' = S K S, T' = −T S; on the
    # orthogonal charts (sphere, torus) M, K and T are unchanged
    S = np.diag([1.0, -1.0])
    np.testing.assert_allclose(gm.metric, S @ g.metric @ S, atol=1e-13)
    np.testing.assert_allclose(gm.curvature, S @ g.curvature @ S, atol=1e-12)
    np.testing.assert_allclose(gm.torsion, -g.torsion @ S, atol=1e-12)
    if name != "ellipsoid":
        for a, b in ((gm.metric, g.metric), (gm.curvature, g.curvature), (gm.torsion, g.torsion)):
            np.testing.assert_allclose(a, b, atol=1e-12)
    assert np.all(np.linalg.det(gm.frame) > 0)
    assert right_handed(CHARTS["cylinder"]) is CHARTS["cylinder"]


@pytest.mark.parametrize("name", sorted(CHARTS))
def test_wrapped_charts_match_finite_differences(name):
    """K = [x y]ᵀ N_α M⁻¹ and T = yᵀ x_α M⁻¹ of mirrored and placed charts, derivatives by differences."""
    base = CHARTS[name]
    for chart in (MirroredChart(base), PlacedChart(base, random_rotation(RNG), (1.0, 2.0, 3.0))):
        uv = chart.project(_params(base) * ([1.0, -1.0] if isinstance(chart, MirroredChart) else [1.0, 1.0]))
        g = chart.geometry(uv)
        (dNu, dxu), (dNv, dxv) = _fd_frame_derivatives(chart, uv)
        X = g.tangents
        Minv = np.linalg.inv(g.metric)
        K = np.swapaxes(X, 1, 2) @ np.stack((dNu, dNv), axis=2) @ Minv
        y = g.frame[:, :, 1]
        T = np.einsum("nj,njk->nk", np.stack((np.einsum("ni,ni->n", y, dxu), np.einsum("ni,ni->n", y, dxv)), 1), Minv)
        np.testing.assert_allclose(g.curvature, K, atol=1e-6)
        np.testing.assert_allclose(g.torsion, T, atol=1e-6)


def test_placed_chart_moves_points_and_frames_rigidly():
    R = random_rotation(RNG)
    t = np.array([0.1, -0.4, 0.2])
    base = CHARTS["ellipsoid"]
    placed = PlacedChart(base, R, t)
    uv = _params(base)
    g, gp = base.geometry(uv), placed.geometry(uv)
    np.testing.assert_allclose(gp.point, g.point @ R.T + t, atol=1e-14)
    np.testing.assert_allclose(gp.frame, R @ g.frame, atol=1e-14)
    for a, b in ((gp.metric, g.metric), (gp.curvature, g.curvature), (gp.torsion, g.torsion)):
        np.testing.assert_allclose(a, b, atol=1e-12)
    with pytest.raises(ValueError, match="proper"):
        PlacedChart(base, -np.eye(3))


def test_box_face_charts_are_arclength_outward_and_bounded():
    box = Box((0.04, 0.06, 0.1))
    for point, normal in (([0.02, 0.01, 0.0], [1, 0, 0]), ([0.0, -0.03, 0.02], [0, -1, 0]), ([0.01, 0.0, 0.05], [0, 0, 1])):
        chart = box_face_chart(box.extents, point)
        uv = chart.coordinates(point)
        g = chart.geometry(uv)
        np.testing.assert_allclose(g.point[0], point, atol=1e-15)
        np.testing.assert_allclose(g.normal[0], normal, atol=1e-15)
        np.testing.assert_allclose(g.metric[0], np.eye(2), atol=1e-15)
        assert np.linalg.det(g.frame[0]) > 0 and chart.inside(uv)[0]
    chart = box_face_chart(box.extents, [0.02, 0.0, 0.0])
    assert not chart.inside([[0.031, 0.0]])[0] and not chart.inside([[0.0, 0.051]])[0]


def test_body_chart_covers_the_smooth_primitives():
    assert body_chart(Box((1, 1, 1))) is None
    for body, kind in ((Sphere(0.1), "sphere"), (Ellipsoid((0.1, 0.2, 0.3)), "ellipsoid"), (Cylinder(0.1, 0.4), "cylinder side")):
        name, chart = body_chart(body)
        assert name == kind
        uv = _params(chart, 5)
        np.testing.assert_allclose(body.surface_distance(chart.point(uv)), 0.0, atol=1e-12)
