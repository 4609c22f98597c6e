"""graspcli.conic.program: the builder's row blocks and padding, cone violations, and its errors."""
from __future__ import annotations

import math

import numpy as np
import pytest

from graspcli.conic import ConicBuilder, ConicProgram, solve_conic


def test_builder_pads_rows_added_before_later_variables():
    b = ConicBuilder()
    x = b.add_variables(1)
    b.nonneg(np.array([[1.0]]), np.array([0.0]))  # x ≥ 0, written when n = 1
    y = b.add_variables(2)
    assert (x, y, b.n) == (0, 1, 3)
    b.equal(np.array([[1.0, 1.0, 1.0]]), np.array([1.0]))
    prog = b.build(q=[1.0])
    assert prog.A.shape == (2, 3) and prog.n == 3
    np.testing.assert_array_equal(prog.A[0], [-1.0, 0.0, 0.0])  # nonneg: s = c + M z = b − A z
    np.testing.assert_array_equal(prog.q, [1.0, 0.0, 0.0])
    np.testing.assert_array_equal(prog.P, np.zeros((3, 3)))
    assert prog.cones == (("nonneg", 1), ("zero", 1))


def test_empty_row_blocks_are_dropped():
    b = ConicBuilder()
    b.add_variables(2)
    b.nonneg(np.zeros((0, 2)), np.zeros(0))
    assert b.build().cones == ()


@pytest.mark.parametrize(
    "kind, rows, message",
    [("psd", 2, "unknown cone kind"), ("exp", 2, "exactly 3 rows"), ("soc", 1, "at least 2 rows")],
)
def test_builder_rejects_malformed_blocks(kind, rows, message):
    b = ConicBuilder()
    b.add_variables(1)
    with pytest.raises(ValueError, match=message):
        b.add(kind, np.ones((rows, 1)), np.ones(rows))


def test_builder_rejects_mismatched_rows():
    b = ConicBuilder()
    b.add_variables(1)
    with pytest.raises(ValueError, match="number of rows"):
        b.less_equal(np.ones((2, 1)), np.ones(3))


def test_cone_violation_per_kind():
    """The largest violation of s = b − A z ∈ K, block by block (A = −I: s = b + z)."""
    cones = (("zero", 1), ("nonneg", 2), ("soc", 3), ("exp", 3))
    prog = ConicProgram(P=np.zeros((9, 9)), q=np.zeros(9), A=-np.eye(9), b=np.zeros(9), cones=cones)
    inside = np.array([0.0, 1.0, 0.0, 5.0, 3.0, 4.0, 0.0, 1.0, 1.0])  # exp: 1·e^0 ≤ 1
    assert prog.cone_violation(inside) == pytest.approx(0.0, abs=1e-15)
    z = inside.copy()
    z[0] = -0.25  # zero cone off by 0.25
    assert prog.cone_violation(z) == pytest.approx(0.25)
    z = inside.copy()
    z[2] = -0.5  # a negative slack
    assert prog.cone_violation(z) == pytest.approx(0.5)
    z = inside.copy()
    z[3] = 4.0  # ‖(3, 4)‖ − 4 = 1
    assert prog.cone_violation(z) == pytest.approx(1.0)
    z = inside.copy()
    z[6] = 1.0  # 1·e^1 − 1
    assert prog.cone_violation(z) == pytest.approx(math.e - 1.0)


def test_solve_conic_uses_the_default_backend():
    b = ConicBuilder()
    b.add_variables(1)
    b.nonneg(np.array([[1.0]]), np.array([-2.0]))  # x ≥ 2
    sol = solve_conic(b.build(q=[1.0]))
    assert sol.status == "solved"
    assert sol.z[0] == pytest.approx(2.0, abs=1e-8)
    assert sol.objective == pytest.approx(2.0, abs=1e-8)
