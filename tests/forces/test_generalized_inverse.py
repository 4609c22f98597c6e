"""internal_scaling: x = G⁺F + λ x_N with the smallest admissible λ (seed 004)."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.contact.cones import cone_depth
from graspcli.forces import build_force_program, solve

from gfo_problems import cube_four_point, grasps


def depths(sysm, x):
    return np.array([cone_depth(c, xi) for c, xi in zip(sysm.contacts, sysm.blocks(x))])


def test_cube_lambda_is_the_smallest_admissible_multiple():
    sysm = cube_four_point()
    prog = build_force_program(sysm, "internal_scaling")
    sol = solve(prog)
    assert sol.status == "optimal" and sol.method == "generalized_inverse"
    xn = np.array(sol.extra["internal_force"])
    x0 = np.array(sol.extra["particular_solution"])
    lam = sol.extra["lambda"]
    assert np.allclose(sysm.grasp_map @ xn, 0, atol=1e-12) and np.mean(xn[sysm.normal_indices]) == pytest.approx(1)
    assert np.allclose(x0, np.linalg.pinv(sysm.grasp_map) @ -sysm.external_wrench, atol=1e-12)
    assert np.min(depths(sysm, sol.x)) >= 0 and np.min(depths(sysm, sol.x)) < 1e-12  # one contact binds
    assert np.min(depths(sysm, x0 + (lam - 1e-9) * xn)) < 0
    assert sol.value == pytest.approx(lam, rel=1e-12) and sol.residual < 1e-12
    # symmetric cube: G⁺F puts m g/4 tangentially on each finger, so λ = (m g / 4) / mu / mean fn(x_N)
    assert lam == pytest.approx(0.3 * 9.81 / 4 / 0.3 / np.max(xn[sysm.normal_indices]), rel=1e-9)


def test_random_grasps_never_beat_min_normal_sum():
    for sysm in grasps(61, 5, 4, "soft"):
        sol = solve(build_force_program(sysm, "internal_scaling"))
        assert sol.status == "optimal"
        assert np.min(depths(sysm, sol.x)) >= 0
        best = solve(build_force_program(sysm, "min_normal_sum"))
        assert np.sum(sol.x[sysm.normal_indices]) >= best.value - 1e-9


def test_bounds_limit_lambda():
    sysm = cube_four_point()
    free = solve(build_force_program(sysm, "internal_scaling"))
    fn = free.x[sysm.normal_indices]
    floor = float(np.max(fn)) + 1.0
    bounded = solve(build_force_program(sysm, "internal_scaling", fn_min=floor))
    assert bounded.status == "optimal" and np.min(bounded.x[sysm.normal_indices]) >= floor - 1e-9
    assert bounded.extra["binding"].endswith(f">= {floor:g}")
    capped = solve(build_force_program(sysm, "internal_scaling", fn_max=float(np.min(fn)) - 0.5))
    assert capped.status in ("infeasible", "failed")
