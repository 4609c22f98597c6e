"""Samplers: contacts on the surface with its inward normal, antipodal cone test, area weighting, seeds."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from graspcli.geometry.primitives import Box, Cylinder, Ellipsoid, Sphere
from graspcli.sampling import antipodal_candidates, antipodal_test, sampling_surface, surface_candidates
from graspcli.spec.meshes import load_mesh

MESHES = Path(__file__).resolve().parents[2] / "meshes"

PRIMITIVES = {
    "box": Box((0.10, 0.06, 0.04)),
    "sphere": Sphere(0.05),
    "ellipsoid": Ellipsoid((0.03, 0.05, 0.08)),
    "cylinder": Cylinder(0.03, 0.12),
}


def _outward_primitive_normal(body, p):
    """Outward unit normal of a primitive at surface points p, from its implicit form."""
    if isinstance(body, (Sphere, Ellipsoid)):
        a = np.full(3, body.radius) if isinstance(body, Sphere) else np.asarray(body.axes)
        g = p / a**2
    elif isinstance(body, Box):
        q = np.abs(p) / body.half
        g = np.zeros_like(p)
        k = np.argmax(q, axis=1)
        g[np.arange(len(p)), k] = np.sign(p[np.arange(len(p)), k])
    else:
        side = np.abs(np.abs(p[:, 2]) - body.height / 2) > 1e-12
        g = np.where(side[:, None], np.c_[p[:, :2], np.zeros(len(p))], np.c_[np.zeros((len(p), 2)), np.sign(p[:, 2])])
    return g / np.linalg.norm(g, axis=1, keepdims=True)


def _bodies():
    out = dict(PRIMITIVES)
    out["mug"] = load_mesh(MESHES / "mug.ply", 1.0)
    out["bracket"] = load_mesh(MESHES / "bracket_mm.stl", 0.001)
    return out


BODIES = _bodies()


def _check_on_surface(body, P, N):
    P, N = P.reshape(-1, 3), N.reshape(-1, 3)
    assert np.all(body.surface_distance(P) <= 1e-6 * body.diagonal)
    np.testing.assert_allclose(np.linalg.norm(N, axis=1), 1.0, atol=1e-12)
    if body.kind == "mesh":
        _, _, face = body.nearest_faces(P)
        cos = np.einsum("ij,ij->i", N, body.inward_face_normals[face])
        # a point on an edge may be matched to the neighbouring face: all but a few agree exactly
        assert np.mean(cos > 1 - 1e-9) > 0.99
    else:
        np.testing.assert_allclose(N, -_outward_primitive_normal(body, P), atol=1e-9)


@pytest.mark.parametrize("name", sorted(BODIES))
def test_surface_sampler_contacts_on_surface_with_inward_normals(name):
    body = BODIES[name]
    cands = surface_candidates(sampling_surface(body), np.random.default_rng(0), 300, 3)
    assert cands.points.shape == (300, 3, 3)
    _check_on_surface(body, cands.points, cands.normals)


@pytest.mark.parametrize("name", sorted(BODIES))
def test_antipodal_pairs_on_surface_and_inside_both_cones(name):
    body, mu = BODIES[name], 0.4
    cands = antipodal_candidates(sampling_surface(body), np.random.default_rng(1), 200, 3, mu)
    assert cands.n == 200 and cands.k == 3
    _check_on_surface(body, cands.points, cands.normals)
    p1, p2 = cands.points[:, 0], cands.points[:, 1]
    d = (p2 - p1) / np.linalg.norm(p2 - p1, axis=1, keepdims=True)
    ang1 = np.arccos(np.clip(np.einsum("ij,ij->i", cands.normals[:, 0], d), -1, 1))
    ang2 = np.arccos(np.clip(np.einsum("ij,ij->i", cands.normals[:, 1], -d), -1, 1))
    assert np.all(ang1 < np.arctan(mu)) and np.all(ang2 < np.arctan(mu))
    assert cands.draws == cands.n + cands.rejected_antipodal


def test_antipodal_test_boundary_is_strict():
    p1, p2 = np.zeros((1, 3)), np.array([[0.0, 0.0, 1.0]])
    tilt = np.array([[np.sin(np.arctan(0.5)), 0.0, np.cos(np.arctan(0.5))]])
    assert antipodal_test(p1, np.array([[0.0, 0.0, 1.0]]), p2, np.array([[0.0, 0.0, -1.0]]), 0.5)[0]
    assert not antipodal_test(p1, tilt * [[1.0001, 1, 1]] / np.linalg.norm(tilt * [[1.0001, 1, 1]]), p2,
                              np.array([[0.0, 0.0, -1.0]]), 0.5)[0]
    assert not antipodal_test(p1, np.array([[0.0, 0.0, 1.0]]), p1, np.array([[0.0, 0.0, -1.0]]), 0.5)[0]


def test_sphere_samples_are_uniform_by_area():
    """Archimedes: z is uniform on [−r, r] for points uniform on a sphere."""
    s = sampling_surface(Sphere(1.0))
    p, _, _ = s.sample(np.random.default_rng(5), 20000)
    counts, _ = np.histogram(p[:, 2], bins=10, range=(-1, 1))
    assert np.all(np.abs(counts - 2000) < 4 * np.sqrt(2000))


def test_ellipsoid_and_box_samples_follow_area():
    import trimesh

    axes = (0.03, 0.05, 0.08)
    mesh = trimesh.creation.icosphere(6)
    mesh.vertices *= axes
    cap = mesh.area_faces[mesh.triangles_center[:, 2] > 0.04].sum() / mesh.area
    p, _, _ = sampling_surface(Ellipsoid(axes)).sample(np.random.default_rng(6), 20000)
    got = np.mean(p[:, 2] > 0.04)
    assert abs(got - cap) < 4 * np.sqrt(cap * (1 - cap) / 20000) + 2e-3
    h = np.array([0.05, 0.03, 0.02])
    p, n, _ = sampling_surface(Box(tuple(2 * h))).sample(np.random.default_rng(7), 30000)
    area = np.array([h[1] * h[2], h[0] * h[2], h[0] * h[1]])
    frac = area / area.sum()
    got = np.array([np.mean(np.abs(n[:, k]) == 1) for k in range(3)])
    assert np.all(np.abs(got - frac) < 4 * np.sqrt(frac * (1 - frac) / 30000))


def test_cylinder_caps_and_side_follow_area():
    r, h = 0.03, 0.12
    p, n, _ = sampling_surface(Cylinder(r, h)).sample(np.random.default_rng(8), 30000)
    side = 2 * np.pi * r * h / (2 * np.pi * r * h + 2 * np.pi * r * r)
    got = np.mean(np.abs(n[:, 2]) < 0.5)
    assert abs(got - side) < 4 * np.sqrt(side * (1 - side) / 30000)


def test_same_seed_same_candidates_other_seed_other_candidates():
    s = sampling_surface(BODIES["mug"])
    a = antipodal_candidates(s, np.random.default_rng(11), 50, 2, 0.5)
    b = antipodal_candidates(s, np.random.default_rng(11), 50, 2, 0.5)
    c = antipodal_candidates(s, np.random.default_rng(12), 50, 2, 0.5)
    np.testing.assert_array_equal(a.points, b.points)
    assert not np.allclose(a.points, c.points)


def test_antipodal_sampling_stops_at_max_draws():
    # on an ellipsoid only points near the ends of its axes are antipodal at a tiny mu
    s = sampling_surface(Ellipsoid((0.03, 0.05, 0.08)))
    c = antipodal_candidates(s, np.random.default_rng(0), 100, 2, 1e-3, max_draws=150)
    assert c.draws == 150 and c.n < 100
    assert c.rejected_antipodal == 150 - c.n
    # a box's normals meet the opposite face head-on: every draw is antipodal
    b = antipodal_candidates(sampling_surface(Box((0.1, 0.1, 0.1))), np.random.default_rng(0), 100, 2, 1e-3)
    assert b.n == 100 and b.draws == 100


def test_antipodal_needs_friction_and_two_fingers():
    s = sampling_surface(Sphere(0.05))
    with pytest.raises(ValueError, match="friction"):
        antipodal_candidates(s, np.random.default_rng(0), 10, 2, 0.0)
    with pytest.raises(ValueError, match="two contacts"):
        antipodal_candidates(s, np.random.default_rng(0), 10, 1, 0.5)


def test_planar_bodies_cannot_be_sampled():
    with pytest.raises(ValueError, match="spatial"):
        sampling_surface(Box((0.1, 0.1)))
