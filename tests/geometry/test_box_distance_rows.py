"""A box's surface distance of a few points, in scalar arithmetic, is the array formula's, bit for bit."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.geometry.primitives import Box


def _by_arrays(box: Box, P: np.ndarray) -> np.ndarray:
    q = np.abs(P) - box.half
    return np.abs(np.linalg.norm(np.maximum(q, 0.0), axis=1) + np.minimum(np.max(q, axis=1), 0.0))


@pytest.mark.parametrize("extents", [(0.06, 0.06, 0.06), (1.0, 1e-3, 0.3), (0.06, 0.04)])
def test_few_points_give_the_array_formulas_bits(extents):
    box = Box(extents)
    rng = np.random.default_rng(12)
    h = np.asarray(box.half)
    d = len(extents)
    for _ in range(3000):
        k = int(rng.integers(1, 9))
        P = rng.uniform(-2, 2, size=(k, d)) * h
        on = rng.random((k, d)) < 0.4  # on a face, an edge or a corner, give or take rounding
        P[on] = (np.sign(P) * h * (1 + rng.choice([0.0, 1e-12, -1e-12, 1e-6], size=(k, d))))[on]
        P[rng.random((k, d)) < 0.05] *= -0.0
        assert box.surface_distance(P).tobytes() == _by_arrays(box, P).tobytes(), P


def test_many_or_non_finite_points_take_the_array_formula():
    box = Box((0.06, 0.06, 0.06))
    P = np.random.default_rng(1).uniform(-0.1, 0.1, size=(50, 3))
    assert box.surface_distance(P).tobytes() == _by_arrays(box, P).tobytes()
    bad = np.array([[np.nan, 0.0, 0.0], [np.inf, 0.0, 0.0]])
    with np.errstate(invalid="ignore"):
        assert box.surface_distance(bad).tobytes() == _by_arrays(box, bad).tobytes()
