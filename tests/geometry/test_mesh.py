"""Mesh queries used by sampling: samples on the surface, inward normals, ray engines agree."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from graspcli.spec.meshes import load_mesh

MESHES = Path(__file__).resolve().parents[2] / "meshes"


@pytest.fixture(scope="module")
def mug():
    return load_mesh(MESHES / "mug.ply", 1.0)


def test_samples_lie_on_the_surface_and_are_reproducible(mug):
    p, f = mug.sample_surface(np.random.default_rng(1), 500)
    q, d, face = mug.nearest_faces(p)
    assert d.max() <= 1e-9 * mug.diagonal
    p2, f2 = mug.sample_surface(np.random.default_rng(1), 500)
    np.testing.assert_array_equal(p, p2)
    np.testing.assert_array_equal(f, f2)


def test_area_weighting(mug):
    """Faces are hit in proportion to their area: compare the split between the two halves of the face list."""
    p, f = mug.sample_surface(np.random.default_rng(2), 40000)
    area = mug.mesh.area_faces
    half = len(area) // 2
    want = area[:half].sum() / area.sum()
    got = np.mean(f < half)
    assert abs(got - want) < 4 * np.sqrt(want * (1 - want) / len(f))


def test_inward_normals_point_inside(mug):
    p, f = mug.sample_surface(np.random.default_rng(3), 300)
    for smooth in (False, True):
        n = mug.inward_normals(f, p, smooth=smooth)
        np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0, atol=1e-12)
        assert np.mean(mug.contains(p + 1e-4 * n)) > 0.97  # edges of thin walls may differ
    np.testing.assert_allclose(mug.inward_normals(f), -mug.mesh.face_normals[f])


def test_embree_and_fallback_intersector_agree():
    body = load_mesh(MESHES / "torus.off", 1.0)
    rng = np.random.default_rng(4)
    p, f = body.sample_surface(rng, 60)
    n = body.inward_normals(f)
    o = p + 1e-6 * n
    hit_e, q_e, f_e = body.first_hits(o, n, engine="embree")
    hit_t, q_t, f_t = body.first_hits(o, n, engine="triangle")
    np.testing.assert_array_equal(hit_e, hit_t)
    np.testing.assert_allclose(q_e[hit_e], q_t[hit_t], atol=1e-7)
    assert hit_e.all()  # from inside a closed surface every ray leaves it
    assert body.intersector("auto") is body.intersector("embree")
    with pytest.raises(ValueError, match="unknown ray engine"):
        body.intersector("optix")


def test_first_hits_without_hits_are_nan():
    body = load_mesh(MESHES / "box.stl", 1.0)
    hit, q, f = body.first_hits([[1.0, 1.0, 1.0]], [[1.0, 0.0, 0.0]])
    assert not hit[0] and f[0] == -1 and np.isnan(q).all()


def test_smoothed_normals_follow_the_true_cylinder_and_keep_the_rims_sharp():
    body = load_mesh(MESHES / "cylinder.obj", 1.0)
    p, f = body.sample_surface(np.random.default_rng(6), 2000)
    smooth = body.inward_normals(f, p, smooth=True)
    flat = body.inward_normals(f)
    side = np.abs(flat[:, 2]) < 0.5
    true = -np.c_[p[side, :2], np.zeros(side.sum())]
    true /= np.linalg.norm(true, axis=1, keepdims=True)
    err_smooth = np.arccos(np.clip(np.einsum("ij,ij->i", smooth[side], true), -1, 1))
    err_flat = np.arccos(np.clip(np.einsum("ij,ij->i", flat[side], true), -1, 1))
    assert err_smooth.max() < 0.2 * err_flat.max()  # 64 sides: faces are off by up to 2.8°
    np.testing.assert_allclose(np.abs(smooth[~side, 2]), 1.0, atol=1e-12)  # caps untouched by the rim
