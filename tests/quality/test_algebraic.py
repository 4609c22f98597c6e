"""Algebraic measures of the scaled grasp map and the analytic-centre quality."""
from __future__ import annotations

import numpy as np
import pytest
from quality_cases import antipodal_point, cube4, equator, planar_antipodal, random_closed, soft_box

from graspcli.closure import force_closure
from graspcli.quality import algebraic as al


@pytest.mark.parametrize("n", [3, 4, 6, 9])
def test_equator_closed_forms(n):
    # Σ G_i G_iᵀ = diag(n I₃, n·diag(½, ½, 1)) with λ = r: σ² ∈ {n, n/2}
    s = equator(n)
    assert al.min_singular(s) == pytest.approx(np.sqrt(n / 2), rel=1e-12)
    assert al.isotropy(s) == pytest.approx(np.sqrt(0.5), rel=1e-12)
    assert al.ellipsoid_volume(s) == pytest.approx(n**3 / 2, rel=1e-12)
    assert al.psi(s) == pytest.approx(0.0, abs=1e-24)


def test_reference_values():
    s = cube4()
    assert al.min_singular(s) == pytest.approx(0.902671, abs=1e-6)
    assert al.isotropy(s) == pytest.approx(0.451335, abs=1e-6)
    assert al.psi(s) == pytest.approx(0.0, abs=1e-20)
    b = soft_box()
    assert al.min_singular(b) == pytest.approx(np.sqrt(2), rel=1e-12)
    assert al.isotropy(b) == pytest.approx(1.0, rel=1e-12)
    assert al.ellipsoid_volume(b) == pytest.approx(8.0, rel=1e-12)  # six singular values √2
    assert al.ellipsoid_volume(antipodal_point()) == 0.0  # rank 5


@pytest.mark.parametrize("stacked", [False, True])
def test_a_rank_deficient_grasp_has_exactly_zero_singular_measures(stacked):
    """Two antipodal point contacts off the axes (rank 5, as the closure certificate says): the SVD's roundoff
    gave min_singular 9.16e-33; values at or below the rank test's cut are 0 on both paths."""
    from graspcli.api import wrench_systems
    from graspcli.closure.force_closure import grasp_rank
    from graspcli.quality import QualityContext, evaluate
    from graspcli.quality.stack import evaluate_stack

    d = np.array([0.6, -0.48, 0.64])
    (s,) = wrench_systems([[0.05 * d, -0.05 * d]], [[-d, d]], mu=0.5)
    assert grasp_rank(s)[0] == 5
    names = ["min_singular", "isotropy", "ellipsoid_volume"]
    values = evaluate_stack(names, [QualityContext(s, 8)])[0] if stacked else evaluate(names, QualityContext(s, 8))
    assert values == {"min_singular": 0.0, "isotropy": 0.0, "ellipsoid_volume": 0.0}


def test_planar_singular_values():
    s = planar_antipodal(0.5)
    assert al.isotropy(s) == pytest.approx(1.0, rel=1e-12)
    assert al.min_singular(s) == pytest.approx(np.sqrt(2), rel=1e-12)
    assert al.ellipsoid_volume(s) == pytest.approx(2 * np.sqrt(2), rel=1e-12)


def test_analytic_center_value_and_gradient():
    rng = np.random.default_rng(0)
    for s in (cube4(), soft_box(), random_closed(rng, 3, "soft"), planar_antipodal(0.6)):
        x_int = force_closure(s).internal_force
        F = rng.normal(size=s.p)
        phi, x, nu = al.analytic_center_value(s, F, x_int)
        A = s.row_scale[:, None] * s.grasp_map
        assert np.linalg.norm(A @ x - F) <= 1e-9 * max(1.0, np.linalg.norm(F))  # residual of the constraint
        h = 1e-6
        fd = np.array([(al.analytic_center_value(s, F + h * e, x_int)[0] - al.analytic_center_value(s, F - h * e, x_int)[0]) / (2 * h) for e in np.eye(s.p)])
        assert np.allclose(fd, nu, atol=1e-6)


def test_analytic_center_optimality_single_contact_block():
    # at F = 0 with x_i = (0, 0, fn): tr P − log det P = Σ 2 fn − 2 log fn, minimised at fn = 1
    s = equator(4)
    phi, x, _ = al.analytic_center_value(s, np.zeros(6), force_closure(s).internal_force)
    assert phi == pytest.approx(4 * 2.0, abs=1e-9)
    assert np.allclose(x[s.normal_indices], 1.0, atol=1e-6)


def test_analytic_center_bound():
    s = cube4()
    x_int = force_closure(s).internal_force
    g = al.analytic_center_lb(s, x_int)
    # a lower bound on the max over the unit sphere: at least φ at any unit F
    rng = np.random.default_rng(1)
    for _ in range(10):
        F = rng.normal(size=6)
        F /= np.linalg.norm(F)
        assert g >= al.analytic_center_value(s, F, x_int)[0] - 1e-9
    assert al.analytic_center_lb(antipodal_point(), None) is None
    # a larger task set (A = I/4: radius 2) is harder
    assert al.analytic_center_lb(s, x_int, np.eye(6) / 4) > g
    # the seeded search is reproducible
    assert al.analytic_center_lb(s, x_int, seed=3) == al.analytic_center_lb(s, x_int, seed=3)


def test_analytic_center_rejects_soft_linear():
    with pytest.raises(ValueError, match="soft-linear"):
        al.analytic_center_value(soft_box("soft-linear"), np.zeros(6), np.zeros(8))
