"""Task-oriented measures: ellipsoid and polytope task sets, the external-wrench margin."""
from __future__ import annotations

import numpy as np
import pytest
from quality_cases import cube4, planar_antipodal, random_closed

from graspcli.quality import task, wrench_space as ws


def test_unit_ball_task_is_epsilon():
    rng = np.random.default_rng(0)
    for s in (cube4(), random_closed(rng, 4), planar_antipodal(0.5)):
        assert task.task_scale(s, 8, "l1") == pytest.approx(ws.epsilon_l1(s, 8), abs=1e-12)
        assert task.task_scale(s, 8, "linf") == pytest.approx(ws.epsilon_linf(s, 8), abs=1e-12)


def test_ellipsoid_scaling():
    s = cube4()
    e = ws.epsilon_l1(s, 8)
    # Fᵀ(cI)F ≤ 1 is the ball of radius 1/√c: t = ε·√c
    assert task.task_scale(s, 8, "l1", task_matrix=4 * np.eye(6)) == pytest.approx(2 * e, rel=1e-10)


def test_ellipsoid_matches_facet_formula():
    # t = min over facets b_f / sqrt(n_fᵀ A⁻¹ n_f) on the full hull
    from scipy.spatial import ConvexHull

    rng = np.random.default_rng(1)
    s = random_closed(rng, 4)
    L = rng.normal(size=(6, 6))
    A = L @ L.T + 0.5 * np.eye(6)
    H = ConvexHull(ws.primitive_wrenches(s, 8))
    n, b = H.equations[:, :-1], -H.equations[:, -1]
    want = float(np.min(b / np.sqrt(np.einsum("fi,ij,fj->f", n, np.linalg.inv(A), n))))
    assert task.task_scale(s, 8, "l1", task_matrix=A) == pytest.approx(want, rel=1e-9)


def test_polytope_task():
    s = cube4()
    e = ws.epsilon_l1(s, 8)
    # the cross-polytope ±e_i (scaled wrenches) sits inside the unit ball: t ≥ ε; and t·e_i must be resisted
    W = np.vstack((np.eye(6), -np.eye(6))) / s.row_scale[None, :]  # given in [N, N·m]
    t = task.task_scale(s, 8, "l1", task_wrenches=W)
    assert t >= e - 1e-9
    # a single wrench along the weakest direction gives ε back
    from graspcli.quality.expanding_polytope import boundary_distance, finite_support

    P = ws.primitive_wrenches(s, 8)
    d = boundary_distance(finite_support(P), P, tol=1e-12).direction
    t1 = task.task_scale(s, 8, "l1", task_wrenches=(-d / s.row_scale)[None, :])
    assert t1 == pytest.approx(e, rel=1e-7)
    assert task.task_scale(s, 8, "linf", task_wrenches=W) >= t - 1e-9


def test_external_margin_cube():
    # the load is a pure vertical force held by friction alone: μ per unit normal force
    s = cube4()
    assert task.external_margin(s, 8, "l1") == pytest.approx(0.3, abs=1e-7)
    assert task.external_margin(s, 8, "linf") == pytest.approx(1.2, abs=1e-6)
    assert task.external_margin(s, 8, "l1") >= ws.epsilon_l1(s, 8)
    with pytest.raises(ValueError, match="zero"):
        task.external_margin(cube4(load=False), 8, "l1")


def test_external_margin_planar():
    s = planar_antipodal(0.5)  # a vertical load held by friction on two contacts
    assert task.external_margin(s, 8, "l1") == pytest.approx(0.5, abs=1e-7)
    assert task.external_margin(s, 8, "linf") == pytest.approx(1.0, abs=1e-7)
