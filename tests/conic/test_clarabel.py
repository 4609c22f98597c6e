"""The clarabel backend on programs with known optima: LP, QP, second-order and exponential cones,
an infeasible program's Farkas certificate, and a solver failure returned as a status."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.conic import ConicBuilder, solve_conic

TOL = 1e-7  # clarabel runs to SOLVER_TOL (1e-8) on these well-scaled programs


def _kkt_residual(prog, sol) -> float:
    """‖P z + q + Aᵀ y‖: the stationarity of clarabel's dual y (rows' multipliers)."""
    return float(np.linalg.norm(prog.P @ sol.z + prog.q + prog.A.T @ sol.y))


def test_linear_program():
    cb = ConicBuilder()
    cb.add_variables(2)
    cb.nonneg(np.eye(2), [-1.0, -2.0])            # x ≥ 1, y ≥ 2
    prog = cb.build(q=[1.0, 1.0])
    sol = solve_conic(prog)
    assert sol.status == "solved"
    np.testing.assert_allclose(sol.z, [1.0, 2.0], atol=TOL)
    assert sol.objective == pytest.approx(3.0, abs=TOL)
    assert prog.cone_violation(sol.z) <= TOL
    assert _kkt_residual(prog, sol) <= TOL
    assert np.all(sol.y >= -TOL)                  # dual of the non-negative cone is itself


def test_quadratic_program():
    cb = ConicBuilder()
    cb.add_variables(1)
    cb.less_equal([[1.0]], [10.0])
    prog = cb.build(q=[-1.0], P=[[1.0]])          # min ½x² − x
    sol = solve_conic(prog)
    assert sol.status == "solved"
    assert sol.z[0] == pytest.approx(1.0, abs=TOL)
    assert sol.objective == pytest.approx(-0.5, abs=TOL)


def test_second_order_cone():
    cb = ConicBuilder()
    cb.add_variables(1)
    cb.in_soc([[1.0], [0.0], [0.0]], [0.0, 3.0, 4.0])  # (t, 3, 4) ∈ SOC: t ≥ 5
    prog = cb.build(q=[1.0])
    sol = solve_conic(prog)
    assert sol.status == "solved"
    assert sol.z[0] == pytest.approx(5.0, abs=TOL)
    assert prog.cone_violation(sol.z) <= TOL


def test_exponential_cone():
    cb = ConicBuilder()
    cb.add_variables(1)
    cb.in_exp([[0.0], [0.0], [1.0]], [1.0, 1.0, 0.0])  # (1, 1, z) ∈ K_exp: z ≥ e
    prog = cb.build(q=[1.0])
    sol = solve_conic(prog)
    assert sol.status == "solved"
    assert sol.z[0] == pytest.approx(np.e, abs=1e-6)


def test_infeasible_program_returns_a_farkas_certificate():
    cb = ConicBuilder()
    cb.add_variables(1)
    cb.less_equal([[1.0], [-1.0]], [-1.0, -1.0])  # x ≤ −1 and x ≥ 1
    prog = cb.build(q=[0.0])
    sol = solve_conic(prog)
    assert sol.status == "infeasible"
    y = sol.y / np.abs(sol.y).max()
    assert np.all(y >= -TOL)                      # y ∈ K*
    assert np.linalg.norm(prog.A.T @ y) <= TOL    # Aᵀ y = 0
    assert prog.b @ y < 0                         # bᵀ y < 0


def test_a_solver_exception_is_a_failed_status(monkeypatch):
    clarabel = pytest.importorskip("clarabel")

    def panic(*args, **kwargs):
        raise RuntimeError("simulated panic")

    monkeypatch.setattr(clarabel, "DefaultSolver", panic)
    cb = ConicBuilder()
    cb.add_variables(1)
    cb.less_equal([[1.0]], [1.0])
    sol = solve_conic(cb.build(q=[1.0]))
    assert sol.status == "failed" and sol.z is None
    assert "simulated panic" in sol.message
