"""Force distribution with clarabel: objectives, bounds, limits, infeasibility certificates."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.closure.certificates import farkas_margin, verify_farkas_wrench
from graspcli.contact import Contact
from graspcli.contact.cones import cone_depth
from graspcli.errors import SolverError
from graspcli.forces import build_force_program, forces_block, solve
from graspcli.forces.limits import joint_torque_limits, joint_torques
from graspcli.wrench import WrenchSystem

from conftest import box_contacts, sphere_grasp

G = np.array([0.0, 0.0, -9.81])


def loaded(contacts, mass, lam=0.05, extra=None):
    w = np.concatenate((mass * G, np.zeros(3)))
    if extra is not None:
        w = w + extra
    return WrenchSystem(tuple(contacts), w, np.zeros(3), lam)


def check_solution(program, sol):
    """Evidence of an optimal solution: balance, cones, bounds."""
    s = program.system
    assert sol.status == "optimal", sol.message
    assert sol.residual == pytest.approx(s.residual(sol.x))
    assert sol.residual <= 1e-9 * max(1.0, np.linalg.norm(s.external_wrench))
    fn = sol.x[s.normal_indices]
    scale = max(1.0, fn.max())
    for c, xi in zip(s.contacts, s.blocks(sol.x)):
        assert cone_depth(c, xi) >= -1e-7 * scale
    assert np.all(fn <= program.fn_max + 1e-7 * scale)
    assert np.all(fn >= program.fn_min - 1e-7 * scale)
    assert sol.value == pytest.approx(program.value(sol.x))


def test_min_normal_sum_holds_the_weight_with_friction():
    """r-cube4-point: Σ fn = m g / μ when friction alone carries the weight."""
    s = loaded(box_contacts(mu=0.3), 0.3)
    prog = build_force_program(s, "min_normal_sum")
    sol = solve(prog)
    check_solution(prog, sol)
    assert sol.value == pytest.approx(0.3 * 9.81 / 0.3, rel=1e-9)


def test_min_max_normal_spreads_the_load():
    s = loaded(box_contacts(mu=0.3), 0.3)
    prog = build_force_program(s, "min_max_normal")
    sol = solve(prog)
    check_solution(prog, sol)
    # four equal contacts share Σ fn ≥ m g/μ: the largest is at least a quarter of it
    assert sol.value == pytest.approx(9.81 / 4, rel=1e-8)


def test_min_norm_on_a_symmetric_soft_grasp():
    """Two soft fingers holding 0.2 kg: each carries m g/2 tangentially; fn = m g/(2 μ)."""
    s = loaded([Contact([0, -0.05, 0], [0, 1, 0], "soft", 0.6, 0.01), Contact([0, 0.05, 0], [0, -1, 0], "soft", 0.6, 0.01)], 0.2)
    prog = build_force_program(s, "min_norm")
    sol = solve(prog)
    check_solution(prog, sol)
    t, fn = 0.2 * 9.81 / 2, 0.2 * 9.81 / 2 / 0.6
    assert sol.value == pytest.approx(2 * (t**2 + fn**2), rel=1e-8)


@pytest.mark.parametrize("objective", ["min_normal_sum", "min_max_normal", "min_norm"])
@pytest.mark.parametrize("model", ["point", "soft", "soft-linear"])
def test_random_feasible_grasps(rng, objective, model):
    for _ in range(6):
        s = sphere_grasp(rng, 4, model, mu=0.8)
        prog = build_force_program(s, objective)
        sol = solve(prog)
        if sol.status == "optimal":
            check_solution(prog, sol)
        else:
            assert sol.status == "infeasible"
            assert verify_farkas_wrench(s, sol.certificate).ok


def test_normal_force_bound_makes_it_infeasible_with_a_certificate():
    s = loaded([Contact([0, -0.05, 0], [0, 1, 0], "point", 0.6), Contact([0, 0.05, 0], [0, -1, 0], "point", 0.6)], 0.2)
    ok = build_force_program(s, "min_normal_sum", fn_max=2.0)
    check_solution(ok, solve(ok))
    bad = build_force_program(s, "min_normal_sum", fn_max=1.5)  # needs 1.635 N per finger
    sol = solve(bad)
    assert sol.status == "infeasible" and sol.value is None and sol.x is None
    assert np.linalg.norm(sol.certificate) == pytest.approx(1.0)
    chk = verify_farkas_wrench(s, sol.certificate, bad.fn_min, bad.fn_max)
    assert chk.ok and chk.value == pytest.approx(sol.certificate_margin)
    # the same wrench does not prove anything once the bound is lifted
    assert farkas_margin(s, sol.certificate, bad.fn_min, [2.0, 2.0]) < 0
    block = forces_block(s, sol)
    assert block["status"] == "infeasible" and "wrench" in block["certificate"]


def test_unbounded_infeasibility_certificate_is_the_contracts():
    """Frictionless pushes from below, all to one side of the COM: no balance; y·G_i x_i ≥ 0, y·w > 0."""
    cs = [Contact([0.05, 0, -0.05], [0, 0, 1], "frictionless"), Contact([0.06, 0, -0.05], [0, 0, 1], "frictionless"),
          Contact([0.05, 0.01, -0.05], [0, 0, 1], "frictionless")]
    s = loaded(cs, 1.0)
    sol = solve(build_force_program(s, "min_normal_sum"))
    assert sol.status == "infeasible"
    y = sol.certificate
    assert y @ s.external_wrench > 0
    assert np.all(s.grasp_map.T @ y >= -1e-10)  # frictionless: G_iᵀy ≥ 0 is the dual cone


def test_lower_bounds_are_respected():
    s = loaded(box_contacts(mu=0.3), 0.3)
    prog = build_force_program(s, "min_normal_sum", fn_min=[3.0, 3.0, 0.0, 0.0])
    sol = solve(prog)
    check_solution(prog, sol)
    assert sol.x[s.normal_indices][:2].min() >= 3.0 - 1e-7


def test_joint_torque_limits_hold_and_certify():
    feet = [Contact([sx * 0.2, sy * 0.15, 0.0], [0, 0, 1], "point", 0.6) for sx in (1, -1) for sy in (1, -1)]
    s = WrenchSystem(tuple(feet), np.concatenate((12 * G, np.zeros(3))), np.array([0, 0, 0.3]), 1.0)
    J = {i: np.array([[0.0, 0.2, 0.1], [0.3, 0.0, 0.0], [0.0, 0.25, 0.3]]) for i in range(4)}
    A, b, labels = joint_torque_limits(s, J, {i: [[-10, 10]] * 3 for i in range(4)})
    assert len(labels) == 24
    prog = build_force_program(s, "min_norm", ineq_A=A, ineq_b=b, ineq_labels=labels)
    sol = solve(prog)
    check_solution(prog, sol)
    for tau in joint_torques(s, J, sol.x).values():
        assert np.all(np.abs(tau) <= 10 + 1e-7)
    A, b, _ = joint_torque_limits(s, J, {i: [[-5, 5]] * 3 for i in range(4)})  # 0.3·29.43 N > 5 N·m
    bad = build_force_program(s, "min_norm", ineq_A=A, ineq_b=b)
    sol = solve(bad)
    assert sol.status == "infeasible"
    nu = np.array(sol.extra["limit_multipliers"])
    assert verify_farkas_wrench(s, sol.certificate, bad.fn_min, bad.fn_max, A, b, nu).ok


def test_unknown_objective_and_method():
    s = loaded(box_contacts(), 0.3)
    with pytest.raises(ValueError, match="unknown objective"):
        build_force_program(s, "min_everything")
    with pytest.raises(SolverError, match="available"):
        solve(build_force_program(s, "min_norm"), "nonexistent")


def test_forces_block_layout():
    s = loaded(box_contacts(mu=0.3), 0.3)
    sol = solve(build_force_program(s, "min_normal_sum"))
    b = forces_block(s, sol)
    for key in ("objective", "status", "value", "contact_forces", "contact_moments", "normal_forces", "friction_use", "residual"):
        assert key in b
    assert len(b["contact_forces"]) == 4 and all(len(f) == 3 for f in b["contact_forces"])
    assert all(0.0 <= u <= 1.0 for u in b["friction_use"])
    np.testing.assert_allclose(np.sum(b["contact_forces"], axis=0), -s.external_wrench[:3], atol=1e-9)
