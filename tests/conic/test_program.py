"""Conic program records: the builder's row blocks, padding and checks, and the cone violation."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.conic import ConicBuilder, ConicProgram


def test_builder_stacks_blocks_in_order_and_pads_columns():
    cb = ConicBuilder()
    first = cb.add_variables(2)
    second = cb.add_variables(1)
    assert (first, second, cb.n) == (0, 2, 3)
    cb.equal([[1.0, 1.0]], [1.0])                    # only the first two columns given
    cb.less_equal(np.eye(3), [1.0, 2.0, 3.0])
    cb.in_soc(np.eye(3), np.zeros(3))
    prog = cb.build(q=[1.0])
    assert prog.cones == (("zero", 1), ("nonneg", 3), ("soc", 3))
    assert prog.A.shape == (7, 3) and prog.b.shape == (7,)
    np.testing.assert_array_equal(prog.A[0], [1.0, 1.0, 0.0])
    np.testing.assert_array_equal(prog.A[4:], -np.eye(3))  # M z + c ∈ K is b − A z with A = −M
    np.testing.assert_array_equal(prog.q, [1.0, 0.0, 0.0])
    np.testing.assert_array_equal(prog.P, np.zeros((3, 3)))
    assert prog.n == 3


def test_empty_blocks_are_dropped():
    cb = ConicBuilder()
    cb.add_variables(2)
    cb.less_equal(np.zeros((0, 2)), np.zeros(0))
    assert cb.build().cones == ()


@pytest.mark.parametrize("kind, A, b, message", [
    ("psd", [[1.0]], [0.0], "unknown cone kind"),
    ("nonneg", [[1.0], [2.0]], [0.0], "disagree"),
    ("exp", np.eye(2), np.zeros(2), "exactly 3 rows"),
    ("soc", [[1.0]], [0.0], "at least 2 rows"),
])
def test_builder_refuses_malformed_blocks(kind, A, b, message):
    cb = ConicBuilder()
    cb.add_variables(2)
    with pytest.raises(ValueError, match=message):
        cb.add(kind, A, b)


def _single(kind: str, s: list[float]) -> ConicProgram:
    """A program with one block whose slack at z = 0 is ``s``."""
    d = len(s)
    return ConicProgram(P=np.zeros((1, 1)), q=np.zeros(1), A=np.zeros((d, 1)), b=np.array(s, dtype=float),
                        cones=((kind, d),))


@pytest.mark.parametrize("kind, s, violation", [
    ("zero", [0.0, -0.25], 0.25),
    ("nonneg", [1.0, -0.5], 0.5),
    ("nonneg", [1.0, 0.0], 0.0),
    ("soc", [5.0, 3.0, 4.0], 0.0),
    ("soc", [4.0, 3.0, 4.0], 1.0),
    ("exp", [0.0, 1.0, 1.0], 0.0),                # y·exp(x/y) = z: on the boundary
    ("exp", [1.0, 1.0, 2.0], np.e - 2.0),
    ("exp", [-1.0, 0.0, 0.5], 0.0),                # the closure's y = 0 face: x ≤ 0, z ≥ 0
])
def test_cone_violation_at_known_points(kind, s, violation):
    assert _single(kind, s).cone_violation(np.zeros(1)) == pytest.approx(violation, abs=1e-15)
