"""Rays with no direction (a zero or non-finite vector) hit nothing, quietly; the other rays are answered as alone."""
from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from graspcli.spec.meshes import load_mesh

MESHES = Path(__file__).resolve().parents[2] / "meshes"


@pytest.fixture(scope="module")
def mug():
    return load_mesh(MESHES / "mug.ply", 1.0)


def _engines(body):
    return ["triangle"] + (["embree"] if body.ray_engine("auto") == "embree" else [])


def test_rays_without_a_direction_hit_nothing_and_raise_no_warning(mug):
    rng = np.random.default_rng(3)
    o = rng.normal(scale=0.01, size=(6, 3)) + mug.centroid
    d = rng.normal(size=(6, 3))
    d[1] = 0.0
    d[4] = [np.nan, 0.0, 1.0]
    good = np.array([0, 2, 3, 5])
    for engine in _engines(mug):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            hit, q, f = mug.first_hits(o, d, engine=engine)
        assert not hit[1] and not hit[4] and np.all(np.isnan(q[[1, 4]])) and np.all(f[[1, 4]] == -1)
        hit_g, q_g, f_g = mug.first_hits(o[good], d[good], engine=engine)
        assert hit_g.any()
        np.testing.assert_array_equal(hit[good], hit_g)
        np.testing.assert_array_equal(q[good], q_g)
        np.testing.assert_array_equal(f[good], f_g)


def test_only_rays_without_a_direction(mug):
    for engine in _engines(mug):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            hit, q, f = mug.first_hits(np.zeros((2, 3)), np.zeros((2, 3)), engine=engine)
        assert not hit.any() and np.isnan(q).all() and (f == -1).all()
