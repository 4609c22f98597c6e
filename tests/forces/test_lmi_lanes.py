"""HHM02's Newton in SIMD lanes gives the per-problem kernel's results bit for bit.

:func:`graspcli.forces.lmi.lane_newton.newton_lanes` against
:func:`graspcli.forces.lmi.newton.newton_all` (``exact`` = 0) on random
problems of every shape: k = 3…5 point and soft contacts (and mixed),
analytic centre and barrier, with and without joint-torque limit rows
(banded and not, some tight enough that phase I proves them infeasible),
starts outside P ≻ 0, and an iteration limit that stops most of them.
Several lane widths, so that lanes retire and refill at different passes and
the batch's tail is handed to the per-problem kernel.
"""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.forces import build_force_program
from graspcli.forces.lmi import lane_newton, newton
from graspcli.forces.lmi.reduction import phase_one, reduce_batch
from graspcli.forces.solvers.newton import objective_weights
from graspcli.tol import GFO_MAXIT, GFO_TOL

from gfo_problems import grasps

WIDTHS = (1, 3, 16)


def _bits(a: np.ndarray) -> bytes:
    return np.ascontiguousarray(a).tobytes()


def _limits(sysm, rng, tight: bool):
    """Random joint-torque limit rows on each finger (two joints: τ = Jᵀ f), some close to binding."""
    rows, rhs = [], []
    for c, o in zip(sysm.contacts, sysm.offsets):
        d = min(c.dim, 3)  # the force part (a frictionless contact has one coordinate)
        J = rng.normal(size=(d, 2))
        for j in range(2):
            a = np.zeros(sysm.m)
            a[o : o + d] = J[:, j]
            lim = rng.uniform(0.05, 0.3) if tight else rng.uniform(2.0, 5.0)
            rows += [a, -a]
            rhs += [lim, lim]
    return np.array(rows), np.array(rhs)


def _programs(seed: int, k: int, model: str, objective: str, limits: str) -> list:
    rng = np.random.default_rng(seed)
    out = []
    for sysm in grasps(seed, 24, k, model):
        if limits == "none":
            out.append(build_force_program(sysm, objective))
            continue
        A, b = _limits(sysm, rng, tight=limits == "tight")
        band = 0.5 if limits == "banded" else None
        out.append(build_force_program(sysm, objective, ineq_A=A, ineq_b=b, ineq_band=band))
    return out


def _newton_both(R, Y0, todo, width, maxit=GFO_MAXIT):
    """(y, status, iterations, info) of HHM02's Newton from Y0: per problem, then in lanes of the given width."""
    beta, gamma = objective_weights(R.programs[0].objective)
    results = []
    for lanes in (False, True):
        Y = Y0.copy()
        st = np.full(R.size, -1, dtype=np.int64)
        its = np.zeros(R.size, dtype=np.int64)
        info = np.zeros((R.size, 3))
        if lanes:
            lane_newton.newton_all_lanes(Y, R.D, R.c, R.kappa, beta, gamma, GFO_TOL, GFO_TOL, maxit, todo, st, its,
                                         info, width=width)
        else:
            newton.newton_all(Y, R.D, R.c, R.kappa, beta, gamma, GFO_TOL, GFO_TOL, maxit, 0, todo, st, its, info)
        results.append((Y, st, its, info))
    return results


SHAPES = [(k, model) for model in ("point", "soft") for k in (3, 4, 5)] + [(4, "mixed")]


@pytest.mark.parametrize("objective", ["analytic_center", "barrier"])
@pytest.mark.parametrize("k,model", SHAPES)
def test_lanes_match_the_per_problem_kernel_bit_for_bit(k, model, objective):
    statuses = set()
    for limits in ("none", "loose", "banded", "tight"):
        seed = 100 * k + len(model) + len(limits)
        for R in reduce_batch(_programs(seed, k, model, objective, limits)):
            width = WIDTHS[(k + len(limits)) % len(WIDTHS)]
            Y0, ss, _ = phase_one(R)
            statuses.update(ss.tolist())
            todo = ss == 0
            ref, got = _newton_both(R, Y0, todo, width)
            for name, a, b in zip(("y", "status", "iterations", "info"), ref, got):
                assert _bits(a) == _bits(b), (limits, width, name)
            statuses.update(ref[1][todo].tolist())
    assert 0 in statuses  # converged problems were compared
    if objective == "analytic_center" and model == "point":
        assert 1 in statuses  # tight torque limits: problems phase I proves infeasible are left alone by both


@pytest.mark.parametrize("width", WIDTHS)
def test_lanes_match_at_the_iteration_limit(width):
    # a limit of 3 Newton steps stops most problems mid-way (MAXITER with its last f, λ² and rows)
    for model in ("point", "soft"):
        (R,) = reduce_batch([build_force_program(s, "analytic_center") for s in grasps(7, 40, 4, model)])
        Y0, st, _ = phase_one(R)
        ref, got = _newton_both(R, Y0, st == 0, width, maxit=3)
        assert np.sum(ref[1] == 2) > 5  # MAXITER reached
        for a, b in zip(ref, got):
            assert _bits(a) == _bits(b)


def test_an_infeasible_start_is_reported_as_such_in_lanes():
    # y = 0 lies outside P ≻ 0 for problems whose x₀ is not interior: Newton from there is INFEASIBLE at once
    (R,) = reduce_batch([build_force_program(s, "analytic_center") for s in grasps(11, 30, 3, "point")])
    Y0 = np.zeros((R.size, R.n))
    ref, got = _newton_both(R, Y0, np.ones(R.size, dtype=bool), 16)
    assert np.any(ref[1] == 1)
    for a, b in zip(ref, got):
        assert _bits(a) == _bits(b)
