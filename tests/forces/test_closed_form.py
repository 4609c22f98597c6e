"""Pott's (improved) closed form: the plain formula, agreement with the exact program, failures."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.closure import verify_farkas_wrench
from graspcli.contact.models import Contact
from graspcli.errors import SolverError
from graspcli.forces import build_force_program, solve
from graspcli.forces.solvers.closed_form import closed_form_tensions
from graspcli.geometry.se3 import rpy_matrix
from graspcli.wrench.cables import cable_system
from graspcli.wrench.system import WrenchSystem

# The eight-cable crossed layout of specs/eight-cable-crossed.yaml
ANCHORS = np.array([[sx * 2.0, sy * 1.5, z] for z in (2.5, 0.0) for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1))])
ATTACH = np.array([[-np.sign(a[0]) * 0.12, np.sign(a[1]) * 0.12, 0.06 if a[2] > 0 else -0.06] for a in ANCHORS])
LO, HI = 10.0, 400.0


def robot(position, rpy, wrench):
    return cable_system(ANCHORS, ATTACH, position, rpy_matrix(rpy), wrench, [0, 0, 0], 0.17)


def random_robots(n, seed=0):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        pos = rng.uniform([-1.6, -1.2, 0.3], [1.6, 1.2, 2.2])
        rpy = rng.uniform(-0.4, 0.4, 3)
        w = np.concatenate((rng.normal(0, 20, 3), rng.normal(0, 3, 3)))
        w[2] -= 98.1
        yield robot(pos, rpy, w)


def test_plain_closed_form_is_the_pseudo_inverse_formula():
    s = robot([0.2, -0.1, 1.2], [0.05, -0.02, 0.1], [0, 0, -98.1, 0.5, 0, 0])
    G, b = s.grasp_map, -s.external_wrench
    tm = np.full(8, 0.5 * (LO + HI))
    expected = tm + np.linalg.pinv(G) @ (b - G @ tm)
    cf = closed_form_tensions(G, b, np.full(8, LO), np.full(8, HI), improved=False)
    assert cf.ok and cf.passes == 1
    np.testing.assert_allclose(cf.tensions, expected, rtol=1e-10)
    assert cf.residual <= 1e-9 * np.linalg.norm(b)


def test_improved_equals_plain_where_the_plain_form_fits():
    met = 0
    for s in random_robots(150, seed=1):
        G, b = s.grasp_map, -s.external_wrench
        args = (G, b, np.full(8, LO), np.full(8, HI))
        plain = closed_form_tensions(*args, row_scale=s.row_scale, improved=False)
        imp = closed_form_tensions(*args, row_scale=s.row_scale)
        if plain.ok:
            met += 1
            assert imp.ok and imp.passes == 1 and not imp.at_min and not imp.at_max
            np.testing.assert_array_equal(imp.tensions, plain.tensions)
        else:
            assert imp.passes > 1 or not imp.ok
    assert met >= 10


def test_improved_form_is_consistent_with_the_exact_program():
    outcomes = {"optimal": 0, "infeasible": 0, "failed": 0}
    multi = {"ok": 0, "not ok": 0}  # feasible problems the plain form misses: the improved form's own work
    for s in random_robots(200, seed=2):
        program = build_force_program(s, "closed_form", fn_min=LO, fn_max=HI)
        sol = solve(program)
        exact = solve(build_force_program(s, "min_norm", fn_min=LO, fn_max=HI))
        outcomes[sol.status] += 1
        assert sol.extra["passes"] <= 8 - 6 + 1
        if sol.extra["passes"] > 1 and exact.ok:
            multi["ok" if sol.ok else "not ok"] += 1
        if sol.ok:
            t = sol.x
            assert exact.ok  # a closed-form answer is a feasible point
            assert np.all(t >= LO - 1e-7 * LO) and np.all(t <= HI + 1e-7 * HI)
            assert sol.residual <= 1e-9 * np.linalg.norm(s.external_wrench)
            np.testing.assert_array_equal(t[list(sol.extra["at_min"])], LO)
            np.testing.assert_array_equal(t[list(sol.extra["at_max"])], HI)
            assert sol.value == pytest.approx(float(np.sum((t - 0.5 * (LO + HI)) ** 2)))
        elif sol.status == "infeasible":
            assert exact.status == "infeasible" and sol.extra["feasible"] is False
            assert verify_farkas_wrench(s, sol.certificate, program.fn_min, program.fn_max).ok
        else:
            assert exact.ok and sol.extra["feasible"] is True
    assert outcomes["optimal"] >= 20 and outcomes["infeasible"] >= 20
    # of the 31 feasible problems needing more than one pass, the improved form solves 30 (one is the
    # known failure of test_it_says_when_it_fails_where_tensions_exist's kind): single-pass successes
    # alone cannot pass this
    assert multi["ok"] >= 28 and multi["not ok"] <= 2, multi


def test_it_says_when_it_fails_where_tensions_exist():
    # A pose where fixing the most violated cable leads the improved form astray.
    s = robot([-0.94, 0.4877, 1.6082], [0.1511, 0.13, -0.3022], [19.083, -10.169, -68.098, -3.199, -4.516, -2.853])
    sol = solve(build_force_program(s, "closed_form", fn_min=LO, fn_max=HI))
    assert sol.status == "failed" and sol.extra["feasible"] is True
    assert "do exist" in sol.message and sol.extra["passes"] == 3
    exact = solve(build_force_program(s, "min_norm", fn_min=LO, fn_max=HI))
    assert exact.ok


def test_no_redundancy_means_one_pass():
    # six cables on six degrees of freedom: the closed form is G⁻¹ b, inside the bounds or not
    s = robot([0.1, 0.0, 1.2], [0, 0, 0.2], np.zeros(6))
    G = s.grasp_map[:, :6]
    inside = np.array([20.0, 50.0, 80.0, 30.0, 60.0, 40.0])
    cf = closed_form_tensions(G, G @ inside, np.full(6, LO), np.full(6, HI), row_scale=s.row_scale)
    assert cf.ok and cf.passes == 1
    np.testing.assert_allclose(cf.tensions, inside, rtol=1e-9)
    outside = inside.copy()
    outside[3] = 5.0
    cf = closed_form_tensions(G, G @ outside, np.full(6, LO), np.full(6, HI), row_scale=s.row_scale)
    assert not cf.ok and cf.passes == 1 and cf.at_min == (3,) and "redundancy" in cf.message


def test_closed_form_refuses_friction_contacts():
    s = WrenchSystem((Contact([0, 0, 0], [0, 0, 1]),), np.zeros(6), np.zeros(3))
    with pytest.raises(SolverError, match="frictionless"):
        solve(build_force_program(s, "closed_form", fn_min=0, fn_max=10))
    f = cable_system(ANCHORS, ATTACH, [0, 0, 1], np.eye(3), np.zeros(6), np.zeros(3))
    with pytest.raises(SolverError, match="finite upper bound"):
        solve(build_force_program(f, "closed_form", fn_min=1.0))
