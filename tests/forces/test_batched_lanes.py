"""The SOCP kernel's lanes: each lane does one problem's arithmetic, whatever the width and the lane it lands in;
point-contact blocks iterated in their 3 live coordinates give the 4-coordinate answers."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.forces import build_force_program
from graspcli.forces.lmi.reduction import reduce_batch
from graspcli.forces.solvers import batched
from graspcli.tol import GFO_GAP_RTOL, GFO_MAXIT

from gfo_problems import grasps


def _solve(D, c, kappa, const, todo, width=batched.LANES):
    B, n = c.shape
    Y, st, its, info = np.zeros((B, n)), np.zeros(B, np.int64), np.zeros(B, np.int64), np.zeros((B, 3))
    ZD = np.zeros((B, 4 * D[0].shape[1] + D[5].shape[1]))
    batched.pd_socp_lanes(Y, D, c, kappa, const, GFO_GAP_RTOL, GFO_MAXIT, todo, st, its, info, width, ZD)
    return Y, st, its, info, ZD


def test_the_live_coordinates_are_read_from_the_data():
    point = reduce_batch([build_force_program(s, "min_normal_sum") for s in grasps(1, 3, 4, "point")])[0]
    soft = reduce_batch([build_force_program(s, "min_normal_sum") for s in grasps(1, 3, 4, "soft")])[0]
    every = np.arange(3)
    assert batched._live_coordinates(point.D[0], point.D[1], every) == 3
    assert batched._live_coordinates(soft.D[0], soft.D[1], every) == 4


@pytest.mark.parametrize("objective", ["min_normal_sum", "min_norm"])
def test_point_problems_get_the_same_answers_in_3_coordinates_as_in_4(objective):
    # the same point problems, once alone (the padded coordinate is 0 everywhere: 3 live coordinates)
    # and once beside a problem whose 4th coordinate carries a constant (4 coordinates for the stack)
    R = reduce_batch([build_force_program(s, objective) for s in grasps(11, 40, 4, "point")])[0]
    alone = _solve(R.D, R.c, R.kappa, R.const, np.ones(R.size, dtype=bool))
    D = tuple(np.concatenate((a, a[:1])) for a in R.D)
    D[0][-1, :, 3] = 0.1 * D[0][-1, :, 0]  # ‖(s1, s2, 0.1 u)‖ ≤ u: still a second-order cone program
    c, const = np.concatenate((R.c, R.c[:1])), np.concatenate((R.const, R.const[:1]))
    assert batched._live_coordinates(D[0], D[1], np.arange(R.size + 1)) == 4
    beside = _solve(D, c, R.kappa, const, np.ones(R.size + 1, dtype=bool))
    assert np.all(alone[1] == 0)
    for a, b in zip(alone, beside):
        np.testing.assert_array_equal(a, b[: R.size])


@pytest.mark.parametrize(("model", "fn_max"), [("point", None), ("soft", None), ("soft", 3.0)])
def test_a_problem_gets_the_same_answer_at_every_lane_width(model, fn_max):
    # one lane (every problem after the first starts in the lane its predecessor just left, in the
    # same pass), a width that leaves part of a SIMD vector, and the default width: the same bytes
    programs = [build_force_program(s, "min_normal_sum", fn_max=fn_max) for s in grasps(5, 45, 4, model)]
    R = reduce_batch(programs)[0]
    todo = np.ones(R.size, dtype=bool)
    todo[7] = False  # a problem left out stays untouched in every width
    wide = _solve(R.D, R.c, R.kappa, R.const, todo)
    assert np.all(wide[2][todo] > 0) and wide[2][7] == 0 and not wide[0][7].any()
    for width in (1, 5):
        narrow = _solve(R.D, R.c, R.kappa, R.const, todo, width)
        for a, b in zip(wide, narrow):
            assert a.tobytes() == b.tobytes()
