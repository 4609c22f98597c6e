"""Capacity margins by hyperplane shifting against vertex enumeration of the zonotope (scipy ConvexHull)."""
from __future__ import annotations

import itertools

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from graspcli.cables.capacity import box_vertices, capacity_margin, facet_combinations, zonotope_facets


def hull_margin(A: np.ndarray, t_min: np.ndarray, t_max: np.ndarray, required: np.ndarray) -> float:
    """Independent capacity margin: every tension-box corner mapped by A, their convex hull's facets (Qhull)."""
    corners = np.array(list(itertools.product(*zip(t_min, t_max))))
    hull = ConvexHull(corners @ A.T)
    normals, offsets = hull.equations[:, :-1], hull.equations[:, -1]  # n·w + b ≤ 0 inside, n unit
    return float(np.min(-(required @ normals.T + offsets)))


def robot(rng, p: int, k: int):
    """A random robot whose available set contains its centre: structure matrices and bounds."""
    A = rng.normal(size=(p, k))
    t_min = rng.uniform(1.0, 5.0, k)
    t_max = t_min + rng.uniform(20.0, 60.0, k)
    return A, t_min, t_max


@pytest.mark.parametrize("p, k", [(3, 4), (3, 6), (6, 7), (6, 8), (6, 9)])
def test_margin_equals_vertex_enumeration_inside_and_outside(p, k):
    rng = np.random.default_rng(100 * p + k)
    N = 6
    As, lows, highs, reqs = [], [], [], []
    A, t_min, t_max = robot(rng, p, k)
    centre = A @ (0.5 * (t_min + t_max))
    for n in range(N):
        As.append(A + 0.05 * rng.normal(size=A.shape))
        # a small box around the centre (inside: positive margin) or shifted far out (negative)
        half = rng.uniform(0.5, 3.0, p)
        shift = 0.0 if n % 2 == 0 else rng.normal(size=p) * 80.0
        reqs.append(box_vertices(centre + shift - half, centre + shift + half))
    As = np.array(As)
    cm = capacity_margin(As, t_min, t_max, np.array(reqs))
    signs = set()
    for n in range(N):
        expect = hull_margin(As[n], t_min, t_max, reqs[n])
        assert cm.margin[n] == pytest.approx(expect, rel=1e-9, abs=1e-9 * np.sum(t_max - t_min))
        signs.add(np.sign(expect))
        assert cm.rank[n] == p
    assert signs == {1.0, -1.0}  # both sides of the boundary were checked


def test_limiting_facet_is_a_supporting_plane_attained_at_the_reported_wrench():
    rng = np.random.default_rng(3)
    A, t_min, t_max = robot(rng, 6, 8)
    req = box_vertices(np.full(6, -2.0), np.full(6, 2.0)) + A @ (0.5 * (t_min + t_max))
    cm = capacity_margin(A[None], t_min, t_max, req)
    n, off = cm.normal[0], cm.offset[0]
    assert np.linalg.norm(n) == pytest.approx(1.0)
    # the plane supports the zonotope: max over tensions of n·A t is the offset (a box LP: each t at a bound)
    best = np.sum(np.where(A.T @ n > 0, t_max, t_min) * (A.T @ n))
    assert best == pytest.approx(off, rel=1e-12)
    assert off - n @ req[cm.required_index[0]] == pytest.approx(cm.margin[0], rel=1e-12)


def test_margin_is_in_torque_scaled_coordinates_and_invariant_to_cable_order():
    rng = np.random.default_rng(5)
    A, t_min, t_max = robot(rng, 6, 8)
    req = A @ (0.5 * (t_min + t_max)) + rng.normal(size=(4, 6))
    perm = rng.permutation(8)
    a = capacity_margin(A[None], t_min, t_max, req).margin[0]
    b = capacity_margin(A[None][:, :, perm], t_min[perm], t_max[perm], req).margin[0]
    assert a == pytest.approx(b, rel=1e-12)
    # scaling every coordinate by c scales the margin by c (a distance)
    assert capacity_margin(3.0 * A[None], t_min, t_max, 3.0 * req).margin[0] == pytest.approx(3.0 * a, rel=1e-12)


def test_rank_deficient_available_set_has_no_margin():
    rng = np.random.default_rng(7)
    A = rng.normal(size=(3, 5))
    A[2] = A[0] + A[1]  # all wrenches in a plane of R^3
    cm = capacity_margin(A[None], np.ones(5), np.full(5, 10.0), np.zeros((1, 3)))
    assert cm.rank[0] == 2 and np.isnan(cm.margin[0]) and cm.required_index[0] == -1


def test_fewer_cables_than_facet_generators_have_no_margin():
    cm = capacity_margin(np.ones((2, 6, 4)), np.zeros(4), np.ones(4), np.zeros((1, 6)))
    assert np.isnan(cm.margin).all() and cm.required_index.tolist() == [-1, -1]


def test_facets_of_a_cube_zonotope():
    # generators e1, e2, e3: the cube; facet normals are ±e_i, one per pair of generators
    n, valid = zonotope_facets(np.eye(3)[None])
    assert valid.all() and n.shape == (1, 3, 3)
    np.testing.assert_allclose(np.abs(n[0]), np.eye(3)[::-1], atol=1e-15)
    assert facet_combinations(4, 3).tolist() == [[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3]]
    # dependent generators span no facet
    _, valid = zonotope_facets(np.array([[[1.0, 2.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0]]]))
    assert valid.tolist() == [[False, True, True]]


def test_box_vertices():
    v = box_vertices([0, -1, 2], [1, 1, 2])
    assert v.shape == (4, 3)
    assert {tuple(r) for r in v.tolist()} == {(0, -1, 2), (1, -1, 2), (0, 1, 2), (1, 1, 2)}
    assert box_vertices([1, 2], [1, 2]).tolist() == [[1, 2]]


def test_infinite_bounds_are_refused():
    with pytest.raises(ValueError, match="finite"):
        capacity_margin(np.ones((1, 3, 4)), np.zeros(4), np.full(4, np.inf), np.zeros((1, 3)))
