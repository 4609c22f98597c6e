"""Joint-torque limits in the LMI objectives and their dynamic selection."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.closure.certificates import verify_farkas_wrench
from graspcli.forces import build_force_program, solve
from graspcli.forces.limits import joint_torque_limits, joint_torques

from gfo_problems import cube_four_point, relative_gap

METHODS = ("newton", "interior_point", "dikin", "gradient_flow")
#: τ = Jᵀ f with J = [e_y e_z]: the finger's two joints carry the contact force's y and z parts
JAC = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])


def limited(objective, hi_z, band=None, fingers=(0, 1, 2, 3)):
    sysm = cube_four_point()
    jac = {i: JAC for i in fingers}
    lim = {i: [[-20.0, 20.0], [-hi_z, hi_z]] for i in fingers}
    A, b, labels = joint_torque_limits(sysm, jac, lim)
    prog = build_force_program(sysm, objective, ineq_A=A, ineq_b=b, ineq_labels=labels, ineq_band=band)
    return sysm, jac, lim, prog


@pytest.mark.parametrize("objective", ["analytic_center", "barrier"])
def test_torque_limited_solutions_never_exceed_a_limit_and_methods_agree(objective):
    # m g = 2.943 N shared by four fingers: 0.74 N each leaves 0.017 N of room in all
    for hi_z, methods in ((0.9, METHODS), (0.78, METHODS), (0.74, METHODS)):
        sysm, jac, lim, prog = limited(objective, hi_z)
        sols = [solve(prog, m) for m in methods]
        assert all(s.status == "optimal" for s in sols), [s.message for s in sols]
        assert max(relative_gap(s.value, sols[0].value) for s in sols) < 1e-8
        for s in sols:
            tau = joint_torques(sysm, jac, s.x)
            for i, t in tau.items():
                assert np.all(t < np.array(lim[i])[:, 1]) and np.all(t > np.array(lim[i])[:, 0])
            assert np.all(prog.ineq_A @ s.x < prog.ineq_b)


def test_tight_torque_limits_are_infeasible_with_a_certificate():
    # the four fingers share m g = 2.943 N vertically: 0.7 N each cannot carry it
    sysm, jac, lim, prog = limited("barrier", 0.7)
    sol = solve(prog, "newton")
    assert sol.status == "infeasible"
    nu = np.array(sol.extra["limit_multipliers"])
    chk = verify_farkas_wrench(sysm, sol.certificate, prog.fn_min, prog.fn_max, prog.ineq_A, prog.ineq_b, nu)
    assert chk.ok and chk.value > 0


@pytest.mark.parametrize("objective", ["analytic_center", "barrier"])
def test_dynamic_selection_gives_the_optimum_of_keeping_every_limit(objective):
    band = 0.2  # rows act within 0.2 N·m of their limit
    sysm, jac, lim, prog = limited(objective, 0.8, band=band)
    full = solve(prog, "newton")
    assert full.status == "optimal"
    active = full.extra["active_limits"]
    assert 0 < len(active) < prog.ineq_A.shape[0]  # some rows are selected, most are not
    # the program that keeps only the active rows has the same optimum ...
    keep = [j for j, lab in enumerate(prog.ineq_labels) if lab in active]
    sub = build_force_program(sysm, objective, ineq_A=prog.ineq_A[keep], ineq_b=prog.ineq_b[keep],
                              ineq_labels=tuple(prog.ineq_labels[j] for j in keep), ineq_band=band)
    part = solve(sub, "newton")
    assert relative_gap(part.value, full.value) < 1e-12 and np.allclose(part.x, full.x, atol=1e-9)
    # ... and every method, evaluating all rows or not, finds it
    for m in METHODS:
        assert relative_gap(solve(prog, m).value, full.value) < 1e-8
    # while a band wide enough to activate every row changes the optimum
    wide = solve(limited(objective, 0.8, band=100.0)[3], "newton")
    assert len(wide.extra["active_limits"]) == prog.ineq_A.shape[0]
    assert relative_gap(wide.value, full.value) > 1e-6


def test_banded_rows_are_zero_beyond_the_band_and_smooth_at_it():
    from graspcli.forces.lmi.model import band_value

    for kind in ("log", "inv"):
        d = 0.3
        assert band_value(0.3, d, kind) == 0.0 and band_value(1.0, d, kind) == 0.0
        h = 1e-5
        left = [band_value(d - k * h, d, kind) for k in (1, 2)]
        assert abs(left[0]) < 1e-12 and abs(left[1] - 4 * left[0]) < 1e-9  # value and slope vanish at δ
        assert band_value(0.01, d, kind) > band_value(0.1, d, kind) > 0
