"""Fingertip collision with python-fcl, checked against independent distance queries."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh

from graspcli.geometry.primitives import Box, Ellipsoid
from graspcli.sampling import sampling_surface, surface_candidates
from graspcli.sampling.collision import FingertipChecker, fingertip_centres
from graspcli.spec.meshes import load_mesh
from graspcli.tol import FINGER_CLEARANCE_RTOL

MESHES = Path(__file__).resolve().parents[2] / "meshes"


@pytest.fixture(scope="module")
def bracket():
    return load_mesh(MESHES / "bracket_mm.stl", 0.001)


def _clearance(body, centres):
    """Signed clearance of points from a mesh (positive outside), by trimesh's own proximity query."""
    sd = trimesh.proximity.signed_distance(body.mesh, centres)  # trimesh: positive inside
    return -sd


def test_verdicts_agree_with_an_independent_distance_query(bracket):
    """On a non-convex bracket: free ⇔ every fingertip centre is at least r from the surface and outside."""
    r = 0.006
    surf = sampling_surface(bracket)
    cands = surface_candidates(surf, np.random.default_rng(0), 400, 1)
    checker = FingertipChecker(surf.collision_geometry(), r)
    free = checker.collision_free(cands.points, cands.tip_normals)
    clear = _clearance(bracket, fingertip_centres(cands.points, cands.normals, r).reshape(-1, 3))
    band = 2 * FINGER_CLEARANCE_RTOL * r
    assert np.all(clear[free] >= r - band)  # kept fingertips are clear of the object
    assert np.all(clear[~free] < r)  # rejected ones really penetrate
    assert 0 < np.count_nonzero(~free) < len(free)  # the inner corner and holes reject some, not all


def test_fingertips_collide_with_each_other():
    surf = sampling_surface(Box((0.1, 0.1, 0.1)))
    checker = FingertipChecker(surf.collision_geometry(), 0.01)
    n = np.array([0.0, 0.0, -1.0])
    pts = np.array([[[0.0, 0.0, 0.05], [0.015, 0.0, 0.05]], [[0.0, 0.0, 0.05], [0.025, 0.0, 0.05]]])
    nrm = np.broadcast_to(n, pts.shape)
    np.testing.assert_array_equal(checker.collision_free(pts, nrm), [False, True])


def test_convex_object_never_blocks_a_tangent_fingertip():
    surf = sampling_surface(Ellipsoid((0.03, 0.05, 0.08)))
    cands = surface_candidates(surf, np.random.default_rng(2), 200, 1)
    checker = FingertipChecker(surf.collision_geometry(), 0.01)
    assert checker.collision_free(cands.points, cands.tip_normals).all()
    # a fingertip pushed into the object collides
    inside = fingertip_centres(cands.points[:, 0], cands.normals[:, 0], -0.002)
    assert checker.hits_object(inside).all()


def test_mug_inside_fingertip_too_big_for_the_cavity():
    body = load_mesh(MESHES / "mug.ply", 1.0)
    surf = sampling_surface(body)
    # a contact on the inner wall, normal pointing into the wall (outwards from the axis)
    p = np.array([[[0.035, 0.0, 0.05]]])
    n = np.array([[[1.0, 0.0, 0.0]]])
    assert FingertipChecker(surf.collision_geometry(), 0.01).collision_free(p, n)[0]
    assert not FingertipChecker(surf.collision_geometry(), 0.04).collision_free(p, n)[0]  # wider than the cup


def test_point_fingers_never_collide():
    surf = sampling_surface(Box((0.1, 0.1, 0.1)))
    pts = np.zeros((3, 2, 3))
    assert FingertipChecker(surf.collision_geometry(), 0.0).collision_free(pts, pts + [0, 0, 1]).all()
