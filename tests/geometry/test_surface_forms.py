"""Surface geometry (M, K, T) of parametric charts: MLS closed forms and finite differences."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.geometry.surface import (
    CylinderChart,
    EllipsoidChart,
    PlaneChart,
    SphereChart,
    TorusChart,
    principal_curvatures,
)

RNG = np.random.default_rng(20240611)

CHARTS = {
    "ellipsoid": EllipsoidChart(0.7, 1.1, 2.3),
    "cylinder": CylinderChart(0.4, 2.0),
    "torus": TorusChart(1.5, 0.4),
    "plane": PlaneChart((0.1, 0.2, 0.3), (1.0, 0.5, 0.0), (0.0, 0.3, 2.0)),
    "sphere": SphereChart(0.8),
}


def _params(chart, n=12):
    lo = np.array([max(l, -3.0) for l in chart.lower])
    hi = np.array([min(h, 3.0) for h in chart.upper])
    # keep away from chart singularities (poles) by 10 % of the box
    pad = 0.1 * (hi - lo)
    return lo + pad + (hi - lo - 2 * pad) * RNG.random((n, 2))


def _fd_first(chart, uv, h=1e-5):
    du, dv = np.array([h, 0.0]), np.array([0.0, h])
    cu = (chart.point(uv + du) - chart.point(uv - du)) / (2 * h)
    cv = (chart.point(uv + dv) - chart.point(uv - dv)) / (2 * h)
    return cu, cv


def _fd_frame(chart, uv):
    """x and outward N from finite differences of c alone."""
    cu, cv = _fd_first(chart, uv)
    x = cu / np.linalg.norm(cu, axis=1, keepdims=True)
    N = chart.orientation * np.cross(cu, cv)
    return x, N / np.linalg.norm(N, axis=1, keepdims=True)


def test_sphere_matches_mls_closed_forms():
    rho = 0.8
    chart = SphereChart(rho)
    uv = _params(chart)
    g = chart.geometry(uv)
    u = uv[:, 0]
    M = np.zeros((len(u), 2, 2))
    M[:, 0, 0], M[:, 1, 1] = rho, rho * np.cos(u)
    np.testing.assert_allclose(g.metric, M, atol=1e-14)
    np.testing.assert_allclose(g.curvature, np.broadcast_to(np.eye(2) / rho, g.curvature.shape), atol=1e-13)
    np.testing.assert_allclose(g.torsion, np.stack((0 * u, -np.tan(u) / rho), axis=1), atol=1e-13)
    # the outward normal of a sphere is the radial direction
    np.testing.assert_allclose(g.normal, g.point / rho, atol=1e-14)
    np.testing.assert_allclose(g.inward_normal, -g.point / rho, atol=1e-14)


@pytest.mark.parametrize("name", sorted(CHARTS))
def test_first_and_second_derivatives_match_finite_differences(name):
    chart = CHARTS[name]
    uv = _params(chart)
    c, cu, cv, cuu, cuv, cvv = chart.derivatives(uv)
    fcu, fcv = _fd_first(chart, uv)
    np.testing.assert_allclose(cu, fcu, atol=1e-8)
    np.testing.assert_allclose(cv, fcv, atol=1e-8)
    h = 1e-5
    for d2, (i, j) in ((cuu, (0, 0)), (cuv, (0, 1)), (cvv, (1, 1))):
        e = np.zeros(2)
        e[j] = h
        first = chart.derivatives(uv + e)[1 + i] - chart.derivatives(uv - e)[1 + i]
        np.testing.assert_allclose(d2, first / (2 * h), atol=1e-8)


@pytest.mark.parametrize("name", sorted(CHARTS))
def test_metric_curvature_torsion_match_finite_differences(name):
    """M, K, T from their definitions with every derivative taken by central differences of c."""
    chart = CHARTS[name]
    uv = _params(chart)
    g = chart.geometry(uv)
    cu, cv = _fd_first(chart, uv)
    X = g.tangents
    M_fd = np.swapaxes(X, 1, 2) @ np.stack((cu, cv), axis=2)
    np.testing.assert_allclose(g.metric, M_fd, atol=1e-8)
    h = 1e-4
    dN, dx = [], []
    for j in range(2):
        e = np.zeros(2)
        e[j] = h
        xp, Np = _fd_frame(chart, uv + e)
        xm, Nm = _fd_frame(chart, uv - e)
        dN.append((Np - Nm) / (2 * h))
        dx.append((xp - xm) / (2 * h))
    Minv = np.linalg.inv(g.metric)
    K_fd = np.swapaxes(X, 1, 2) @ np.stack(dN, axis=2) @ Minv
    y = g.frame[:, :, 1]
    T_fd = np.einsum("nj,njk->nk", np.stack([np.einsum("ni,ni->n", y, d) for d in dx], axis=1), Minv)
    np.testing.assert_allclose(g.curvature, K_fd, atol=1e-6)
    np.testing.assert_allclose(g.torsion, T_fd, atol=1e-6)
    # the kinematic identities of MLS §5.3 hold on every chart
    np.testing.assert_allclose(g.point_jacobian(), np.stack((cu, cv), axis=2), atol=1e-8)
    np.testing.assert_allclose(g.normal_jacobian(), np.stack(dN, axis=2), atol=1e-6)


def test_ellipsoid_gaussian_curvature_closed_form():
    a, b, c = 0.7, 1.1, 2.3
    chart = EllipsoidChart(a, b, c)
    uv = _params(chart, 20)
    g = chart.geometry(uv)
    x, y, z = g.point.T
    gauss = 1.0 / (a * b * c * (x**2 / a**4 + y**2 / b**4 + z**2 / c**4)) ** 2
    np.testing.assert_allclose(np.linalg.det(g.curvature), gauss, rtol=1e-10)
    assert np.all(principal_curvatures(g.curvature) > 0)  # convex with the outward normal


def test_torus_and_cylinder_principal_curvatures():
    R, r = 1.5, 0.4
    tor = TorusChart(R, r)
    uv = _params(tor, 20)
    k = principal_curvatures(tor.geometry(uv).curvature)
    want = np.sort(np.stack((np.full(20, 1 / r), np.cos(uv[:, 0]) / (R + r * np.cos(uv[:, 0]))), axis=1), axis=1)
    np.testing.assert_allclose(k, want, atol=1e-12)
    cyl = CylinderChart(0.4)
    g = cyl.geometry(_params(CylinderChart(0.4, 2.0)))
    np.testing.assert_allclose(g.curvature, np.broadcast_to(np.diag([1 / 0.4, 0.0]), g.curvature.shape), atol=1e-13)
    np.testing.assert_allclose(g.torsion, 0.0, atol=1e-14)


def test_plane_is_flat_and_non_orthogonal_metric_is_first_fundamental_form():
    chart = CHARTS["plane"]
    uv = _params(chart)
    g = chart.geometry(uv)
    np.testing.assert_allclose(g.curvature, 0.0, atol=1e-15)
    e1, e2 = np.array(chart.e1), np.array(chart.e2)
    I = np.array([[e1 @ e1, e1 @ e2], [e2 @ e1, e2 @ e2]])
    np.testing.assert_allclose(np.swapaxes(g.metric, 1, 2) @ g.metric, np.broadcast_to(I, g.metric.shape), atol=1e-14)


def test_singular_point_is_an_error_and_project_wraps():
    chart = SphereChart(1.0)
    with pytest.raises(ValueError, match="singular"):
        chart.geometry([[np.pi / 2, 0.3]])
    p = chart.project([[2.0, 4.0], [-2.0, -4.0]])
    np.testing.assert_allclose(p[:, 0], [np.pi / 2, -np.pi / 2])
    np.testing.assert_allclose(np.cos(p[:, 1]), np.cos([4.0, -4.0]))
    assert np.all((p[:, 1] >= -np.pi) & (p[:, 1] < np.pi))
