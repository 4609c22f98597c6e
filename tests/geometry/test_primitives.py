"""closest_points of primitives and meshes: the re-projection used by the robust metrics."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.geometry import Box, Cylinder, Ellipsoid, Sphere
from graspcli.geometry.mesh import MeshBody

BODIES = [
    Box((0.1, 0.06, 0.04)),
    Box((0.1, 0.06)),
    Sphere(0.05),
    Sphere(0.05, dim=2),
    Cylinder(0.03, 0.1),
    Ellipsoid((0.05, 0.03, 0.02)),
    Ellipsoid((0.05, 0.03)),
]


@pytest.mark.parametrize("body", BODIES, ids=lambda b: f"{b.kind}{b.dim}")
def test_points_land_on_the_surface_with_unit_normals(body):
    rng = np.random.default_rng(0)
    P = 0.08 * rng.normal(size=(200, body.dim))
    Q, N = body.closest_points(P)
    assert Q.shape == P.shape and N.shape == P.shape
    assert np.all(body.surface_distance(Q) <= 1e-9)
    assert np.allclose(np.linalg.norm(N, axis=1), 1.0)
    # nothing on the surface is nearer than the answer (a sampled check)
    d = np.linalg.norm(Q - P, axis=1)
    assert np.all(d <= body.surface_distance(P) + 1e-9)
    # the normal points outwards: a small step along it leaves the body's convex set
    out = Q + 1e-4 * N
    assert np.all(body.surface_distance(out) == pytest.approx(1e-4, abs=2e-6))


@pytest.mark.parametrize("body", BODIES, ids=lambda b: f"{b.kind}{b.dim}")
def test_surface_points_are_fixed(body):
    rng = np.random.default_rng(1)
    Q, _ = body.closest_points(0.08 * rng.normal(size=(50, body.dim)))
    Q2, _ = body.closest_points(Q)
    assert np.allclose(Q2, Q, atol=1e-9)


def test_sphere_normals_are_radial():
    s = Sphere(0.05)
    Q, N = s.closest_points(np.array([[0.2, 0, 0], [0, -0.01, 0]]))
    assert np.allclose(Q, [[0.05, 0, 0], [0, -0.05, 0]])
    assert np.allclose(N, [[1, 0, 0], [0, -1, 0]])


def test_box_inside_point_goes_to_nearest_face():
    Q, N = Box((0.1, 0.06, 0.04)).closest_points(np.array([[0.01, 0.0, 0.015]]))
    assert np.allclose(Q, [[0.01, 0.0, 0.02]]) and np.allclose(N, [[0, 0, 1]])


def test_mesh_closest_points_match_the_box():
    import trimesh

    mesh = MeshBody(trimesh.creation.box(extents=(0.1, 0.06, 0.04)), "box")
    box = Box((0.1, 0.06, 0.04))
    rng = np.random.default_rng(2)
    P = 0.08 * rng.normal(size=(100, 3))
    P = P[np.max(np.abs(P) - box.half, axis=1) > 1e-3]  # clear of edges, where normals are ambiguous
    Qm, Nm = mesh.closest_points(P)
    Qb, _ = box.closest_points(P)
    assert np.allclose(Qm, Qb, atol=1e-9)
    assert np.allclose(np.linalg.norm(Nm, axis=1), 1.0)
    assert np.all(box.surface_distance(Qm) <= 1e-9)
