"""Curvature estimated on meshes against the closed forms of the sampled surfaces."""
from __future__ import annotations

import numpy as np
import trimesh

from graspcli.geometry.surface import (
    EllipsoidChart,
    mesh_surface_geometry,
    principal_curvatures,
    vertex_shape_operators,
)


def _ellipsoid_mesh(a, b, c, subdivisions=5):
    m = trimesh.creation.icosphere(subdivisions=subdivisions)
    m.vertices = m.vertices * np.array([a, b, c])
    return trimesh.Trimesh(m.vertices, m.faces, process=False)


def test_sphere_shape_operator_is_identity_over_radius():
    r = 0.05
    m = trimesh.creation.icosphere(subdivisions=4, radius=r)
    S = vertex_shape_operators(m.vertices, m.faces, m.vertex_normals)
    k = principal_curvatures(S)
    np.testing.assert_allclose(k, 1 / r, rtol=0.05)
    np.testing.assert_allclose(np.einsum("nij,nj->ni", S, m.vertex_normals), 0.0, atol=1e-9)  # tangent


def test_ellipsoid_gaussian_and_mean_curvature_at_vertices():
    a, b, c = 1.0, 1.0, 3.0
    m = _ellipsoid_mesh(a, b, c)
    S = vertex_shape_operators(m.vertices, m.faces, m.vertex_normals)
    k = principal_curvatures(S)
    x, y, z = m.vertices.T
    gauss = 1.0 / (a * b * c * (x**2 / a**4 + y**2 / b**4 + z**2 / c**4)) ** 2
    # the chart gives the mean curvature in closed form at the same points
    uv = np.stack((np.arcsin(np.clip(z / c, -1, 1)), np.arctan2(y / b, x / a)), axis=1)
    keep = np.abs(uv[:, 0]) < 1.3  # the chart is singular at the poles
    mean = np.trace(EllipsoidChart(a, b, c).geometry(uv[keep]).curvature, axis1=1, axis2=2) / 2
    np.testing.assert_allclose(k[:, 0] * k[:, 1], gauss, rtol=0.08)
    np.testing.assert_allclose(k[keep].mean(axis=1), mean, rtol=0.05)


def test_torus_mesh_has_negative_curvature_inside_and_positive_outside():
    R, r = 0.04, 0.012
    m = trimesh.creation.torus(major_radius=R, minor_radius=r, major_sections=96, minor_sections=48)
    S = vertex_shape_operators(m.vertices, m.faces, m.vertex_normals)
    k = principal_curvatures(S)
    rho = np.linalg.norm(m.vertices[:, :2], axis=1)
    cosu = (rho - R) / r
    want = np.sort(np.stack((np.full(len(rho), 1 / r), cosu / (R + r * cosu)), axis=1), axis=1)
    np.testing.assert_allclose(k, want, atol=0.03 / r)


def test_interpolated_geometry_inside_faces():
    r = 0.05
    m = trimesh.creation.icosphere(subdivisions=4, radius=r)
    S = vertex_shape_operators(m.vertices, m.faces, m.vertex_normals)
    rng = np.random.default_rng(3)
    pts, fid = trimesh.sample.sample_surface(m, 50, seed=rng)
    g = mesh_surface_geometry(m.vertices, m.faces, m.vertex_normals, S, fid, pts)
    radial = pts / np.linalg.norm(pts, axis=1, keepdims=True)
    np.testing.assert_allclose(g.normal, radial, atol=5e-3)
    np.testing.assert_allclose(np.linalg.det(g.frame), 1.0, atol=1e-12)  # right-handed
    np.testing.assert_allclose(g.curvature, np.broadcast_to(np.eye(2) / r, g.curvature.shape), atol=0.06 / r)
    np.testing.assert_allclose(g.metric, np.broadcast_to(np.eye(2), (50, 2, 2)))
