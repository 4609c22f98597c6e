"""Support polygons and the static stability margin: analytic cases and properties."""
from __future__ import annotations

import math

import numpy as np
import pytest

from graspcli.geometry.support import convex_hull_2d, polygon_margin, support_polygon

DOWN = [0.0, 0.0, -9.81]


def brute_margin(q, pts):
    """Signed distance to the hull of pts by brute force: half-planes of every pair of points."""
    pts = np.asarray(pts, float)
    n = len(pts)
    inside = math.inf
    for i in range(n):
        for j in range(n):
            if i == j:
                continue
            a, b = pts[i], pts[j]
            e = b - a
            if np.linalg.norm(e) == 0:
                continue
            side = (e[0] * (pts[:, 1] - a[1]) - e[1] * (pts[:, 0] - a[0]))
            if np.all(side >= -1e-12):  # a hull edge: every point on its left
                d = (e[0] * (q[1] - a[1]) - e[1] * (q[0] - a[0])) / np.linalg.norm(e)
                inside = min(inside, d)
    if inside >= 0:
        return inside

    def seg(q, a, b):
        ab = b - a
        s = np.clip((q - a) @ ab / (ab @ ab), 0, 1)
        return np.linalg.norm(q - a - s * ab)

    hull = convex_hull_2d(pts)
    return -min(seg(q, pts[hull[k]], pts[hull[(k + 1) % len(hull)]]) for k in range(len(hull)))


def test_rectangle_centre_and_offsets():
    feet = [[0.2, 0.15, 0], [0.2, -0.15, 0], [-0.2, 0.15, 0], [-0.2, -0.15, 0]]
    assert support_polygon(feet, [0, 0, 0.3], DOWN).margin == pytest.approx(0.15)
    assert support_polygon(feet, [0.15, 0, 0.3], DOWN).margin == pytest.approx(0.05)
    assert support_polygon(feet, [0.35, 0, 0.3], DOWN).margin == pytest.approx(-0.15)
    corner = support_polygon(feet, [0.23, 0.19, 0.3], DOWN).margin
    assert corner == pytest.approx(-0.05)  # distance to the corner (0.2, 0.15): 3-4-5


def test_hull_is_counter_clockwise_from_the_lowest_foot():
    feet = [[0.2, 0.15, 0], [0.2, -0.15, 0], [-0.2, 0.15, 0], [-0.2, -0.15, 0], [0.0, 0.0, 0]]
    sp = support_polygon(feet, [0, 0, 0.3], DOWN)
    assert sp.vertices[0] == 0 and sorted(sp.vertices) == [0, 1, 2, 3]
    P = sp.projected_feet[list(sp.vertices)]
    area = 0.5 * sum(P[i, 0] * P[(i + 1) % 4, 1] - P[(i + 1) % 4, 0] * P[i, 1] for i in range(4))
    # counter-clockwise seen against gravity: positive area in the (t1, t2) basis of the up normal
    assert area == pytest.approx(0.4 * 0.3)


def test_collinear_feet_have_no_interior():
    feet = [[-0.2, 0, 0], [0.0, 0, 0], [0.2, 0, 0]]
    on = support_polygon(feet, [0.1, 0, 0.3], DOWN)
    assert len(on.vertices) == 2 and not on.has_interior
    assert on.margin == pytest.approx(0.0, abs=1e-12)
    assert support_polygon(feet, [0.1, 0.05, 0.3], DOWN).margin == pytest.approx(-0.05)
    assert support_polygon([[0.1, 0.2, 0.0]], [0.1, 0.2, 1.0], DOWN).margin == pytest.approx(0.0)


def test_projection_is_along_gravity_not_the_vertical():
    # tilting gravity by 45 degrees about y shifts the COM's projection by its height
    feet = [[0.5, 0.5, 0], [0.5, -0.5, 0], [-0.5, 0.5, 0], [-0.5, -0.5, 0]]
    g = [9.81 / math.sqrt(2), 0.0, -9.81 / math.sqrt(2)]
    sp = support_polygon(feet, [0.0, 0.0, 0.3], g)
    # the COM projects to x = 0.3 on the ground; measured in the tilted plane the
    # distance to the edge x = 0.5 shrinks by cos 45
    assert sp.margin == pytest.approx(0.2 / math.sqrt(2))


def test_planar_interval_margin():
    g = [0.0, -9.81]
    assert support_polygon([[-0.1, 0], [0.2, 0]], [0.0, 1.0], g).margin == pytest.approx(0.1)
    assert support_polygon([[-0.1, 0], [0.2, 0]], [0.3, 1.0], g).margin == pytest.approx(-0.1)


def test_margin_matches_brute_force_and_is_invariant():
    rng = np.random.default_rng(3)
    for _ in range(200):
        k = int(rng.integers(1, 8))
        pts = rng.uniform(-1, 1, size=(k, 2))
        q = rng.uniform(-1.5, 1.5, size=2)
        hull = convex_hull_2d(pts)
        got = polygon_margin(q, pts[hull])
        if len(hull) >= 3:
            assert got == pytest.approx(brute_margin(q, pts), abs=1e-12)
        # every point lies in (or on) the hull
        if len(hull) >= 3:
            assert all(polygon_margin(p, pts[hull]) >= -1e-12 for p in pts)
        # rotating the stance about gravity and shifting it changes nothing
        a = rng.uniform(0, 2 * np.pi)
        R = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
        feet = np.column_stack((pts, rng.uniform(-0.1, 0.1, k)))
        com = np.array([*q, 0.5])
        t = rng.uniform(-3, 3, 3)
        m1 = support_polygon(feet, com, DOWN).margin
        m2 = support_polygon(feet @ R.T + t, R @ com + t, DOWN).margin
        assert m2 == pytest.approx(m1, abs=1e-12)
