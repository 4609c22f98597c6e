"""The scalar candidate inward normals (the screen's) are the array path's, number for number."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.geometry.normals import inward_normal_candidate_lists, inward_normal_candidates
from graspcli.geometry.primitives import Box, Cylinder, Ellipsoid, Sphere


def _points_near(body, rng: np.random.Generator, tol: float) -> np.ndarray:
    """Points on faces, edges and corners (off by up to a few tolerances), inside, and outside the body."""
    if isinstance(body, Box):
        h = np.asarray(body.half)
        signs = rng.choice([-1.0, 1.0], size=(3000, 3))
        P = rng.uniform(-1, 1, size=(3000, 3)) * h
        for j in range(3000):  # 1, 2 or 3 coordinates on their faces
            on = rng.choice(3, size=rng.integers(1, 4), replace=False)
            P[j, on] = signs[j, on] * (h[on] + rng.choice([0.0, 1.0, -1.0, 3.0]) * tol * rng.uniform(0, 1.5, size=on.size))
        return np.vstack((P, rng.uniform(-2, 2, size=(500, 3)) * h, h, -h, 0 * h))
    return rng.uniform(-0.1, 0.1, size=(500, 3))


@pytest.mark.parametrize("body", [Box((0.06, 0.04, 0.02)), Box((1.0, 1e-3, 0.3)), Cylinder(0.03, 0.08), Sphere(0.05),
                                  Ellipsoid((0.03, 0.02, 0.05))])
def test_candidate_lists_are_the_candidate_arrays(body):
    rng = np.random.default_rng(11)
    tol = 1e-6
    P = _points_near(body, rng, tol)
    arrays = inward_normal_candidates(body, P, tol)
    lists = inward_normal_candidate_lists(body, P.tolist(), tol)
    assert len(lists) == len(arrays)
    for p, got, expected in zip(P, lists, arrays):
        assert got == [np.asarray(c, dtype=float).tolist() for c in expected], p
        assert all(type(x) is float for c in got for x in c)


def test_a_body_without_candidates_has_no_lists():
    assert inward_normal_candidate_lists(object(), [[0.0, 0.0, 0.0]], 1e-6) is None
