"""Compiled damped Newton (HHM02's step) in SIMD lanes: W problems of a stacked batch per pass.

:func:`newton_lanes` is :func:`graspcli.forces.lmi.newton.newton_all` with
``exact`` = 0 on the lanes of :mod:`graspcli.forces.lmi.lane_barrier`: each
array carries the problem as its last axis, each pass takes every busy lane
one step of its own iteration, and a lane whose problem has finished stores
it and takes the next one at once. Each lane follows the per-problem
kernel's control flow as a small state machine, with the same arithmetic,
so it gives the same y, status, iterations and (f, λ², active rows) bit for
bit. One pass, for every busy lane:

1. evaluate f, ∇f, ∇²f at the lane's evaluation point (its start, or the
   trial point y + α d of HHM02's step and its backtracking);
2. decide: a start outside P ≻ 0, an accepted or rejected trial (a rejected
   one halves α and is evaluated next pass), the iteration limit;
3. factor ∇²f (the safeguarded Cholesky), solve for the Newton direction,
   test the decrement, and place the next trial point.

The exact line search of HTL00's interior-point method (and so its phase I)
stays one problem per call: its line searches take from 1 to 30 steps of
Newton's method on φ(α) and are bound by divisions, which vectorise only
twofold, so lanes measured no faster there while costing minutes to compile.
"""
from __future__ import annotations

import math

import numpy as np

from graspcli.forces.lmi.lane_barrier import (
    LANES,
    evaluate_lanes,
    evaluate_work,
    lane_data,
    load_data,
    safe_cholesky_lanes,
)
from graspcli.forces.lmi.linalg import chol_solve_lanes, problem
from graspcli.forces.lmi.newton import newton
from graspcli.forces.lmi.status import INFEASIBLE, MAXITER, OK, STALLED
from graspcli.kernel_cache import njit
from graspcli.tol import NEWTON_ROUNDING_DECREMENT, NEWTON_ROUNDING_RTOL

_INF = math.inf

#: Once the batch has no problem left to load and at most 1/TAIL_FRACTION of the lanes are busy, those
#: problems are finished one at a time (see :func:`newton_lanes`).
TAIL_FRACTION = 4

# what a lane evaluated this pass
_START, _TRIAL, _IDLE = 0, 1, 2
#: Halvings of HHM02's step before a lane stalls (as in :func:`graspcli.forces.lmi.newton.newton`).
BACKTRACKS = 60


@njit(cache=True, error_model="numpy")
def newton_lanes(Y, DS, C, kappa, beta, gamma, atol, rtol, maxit, todo, status, iters, info, width):
    """HHM02's damped Newton on f for every problem b with todo[b] from Y[b] (updated in place), t = 1.

    :func:`graspcli.forces.lmi.newton.newton` with ``exact`` = 0 on problem
    b's (D, C[b]); ``info[b]`` receives its (f, λ², active rows),
    ``status[b]``, ``iters[b]`` its outcome. ``width`` problems side by side.
    """
    B, n = Y.shape
    order = np.nonzero(todo)[0]
    count = order.shape[0]
    if count == 0:
        return
    W = max(1, min(width, count))
    Dl = lane_data(DS, W)
    c = np.empty((n, W))
    y = np.empty((n, W))
    ye = np.empty((n, W))  # where the pass evaluates
    d = np.empty((n, W))
    sol = np.empty((n, W))
    g = np.empty((n, W))
    H = np.empty((n, n, W))
    L = np.empty((n, n, W))
    work = evaluate_work(n, W)
    t = np.ones(W)
    fe = np.empty(W)
    acte = np.zeros(W, dtype=np.int64)
    bad = np.empty(W, dtype=np.bool_)
    f = np.zeros(W)
    act = np.zeros(W, dtype=np.int64)
    lam2 = np.zeros(W)
    dec = np.zeros(W)
    out = np.zeros((W, 3))
    alpha = np.zeros(W)
    acc = np.empty(W)
    ok = np.empty(W, dtype=np.bool_)
    need = np.zeros(W, dtype=np.bool_)
    mode = np.full(W, _IDLE, dtype=np.int64)
    lit = np.zeros(W, dtype=np.int64)  # Newton iterations of the lane's problem
    tries = np.zeros(W, dtype=np.int64)  # halvings of the current step
    lane = np.full(W, -1, dtype=np.int64)
    nxt = 0
    for p in range(W):
        nxt = _load(p, order, nxt, Y, DS, C, Dl, c, y, ye, out, info, mode, lit, lane)
    while True:
        busy = 0
        for p in range(W):
            busy += mode[p] != _IDLE
        if busy == 0:
            break
        if nxt >= count and W > 1 and busy <= W // TAIL_FRACTION:
            # the batch's last few problems: lanes would mostly idle, so each is solved again from its
            # start (Y[b] is written only when a lane retires) by the per-problem kernel, same arithmetic
            for p in range(W):
                if mode[p] != _IDLE:
                    b = lane[p]
                    status[b], iters[b] = newton(Y[b], problem(DS, b), C[b], kappa, 1.0, beta, gamma, atol, rtol,
                                                 maxit, 0, info[b])
            break
        evaluate_lanes(ye, Dl, c, kappa, t, beta, gamma, 2, g, H, fe, acte, bad, work)
        for p in range(W):
            need[p] = False
            m = mode[p]
            if m == _IDLE:
                continue
            if m == _START:
                f[p] = fe[p]
                act[p] = acte[p]
                if f[p] == _INF:
                    nxt = _retire(p, INFEASIBLE, 0, order, nxt, Y, DS, C, Dl, c, y, ye, out, info, mode, lit, lane,
                                  status, iters)
                    continue
                lit[p] = 0
                need[p] = True
                continue
            fn = fe[p]
            fp = f[p]
            # Armijo, or a rounding-level step once λ² is tiny
            if fn <= fp - 0.25 * alpha[p] * lam2[p] or (
                    lam2[p] < NEWTON_ROUNDING_DECREMENT and fn <= fp + NEWTON_ROUNDING_RTOL * abs(fp)):
                for i in range(n):
                    y[i, p] = ye[i, p]
                f[p] = fn
                act[p] = acte[p]
                lit[p] += 1
                if lit[p] == maxit:
                    out[p, 0], out[p, 1], out[p, 2] = f[p], lam2[p], act[p]
                    nxt = _retire(p, MAXITER, maxit, order, nxt, Y, DS, C, Dl, c, y, ye, out, info, mode, lit, lane,
                                  status, iters)
                    continue
                need[p] = True
            else:
                alpha[p] *= 0.5
                tries[p] += 1
                if tries[p] == BACKTRACKS:
                    nxt = _retire(p, STALLED, lit[p], order, nxt, Y, DS, C, Dl, c, y, ye, out, info, mode, lit, lane,
                                  status, iters)
                    continue
                for i in range(n):
                    ye[i, p] = y[i, p] + alpha[p] * d[i, p]
        safe_cholesky_lanes(H, L, need, ok, acc)
        # into a scratch: a lane still backtracking keeps its direction d
        chol_solve_lanes(L, g, sol, acc)
        for p in range(W):
            dec[p] = 0.0
        for i in range(n):
            for p in range(W):
                dec[p] -= g[i, p] * (-sol[i, p])
        for p in range(W):
            if not need[p]:
                continue
            if not ok[p]:
                out[p, 0], out[p, 1], out[p, 2] = f[p], _INF, act[p]
                nxt = _retire(p, STALLED, lit[p], order, nxt, Y, DS, C, Dl, c, y, ye, out, info, mode, lit, lane,
                              status, iters)
                continue
            for i in range(n):
                d[i, p] = -sol[i, p]
            lam2[p] = dec[p]
            out[p, 0], out[p, 1], out[p, 2] = f[p], lam2[p], act[p]
            if lam2[p] <= 2.0 * (atol + rtol * abs(f[p])):
                nxt = _retire(p, OK, lit[p], order, nxt, Y, DS, C, Dl, c, y, ye, out, info, mode, lit, lane, status,
                              iters)
                continue
            lam = math.sqrt(lam2[p])
            alpha[p] = 2.0 / (1.0 + 2.0 * lam + math.sqrt(1.0 + 4.0 * lam))
            tries[p] = 0
            for i in range(n):
                ye[i, p] = y[i, p] + alpha[p] * d[i, p]
            mode[p] = _TRIAL


@njit(cache=True, error_model="numpy")
def _load(p, order, nxt, Y, DS, C, Dl, c, y, ye, out, info, mode, lit, lane):
    """The next problem of ``order`` into lane p (idle when none is left); returns the new position in ``order``."""
    if nxt >= order.shape[0]:
        mode[p] = _IDLE
        lane[p] = -1
        return nxt
    b = order[nxt]
    lane[p] = b
    load_data(p, b, DS, C, Dl, c)
    for i in range(Y.shape[1]):
        y[i, p] = Y[b, i]
        ye[i, p] = Y[b, i]
    for k in range(3):
        out[p, k] = info[b, k]  # left as it was where the kernel sets nothing (a start outside P ≻ 0)
    mode[p] = _START
    lit[p] = 0
    return nxt + 1


@njit(cache=True, error_model="numpy")
def _retire(p, st, its, order, nxt, Y, DS, C, Dl, c, y, ye, out, info, mode, lit, lane, status, iters):
    """Store lane p's problem (y, status, iterations, info) and load the next one."""
    b = lane[p]
    for i in range(Y.shape[1]):
        Y[b, i] = y[i, p]
    status[b] = st
    iters[b] = its
    for k in range(3):
        info[b, k] = out[p, k]
    return _load(p, order, nxt, Y, DS, C, Dl, c, y, ye, out, info, mode, lit, lane)


def newton_all_lanes(Y, DS, C, kappa, beta, gamma, atol, rtol, maxit, todo, status, iters, info, width=LANES):
    """:func:`graspcli.forces.lmi.newton.newton_all` with HHM02's step (``exact`` = 0) in lanes: same arguments
    but ``exact``, same results."""
    newton_lanes(Y, DS, C, kappa, beta, gamma, atol, rtol, maxit, todo, status, iters, info, width)
