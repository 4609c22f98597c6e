"""Contact frames: the contract's tangent rule, one frame at a time and over rows."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.contact.frames import contact_frame, contact_tangents, unit

AXES = [[1, 0, 0], [0, -1, 0], [0, 0, 1], [1, 1, 0], [1, 1, 1], [-1, 0, 0], [0.6, 0.8, 0], [3, -4, 1e-17]]


def numpy_frame(normal) -> np.ndarray:
    """The rule written with numpy's own cross product (the frame every report was made with)."""
    n = unit(normal)
    e = np.zeros(3)
    e[int(np.argmin(np.abs(n)))] = 1.0
    t1 = unit(np.cross(e, n))
    return np.column_stack((t1, np.cross(n, t1), n))


def test_frames_are_bit_identical_to_numpys_cross_products():
    normals = list(np.random.default_rng(7).normal(size=(5000, 3))) + [np.asarray(a, float) for a in AXES]
    for v in normals:
        assert contact_frame(v).tobytes() == numpy_frame(v).tobytes(), v


@pytest.mark.parametrize("normal", AXES)
def test_frame_is_a_right_handed_rotation_with_z_on_the_normal(normal):
    R = contact_frame(normal)
    assert np.allclose(R.T @ R, np.eye(3), atol=1e-15)
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-15)
    assert np.allclose(R[:, 2], unit(normal), atol=0)


def test_rows_follow_the_same_rule():
    N = np.random.default_rng(8).normal(size=(200, 3))
    N /= np.linalg.norm(N, axis=1, keepdims=True)
    t1, t2 = contact_tangents(N)
    for i, n in enumerate(N):
        R = contact_frame(n)
        assert np.allclose(R[:, 0], t1[i], atol=1e-15) and np.allclose(R[:, 1], t2[i], atol=1e-15)


def test_a_zero_normal_is_refused():
    with pytest.raises(ValueError, match="non-zero"):
        contact_frame([0.0, 0.0, 0.0])
