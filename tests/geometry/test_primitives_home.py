"""geometry/primitives as the one home of each shape, geometry/se3 as the one home of rigid-body maths."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.geometry import se3
from graspcli.geometry.primitives import Box, Cylinder, Ellipsoid, Sphere, from_description
from graspcli.geometry.surface import body_chart, surface_geometry

BODIES = [Box((0.1, 0.06, 0.04)), Sphere(0.05), Cylinder(0.03, 0.12), Ellipsoid((0.05, 0.03, 0.02))]


@pytest.mark.parametrize("body", BODIES, ids=lambda b: b.kind)
def test_description_round_trips(body):
    assert from_description(body.describe()) == body


@pytest.mark.parametrize("body", BODIES, ids=lambda b: b.kind)
def test_samples_lie_on_the_surface_with_inward_normals(body):
    pts, normals = body.sample_surface(np.random.default_rng(3), 200)
    assert float(np.max(body.surface_distance(pts))) < 1e-9 * body.diagonal
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-12)
    _, outward = body.closest_points(pts)
    assert np.all(np.einsum("ij,ij->i", normals, outward) < -0.99)  # inward = minus the outward normal
    # stepping along the inward normal goes inside: the distance to the surface grows from 0
    inside = pts + 1e-3 * body.diagonal * normals
    assert np.all(body.surface_distance(inside) > 0)


@pytest.mark.parametrize("body", BODIES, ids=lambda b: b.kind)
def test_ray_exits_lie_on_the_surface(body):
    rng = np.random.default_rng(5)
    d = rng.normal(size=(100, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    hit, pts, normals = body.ray_exits(np.zeros((100, 3)), d)
    assert hit.all()
    assert float(np.max(body.surface_distance(pts))) < 1e-9 * body.diagonal
    np.testing.assert_allclose(np.einsum("ij,ij->i", pts, d), np.linalg.norm(pts, axis=1), rtol=1e-12)  # along the ray


@pytest.mark.parametrize("body", BODIES[1:], ids=lambda b: b.kind)
def test_chart_points_are_on_the_body(body):
    name, chart = body_chart(body)
    assert name.startswith(body.kind)
    lo = np.where(np.isfinite(chart.lower), chart.lower, -1.0)
    hi = np.where(np.isfinite(chart.upper), chart.upper, 1.0)
    t = np.linspace(0.1, 0.9, 7)[:, None]
    uv = lo + t * (hi - lo)
    g = surface_geometry(chart, uv)
    assert float(np.max(body.surface_distance(g.point))) < 1e-9 * body.diagonal


def test_box_has_no_smooth_chart_and_bounds_halve_the_extents():
    assert body_chart(Box((1.0, 2.0, 3.0))) is None
    np.testing.assert_array_equal(Box((1.0, 2.0, 3.0)).half_extents, [0.5, 1.0, 1.5])
    np.testing.assert_array_equal(Cylinder(0.1, 0.4).half_extents, [0.1, 0.1, 0.2])


def test_polygons_bound_the_body():
    for body in BODIES:
        v = body.polygons().reshape(-1, 3)
        np.testing.assert_allclose(v.max(axis=0), body.half_extents, atol=1e-12)
        np.testing.assert_allclose(v.min(axis=0), -body.half_extents, atol=1e-12)


def test_unknown_description_is_refused():
    with pytest.raises(ValueError, match="expected a box, sphere, cylinder or ellipsoid"):
        from_description({"torus": [1, 2]})


def test_skew_is_the_cross_product_and_adjoint_uses_it():
    rng = np.random.default_rng(0)
    v, u = rng.normal(size=3), rng.normal(size=3)
    np.testing.assert_allclose(se3.skew(v) @ u, np.cross(v, u), atol=1e-14)
    g = se3.pose(se3.rpy_matrix([0.1, -0.2, 0.3]), [0.4, 0.5, -0.6])
    np.testing.assert_allclose(se3.adjoint(g) @ se3.adjoint(se3.inverse(g)), np.eye(6), atol=1e-12)
    np.testing.assert_allclose(se3.rpy_from_matrix(g[:3, :3]), [0.1, -0.2, 0.3], atol=1e-12)
