"""graspcli.conic.clarabel_: textbook programs with known optima, statuses, and error wrapping.

Each solved program is checked on its evidence too: the slack of the returned
z is in the cone (``cone_violation``) and the objective is the one of z.
The conic layer has zero, non-negative, second-order and exponential cones;
the PSD program is the 2×2 LMI written as its second-order cone, the
equivalence the contact cones rely on (MLS §5.2).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from graspcli.conic import ConicBuilder, ConicProgram
from graspcli.conic import clarabel_

ATOL = 1e-7


def _check_solved(prog: ConicProgram, sol, optimum: float) -> None:
    assert sol.status == "solved", sol.message
    assert sol.message == ""
    assert sol.objective == pytest.approx(optimum, abs=ATOL)
    assert float(prog.q @ sol.z + 0.5 * sol.z @ prog.P @ sol.z) == pytest.approx(optimum, abs=ATOL)
    assert prog.cone_violation(sol.z) <= ATOL
    assert sol.iterations > 0


def test_lp():
    """max x + y s.t. x + 2y ≤ 4, 3x + y ≤ 6, x, y ≥ 0: (8/5, 6/5), value 14/5."""
    b = ConicBuilder()
    b.add_variables(2)
    b.less_equal(np.array([[1.0, 2.0], [3.0, 1.0]]), np.array([4.0, 6.0]))
    b.nonneg(np.eye(2), np.zeros(2))
    prog = b.build(q=[-1.0, -1.0])
    sol = clarabel_.solve(prog)
    _check_solved(prog, sol, -14.0 / 5.0)
    np.testing.assert_allclose(sol.z, [8.0 / 5.0, 6.0 / 5.0], atol=1e-6)
    # duals of the two active rows: y = (2/5, 1/5) (Aᵀy = c)
    np.testing.assert_allclose(sol.y[:2], [2.0 / 5.0, 1.0 / 5.0], atol=1e-6)


def test_qp():
    """min ½‖x‖² − x₁ s.t. x₁ + x₂ ≤ 0.5: the unconstrained (1, 0) is cut to (0.75, −0.25)."""
    b = ConicBuilder()
    b.add_variables(2)
    b.less_equal(np.array([[1.0, 1.0]]), np.array([0.5]))
    prog = b.build(q=[-1.0, 0.0], P=np.eye(2))
    sol = clarabel_.solve(prog)
    _check_solved(prog, sol, 0.5 * (0.75**2 + 0.25**2) - 0.75)
    np.testing.assert_allclose(sol.z, [0.75, -0.25], atol=1e-6)


def test_socp_distance_to_a_line():
    """min t s.t. ‖x − (3, 4)‖ ≤ t, x₁ + x₂ = 0: t = 7/√2 at x = (−½, ½)."""
    b = ConicBuilder()
    b.add_variables(3)  # (t, x1, x2)
    b.in_soc(np.eye(3), np.array([0.0, -3.0, -4.0]))
    b.equal(np.array([[0.0, 1.0, 1.0]]), np.array([0.0]))
    prog = b.build(q=[1.0])
    sol = clarabel_.solve(prog)
    _check_solved(prog, sol, 7.0 / math.sqrt(2.0))
    np.testing.assert_allclose(sol.z[1:], [-0.5, 0.5], atol=1e-6)


def test_psd_two_by_two_lmi():
    """max β s.t. [[1, β], [β, 2]] ⪰ 0: β = √2.

    [[a, β], [β, c]] ⪰ 0 ⇔ (a + c, a − c, 2β) ∈ SOC₃.
    """
    b = ConicBuilder()
    b.add_variables(1)
    b.in_soc(np.array([[0.0], [0.0], [2.0]]), np.array([3.0, -1.0, 0.0]))
    prog = b.build(q=[-1.0])
    sol = clarabel_.solve(prog)
    _check_solved(prog, sol, -math.sqrt(2.0))
    beta = sol.z[0]
    assert np.linalg.eigvalsh(np.array([[1.0, beta], [beta, 2.0]])).min() >= -1e-7


def test_exponential_cone():
    """min z s.t. (x, 1, z) ∈ K_exp (e^x ≤ z), x = 1: z = e."""
    b = ConicBuilder()
    b.add_variables(2)  # (x, z)
    b.in_exp(np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 1.0]]), np.array([0.0, 1.0, 0.0]))
    b.equal(np.array([[1.0, 0.0]]), np.array([1.0]))
    prog = b.build(q=[0.0, 1.0])
    sol = clarabel_.solve(prog)
    _check_solved(prog, sol, math.e)


def test_exponential_cone_logarithm():
    """max x s.t. e^x ≤ z ≤ e²: x = 2 (the log of the bound)."""
    b = ConicBuilder()
    b.add_variables(2)
    b.in_exp(np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 1.0]]), np.array([0.0, 1.0, 0.0]))
    b.less_equal(np.array([[0.0, 1.0]]), np.array([math.exp(2.0)]))
    prog = b.build(q=[-1.0, 0.0])
    _check_solved(prog, clarabel_.solve(prog), -2.0)


def test_infeasible_carries_a_farkas_certificate():
    """x ≥ 1 and x ≤ 0: infeasible; the row duals y satisfy Aᵀy = 0, bᵀy < 0, y ≥ 0."""
    b = ConicBuilder()
    b.add_variables(1)
    b.nonneg(np.array([[1.0]]), np.array([-1.0]))
    b.less_equal(np.array([[1.0]]), np.array([0.0]))
    prog = b.build(q=[1.0])
    sol = clarabel_.solve(prog)
    assert sol.status == "infeasible"
    assert sol.raw_status in ("PrimalInfeasible", "AlmostPrimalInfeasible")
    assert sol.objective is None
    y = sol.y
    assert np.all(y >= -1e-9)
    assert float(prog.b @ y) < 0.0
    np.testing.assert_allclose(prog.A.T @ y, 0.0, atol=1e-9 * np.linalg.norm(y))


def test_unbounded():
    """min −x s.t. x ≥ 0: unbounded below."""
    b = ConicBuilder()
    b.add_variables(1)
    b.nonneg(np.array([[1.0]]), np.array([0.0]))
    sol = clarabel_.solve(b.build(q=[-1.0]))
    assert sol.status == "unbounded"
    assert sol.raw_status in ("DualInfeasible", "AlmostDualInfeasible")
    assert sol.objective is None


def _small_program() -> ConicProgram:
    b = ConicBuilder()
    b.add_variables(3)
    b.in_soc(np.eye(3), np.array([0.0, -3.0, -4.0]))
    b.equal(np.array([[0.0, 1.0, 1.0]]), np.array([0.0]))
    return b.build(q=[1.0])


def test_iteration_limit_is_a_failed_status_with_its_message():
    sol = clarabel_.solve(_small_program(), max_iter=1)
    assert sol.status == "failed"
    assert sol.objective is None
    assert sol.message == f"clarabel stopped with status {sol.raw_status}"


def test_solver_exceptions_become_failed_solutions(monkeypatch):
    import clarabel

    class Panic(BaseException):  # what a pyo3 panic looks like: not an Exception
        pass

    def explode(*args, **kwargs):
        raise Panic("index out of bounds")

    monkeypatch.setattr(clarabel, "DefaultSolver", explode)
    sol = clarabel_.solve(_small_program())
    assert (sol.status, sol.raw_status) == ("failed", "exception")
    assert sol.message == "clarabel: index out of bounds"
    assert sol.z is None and sol.y is None and sol.objective is None and sol.iterations == 0


@pytest.mark.parametrize("exc", [KeyboardInterrupt, SystemExit])
def test_interrupts_are_not_swallowed(monkeypatch, exc):
    import clarabel

    def stop(*args, **kwargs):
        raise exc()

    monkeypatch.setattr(clarabel, "DefaultSolver", stop)
    with pytest.raises(exc):
        clarabel_.solve(_small_program())


def test_tolerance_reaches_the_solver():
    """A loose tolerance stops earlier than the default, on the same program."""
    tight = clarabel_.solve(_small_program())
    loose = clarabel_.solve(_small_program(), tol=1e-3)
    assert loose.status == tight.status == "solved"
    assert loose.iterations <= tight.iterations
    assert loose.objective == pytest.approx(7.0 / math.sqrt(2.0), abs=1e-2)
