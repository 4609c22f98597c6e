"""Rectangular surface contacts: corners, frames, net wrench, CoP, and Caron et al.'s closed-form CWC."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.contact.models import Contact, ContactModel
from graspcli.contact.patch import (caron_cwc, corner_offsets, cop_use, expand_patches, patch_corners, patch_frame,
                                    patch_wrench, yaw_limits)

SIZE = (0.22, 0.10)
MU = 0.7


def _cone_forces(rng, mu: float, n: int = 4) -> np.ndarray:
    """n random forces [ft1, ft2, fn] inside the circular cone of friction mu."""
    fn = rng.uniform(0.0, 10.0, n)
    ang = rng.uniform(0, 2 * np.pi, n)
    r = mu * fn * np.sqrt(rng.uniform(0, 1, n))
    return np.column_stack((r * np.cos(ang), r * np.sin(ang), fn))


def test_frame_follows_the_edge_projected_on_the_tangent_plane():
    n = np.array([0.0, 0.3, 1.0]) / np.linalg.norm([0.0, 0.3, 1.0])
    R = patch_frame(n, [1.0, 0.0, 0.5])
    assert np.allclose(R.T @ R, np.eye(3)) and np.linalg.det(R) > 0
    assert np.allclose(R[:, 2], n)
    t = np.array([1.0, 0.0, 0.5]) - (np.array([1.0, 0.0, 0.5]) @ n) * n
    assert np.allclose(R[:, 0], t / np.linalg.norm(t))
    with pytest.raises(ValueError, match="parallel"):
        patch_frame([0, 0, 1], [0, 0, 2])


def test_corners_are_the_rectangle_counter_clockwise():
    R = patch_frame([0, 0, 1], [1, 0, 0])
    c = Contact([0.1, 0.2, 0.0], [0, 0, 1], "patch", MU, frame=R, name="L", size=SIZE)
    corners = patch_corners(c)
    assert [k.name for k in corners] == ["L.c1", "L.c2", "L.c3", "L.c4"]
    P = np.array([k.position for k in corners])
    assert np.allclose(P[:, :2] - [0.1, 0.2], [[0.11, 0.05], [-0.11, 0.05], [-0.11, -0.05], [0.11, -0.05]])
    assert all(k.model is ContactModel.POINT and k.mu == MU and np.array_equal(k.frame, R) for k in corners)
    expanded, groups = expand_patches((Contact([0, 0, 0], [0, 0, 1]), c))
    assert len(expanded) == 5 and groups == ((1, 1),)


def test_patch_needs_a_size_and_only_a_patch_has_one():
    with pytest.raises(ValueError, match="size"):
        Contact([0, 0, 0], [0, 0, 1], "patch", 0.5)
    with pytest.raises(ValueError, match="only a 'patch'"):
        Contact([0, 0, 0], [0, 0, 1], "point", 0.5, size=(0.1, 0.1))
    with pytest.raises(ValueError, match="spatial"):
        Contact([0, 0], [0, 1], "patch", 0.5, size=(0.1, 0.1))


def test_net_wrench_cop_and_yaw_moment_in_closed_form():
    rng = np.random.default_rng(0)
    F = _cone_forces(rng, MU)
    pw = patch_wrench(SIZE, F)
    uv = corner_offsets(SIZE)
    r = np.column_stack((uv, np.zeros(4)))
    assert np.allclose(pw.force, F.sum(0))
    assert np.allclose(pw.moment, np.cross(r, F).sum(0))
    # at the CoP the tangential moment vanishes and the yaw moment is all that is left
    c = np.array([pw.cop[0], pw.cop[1], 0.0])
    about_cop = np.cross(r - c, F).sum(0)
    assert np.allclose(about_cop[:2], 0.0, atol=1e-12)
    assert about_cop[2] == pytest.approx(pw.yaw_moment)
    # the CoP is the fn-weighted mean of the corners, so inside the rectangle
    assert np.allclose(pw.cop, (F[:, 2] @ uv) / F[:, 2].sum())
    assert cop_use(SIZE, pw.cop) <= 1.0


def test_caron_conditions_hold_for_every_exact_cone_combination_and_are_tight():
    rng = np.random.default_rng(1)
    for _ in range(200):
        F = _cone_forces(rng, MU)
        slacks = caron_cwc(SIZE, MU, patch_wrench(SIZE, F).wrench)
        assert min(slacks.values()) >= -1e-12
    # one corner pushing alone on its pyramid's edge sits on the CWC's boundary
    F = np.zeros((4, 3))
    F[0] = [MU * 2.0, 0.0, 2.0]
    slacks = caron_cwc(SIZE, MU, patch_wrench(SIZE, F).wrench)
    assert min(slacks.values()) == pytest.approx(0.0, abs=1e-12)


def test_caron_conditions_refuse_a_cop_outside_the_rectangle():
    w = np.array([0.0, 0.0, 10.0, 0.0, -10.0 * 0.12, 0.0])  # CoP at u = 0.12 > a/2 = 0.11
    assert caron_cwc(SIZE, MU, w)["tau_y"] < 0


def test_yaw_limits_bracket_every_sampled_yaw_and_lie_within_caron_bounds():
    rng = np.random.default_rng(2)
    F = _cone_forces(rng, MU)
    pw = patch_wrench(SIZE, F)
    lo, hi = yaw_limits(SIZE, MU, pw.force, pw.moment)
    assert lo - 1e-8 <= pw.moment[2] <= hi + 1e-8
    fx, fy, fz, tx, ty, _ = pw.wrench
    X, Y = SIZE[0] / 2, SIZE[1] / 2
    tmin = -MU * (X + Y) * fz + abs(Y * fx - MU * tx) + abs(X * fy - MU * ty)
    tmax = MU * (X + Y) * fz - abs(Y * fx + MU * tx) - abs(X * fy + MU * ty)
    assert tmin - 1e-8 <= lo <= hi <= tmax + 1e-8  # the exact cones are inside the pyramids
