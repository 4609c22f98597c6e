"""Compiled Newton's method and HTL00's phase I in SIMD lanes: W problems of a stacked batch per pass.

:func:`newton_lanes` is :func:`graspcli.forces.lmi.newton.newton_all` (HHM02's
damped step, or the exact line search of HTL00's interior-point method) and,
with ``path`` set, :func:`graspcli.forces.lmi.newton.initial_points` (barrier
path following on HTL00's Problem 5, stopped at its first strictly interior
point), with the lanes of :mod:`graspcli.forces.lmi.lane_barrier`: each array
carries the problem as its last axis, each pass takes every busy lane one
step of its own algorithm, and a lane whose problem has finished stores it
and takes the next one at once. Each lane follows the per-problem kernel's
control flow as a small state machine (what it evaluated this pass, what it
needs next), with the same arithmetic, so it gives the same y, status,
iterations and (f, λ², active rows) bit for bit.

One pass, for every busy lane:

1. evaluate f, ∇f, ∇²f at the lane's evaluation point (its iterate; with
   HHM02, the trial point of the backtracking);
2. decide: a start outside P ≻ 0, an accepted or rejected trial, the
   iteration limit;
3. factor ∇²f (the safeguarded Cholesky) and solve for the Newton direction
   (or, in phase I, the central path's tangent), test the decrement;
4. with the exact line search: search along the direction (or along −y: the
   rescaling at each start; or only the largest step: phase I's predictor),
   and step.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from graspcli.forces.lmi.lane_barrier import (
    LANES,
    chol_solve_lanes,
    evaluate_lanes,
    evaluate_work,
    exact_line_search_lanes,
    lane_data,
    line_work,
    load_data,
    safe_cholesky_lanes,
)
from graspcli.forces.lmi.linalg import problem
from graspcli.forces.lmi.newton import newton, path_following
from graspcli.forces.lmi.status import INFEASIBLE, MAXITER, OK, STALLED
from graspcli.tol import NEWTON_ROUNDING_DECREMENT, NEWTON_ROUNDING_RTOL, PATH_START_FLOOR

_INF = math.inf

#: Once the batch has no problem left to load and at most 1/TAIL_FRACTION of the lanes are busy, those
#: problems are finished one at a time (see :func:`newton_lanes`).
TAIL_FRACTION = 4

# what a lane evaluated this pass (its state between passes)
_START, _ITER, _TRIAL, _PRED, _IDLE = 0, 1, 2, 3, 4
# what it does in the rest of the pass
_NONE, _SOLVE, _PREDICT, _RESCALE, _STEP, _PREDSTEP = 0, 1, 2, 3, 4, 5


@njit(cache=True, error_model="numpy")
def newton_lanes(Y, DS, C, kappa, const, beta, gamma, atol, rtol, maxit, exact, path, nu, todo, status, iters, info,
                 width):
    """Damped Newton on f (or, with ``path``, HTL00's phase I) for every problem b with todo[b], Y[b] updated in place.

    Without ``path``: :func:`graspcli.forces.lmi.newton.newton` with t = 1
    on problem b's (D, C[b]); ``info[b]`` receives its (f, λ², active rows),
    ``status[b]``, ``iters[b]`` its outcome. With ``path``:
    :func:`graspcli.forces.lmi.newton.path_following` with stop_index the
    last variable (σ), rtol 0, ν = ``nu``, centring by Newton with the exact
    line search and tolerance ``atol``; ``iters[b]`` counts Newton
    iterations, ``info`` is not written. ``width`` problems side by side.
    """
    B, n = Y.shape
    order = np.nonzero(todo)[0]
    count = order.shape[0]
    if count == 0:
        return
    W = max(1, min(width, count))
    nl = DS[0].shape[1]
    nr = DS[5].shape[1]
    Dl = lane_data(DS, W)
    c = np.empty((n, W))
    y = np.empty((n, W))
    ye = np.empty((n, W))  # where the pass evaluates
    d = np.empty((n, W))
    rhs = np.empty((n, W))
    sol = np.empty((n, W))
    g = np.empty((n, W))
    H = np.empty((n, n, W))
    L = np.empty((n, n, W))
    work = evaluate_work(n, W)
    lw = line_work(nl, nr, W)
    fe = np.empty(W)
    acte = np.zeros(W, dtype=np.int64)
    bad = np.empty(W, dtype=np.bool_)
    f = np.zeros(W)
    act = np.zeros(W, dtype=np.int64)
    lam2 = np.zeros(W)
    out = np.zeros((W, 3))
    t = np.ones(W)
    alpha = np.zeros(W)  # HHM02's trial step
    asol = np.zeros(W)  # the line search's step
    amax = np.zeros(W)
    acap = np.zeros(W)
    acc = np.empty(W)
    ok = np.empty(W, dtype=np.bool_)
    need = np.zeros(W, dtype=np.bool_)
    want = np.zeros(W, dtype=np.bool_)
    mode = np.full(W, _IDLE, dtype=np.int64)
    task = np.zeros(W, dtype=np.int64)
    lit = np.zeros(W, dtype=np.int64)  # Newton iterations of the lane's current Newton run
    tries = np.zeros(W, dtype=np.int64)  # HHM02's backtracking halvings
    total = np.zeros(W, dtype=np.int64)  # phase I: Newton iterations over every centring
    outer = np.zeros(W, dtype=np.int64)  # phase I: centrings
    lane = np.full(W, -1, dtype=np.int64)
    stop = n - 1
    nxt = 0
    for p in range(W):
        nxt = _load(p, order, nxt, Y, DS, C, Dl, c, y, ye, kappa, const, nu, path, t, out, info, mode, task, lit,
                    total, outer, lane)
    while True:
        if nxt >= count and W > 1:
            busy = 0
            for p in range(W):
                busy += mode[p] != _IDLE
            if busy <= W // TAIL_FRACTION:
                # the batch's last few problems: lanes would mostly idle, so each is solved again from its
                # start (Y[b] is written only when a lane retires) by the per-problem kernel, same arithmetic
                for p in range(W):
                    if mode[p] != _IDLE:
                        _solve_one(lane[p], Y, DS, C, kappa, const, beta, gamma, atol, rtol, maxit, exact, path, nu,
                                   status, iters, info)
                break
        evaluate_lanes(ye, Dl, c, kappa, t, beta, gamma, 2, g, H, fe, acte, bad, work)
        busy = False
        anysolve = False
        for p in range(W):
            task[p] = _NONE
            need[p] = False
            m = mode[p]
            if m == _IDLE:
                continue
            busy = True
            if m == _START:
                f[p] = fe[p]
                act[p] = acte[p]
                if f[p] == _INF:
                    nxt = _finish(p, INFEASIBLE, 0, order, nxt, Y, DS, C, Dl, c, y, ye, kappa, const, nu, path, t, out,
                                  info, mode, task, lit, total, outer, lane, status, iters, stop, maxit)
                    continue
                if exact == 1:
                    task[p] = _RESCALE
                else:
                    lit[p] = 0
                    task[p] = _SOLVE
            elif m == _ITER:
                f[p] = fe[p]
                act[p] = acte[p]
                if lit[p] == maxit:
                    out[p, 0], out[p, 1], out[p, 2] = f[p], lam2[p], act[p]
                    nxt = _finish(p, MAXITER, maxit, order, nxt, Y, DS, C, Dl, c, y, ye, kappa, const, nu, path, t, out,
                                  info, mode, task, lit, total, outer, lane, status, iters, stop, maxit)
                    continue
                task[p] = _SOLVE
            elif m == _TRIAL:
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
                        nxt = _finish(p, MAXITER, maxit, order, nxt, Y, DS, C, Dl, c, y, ye, kappa, const, nu, path, t,
                                      out, info, mode, task, lit, total, outer, lane, status, iters, stop, maxit)
                        continue
                    task[p] = _SOLVE
                else:
                    alpha[p] *= 0.5
                    tries[p] += 1
                    if tries[p] == 60:
                        nxt = _finish(p, STALLED, lit[p], order, nxt, Y, DS, C, Dl, c, y, ye, kappa, const, nu, path,
                                      t, out, info, mode, task, lit, total, outer, lane, status, iters, stop, maxit)
                        continue
                    for i in range(n):
                        ye[i, p] = y[i, p] + alpha[p] * d[i, p]
            else:  # _PRED: the central path's tangent at y
                task[p] = _PREDICT
            if task[p] == _SOLVE:
                need[p] = True
                anysolve = True
            elif task[p] == _PREDICT:
                anysolve = True
        if not busy:
            break
        if anysolve:
            safe_cholesky_lanes(H, L, need, ok, acc)
            for i in range(n):
                for p in range(W):
                    # the predictor solves H dy = −(c + κ y) (∇f₀ at t = 1, not ∇f)
                    rhs[i, p] = g[i, p] if task[p] != _PREDICT else -(c[i, p] + kappa * y[i, p])
            # into a scratch: a lane still backtracking keeps its direction d
            chol_solve_lanes(L, rhs, sol, acc)
            for p in range(W):
                acc[p] = 0.0
            for i in range(n):
                for p in range(W):
                    acc[p] -= g[i, p] * (-sol[i, p])
        anyline = False
        for p in range(W):
            if task[p] == _SOLVE:
                if not ok[p]:
                    out[p, 0], out[p, 1], out[p, 2] = f[p], _INF, act[p]
                    nxt = _finish(p, STALLED, lit[p], order, nxt, Y, DS, C, Dl, c, y, ye, kappa, const, nu, path, t,
                                  out, info, mode, task, lit, total, outer, lane, status, iters, stop, maxit)
                    continue
                for i in range(n):
                    d[i, p] = -sol[i, p]
                lam2[p] = acc[p]
                out[p, 0], out[p, 1], out[p, 2] = f[p], lam2[p], act[p]
                if lam2[p] <= 2.0 * (atol + rtol * abs(f[p])):
                    nxt = _finish(p, OK, lit[p], order, nxt, Y, DS, C, Dl, c, y, ye, kappa, const, nu, path, t, out,
                                  info, mode, task, lit, total, outer, lane, status, iters, stop, maxit)
                    continue
                if exact == 1:
                    task[p] = _STEP
                    acap[p] = _INF
                    anyline = True
                else:
                    lam = math.sqrt(lam2[p])
                    alpha[p] = 2.0 / (1.0 + 2.0 * lam + math.sqrt(1.0 + 4.0 * lam))
                    tries[p] = 0
                    for i in range(n):
                        ye[i, p] = y[i, p] + alpha[p] * d[i, p]
                    mode[p] = _TRIAL
            elif task[p] == _PREDICT:
                if ok[p]:
                    step = 19.0 * t[p]
                    for i in range(n):
                        d[i, p] = sol[i, p] * step
                    task[p] = _PREDSTEP
                    acap[p] = _INF
                    anyline = True
                else:  # no predictor where H is not numerically positive definite
                    nxt = _centre_again(p, order, nxt, Y, DS, C, Dl, c, y, ye, kappa, const, nu, path, t, out, info,
                                        mode, task, lit, total, outer, lane, status, iters, maxit)
            elif task[p] == _RESCALE:
                for i in range(n):
                    d[i, p] = -y[i, p]
                acap[p] = 1.0
                anyline = True
        if not anyline:
            continue
        for p in range(W):
            want[p] = task[p] == _STEP or task[p] == _RESCALE
        exact_line_search_lanes(want, y, d, Dl, c, kappa, t, beta, gamma, acap, asol, amax, lw, f, want)
        for p in range(W):
            tk = task[p]
            if tk == _RESCALE:
                for i in range(n):
                    y[i, p] += asol[p] * d[i, p]
                    ye[i, p] = y[i, p]
                lit[p] = 0
                mode[p] = _ITER
            elif tk == _STEP:
                if asol[p] == 0.0:
                    nxt = _finish(p, STALLED, lit[p], order, nxt, Y, DS, C, Dl, c, y, ye, kappa, const, nu, path, t,
                                  out, info, mode, task, lit, total, outer, lane, status, iters, stop, maxit)
                    continue
                for i in range(n):
                    y[i, p] += asol[p] * d[i, p]
                    ye[i, p] = y[i, p]
                if path and y[stop, p] < 0.0:
                    nxt = _finish(p, OK, lit[p] + 1, order, nxt, Y, DS, C, Dl, c, y, ye, kappa, const, nu, path, t,
                                  out, info, mode, task, lit, total, outer, lane, status, iters, stop, maxit)
                    continue
                lit[p] += 1
                mode[p] = _ITER
            elif tk == _PREDSTEP:
                a = 1.0 if amax[p] > 1.0 / 0.9 else 0.9 * amax[p]
                for i in range(n):
                    y[i, p] += a * d[i, p]
                nxt = _centre_again(p, order, nxt, Y, DS, C, Dl, c, y, ye, kappa, const, nu, path, t, out, info, mode,
                                    task, lit, total, outer, lane, status, iters, maxit)


@njit(cache=True, error_model="numpy")
def _solve_one(b, Y, DS, C, kappa, const, beta, gamma, atol, rtol, maxit, exact, path, nu, status, iters, info):
    """Problem b by the per-problem kernel: :func:`newton_all`'s or :func:`initial_points`' body."""
    D = problem(DS, b)
    if path:
        out = np.zeros(2)
        st, it = path_following(Y[b], D, C[b], kappa, const, nu, 0.0, maxit, Y.shape[1] - 1, out)
    else:
        st, it = newton(Y[b], D, C[b], kappa, 1.0, beta, gamma, atol, rtol, maxit, exact, info[b])
    status[b] = st
    iters[b] = it


@njit(cache=True, error_model="numpy")
def _load(p, order, nxt, Y, DS, C, Dl, c, y, ye, kappa, const, nu, path, t, out, info, mode, task, lit, total, outer,
          lane):
    """The next problem of ``order`` into lane p (idle when none is left); returns the new position in ``order``."""
    task[p] = _NONE
    if nxt >= order.shape[0]:
        mode[p] = _IDLE
        lane[p] = -1
        return nxt
    b = order[nxt]
    lane[p] = b
    load_data(p, b, DS, C, Dl, c)
    n = Y.shape[1]
    for i in range(n):
        y[i, p] = Y[b, i]
        ye[i, p] = Y[b, i]
    mode[p] = _START
    lit[p] = 0
    total[p] = 0
    outer[p] = 0
    if path:
        f0 = const
        for i in range(n):
            f0 += c[i, p] * y[i, p] + 0.5 * kappa * y[i, p] * y[i, p]
        t[p] = nu / max(abs(f0), PATH_START_FLOOR)
    else:
        t[p] = 1.0
        for k in range(3):
            out[p, k] = info[b, k]
    return nxt + 1


@njit(cache=True, error_model="numpy")
def _retire(p, st, its, order, nxt, Y, DS, C, Dl, c, y, ye, kappa, const, nu, path, t, out, info, mode, task, lit, total,
            outer, lane, status, iters):
    """Store lane p's problem (y, status, iterations, and without ``path`` its info) and load the next one."""
    b = lane[p]
    for i in range(Y.shape[1]):
        Y[b, i] = y[i, p]
    status[b] = st
    iters[b] = its
    if not path:
        for k in range(3):
            info[b, k] = out[p, k]
    return _load(p, order, nxt, Y, DS, C, Dl, c, y, ye, kappa, const, nu, path, t, out, info, mode, task, lit, total,
                 outer, lane)


@njit(cache=True, error_model="numpy")
def _finish(p, st, its, order, nxt, Y, DS, C, Dl, c, y, ye, kappa, const, nu, path, t, out, info, mode, task, lit, total,
            outer, lane, status, iters, stop, maxit):
    """Lane p's Newton run ended with (st, its): without ``path`` the problem is done; in phase I,
    :func:`graspcli.forces.lmi.newton.path_following`'s tests after a centring decide."""
    if not path:
        return _retire(p, st, its, order, nxt, Y, DS, C, Dl, c, y, ye, kappa, const, nu, path, t, out, info, mode, task,
                       lit, total, outer, lane, status, iters)
    total[p] += its
    code = -1
    if st == INFEASIBLE:
        code = INFEASIBLE
    elif y[stop, p] < 0.0:
        code = OK
    elif y[stop, p] - nu / t[p] > 0.0:
        code = INFEASIBLE
    elif st != OK and st != STALLED:
        code = st
    elif total[p] > 20 * maxit:
        code = MAXITER
    if code >= 0:
        return _retire(p, code, total[p], order, nxt, Y, DS, C, Dl, c, y, ye, kappa, const, nu, path, t, out, info, mode,
                       task, lit, total, outer, lane, status, iters)
    mode[p] = _PRED  # the predictor evaluates at y next pass
    task[p] = _NONE
    for i in range(Y.shape[1]):
        ye[i, p] = y[i, p]
    return nxt


@njit(cache=True, error_model="numpy")
def _centre_again(p, order, nxt, Y, DS, C, Dl, c, y, ye, kappa, const, nu, path, t, out, info, mode, task, lit, total,
                  outer, lane, status, iters, maxit):
    """Phase I after a predictor: t ← 20 t and the next centring (or the end of 200 centrings)."""
    t[p] *= 20.0
    outer[p] += 1
    task[p] = _NONE
    if outer[p] == 200:
        return _retire(p, MAXITER, total[p], order, nxt, Y, DS, C, Dl, c, y, ye, kappa, const, nu, path, t, out, info,
                       mode, task, lit, total, outer, lane, status, iters)
    for i in range(Y.shape[1]):
        ye[i, p] = y[i, p]
    mode[p] = _START
    lit[p] = 0
    return nxt


def newton_all_lanes(Y, DS, C, kappa, beta, gamma, atol, rtol, maxit, exact, todo, status, iters, info, width=LANES):
    """:func:`graspcli.forces.lmi.newton.newton_all` in lanes (same arguments, same results)."""
    newton_lanes(Y, DS, C, kappa, 0.0, beta, gamma, atol, rtol, maxit, exact, False, 0.0, todo, status, iters, info,
                 width)


def initial_points_lanes(Y, DS, todo, nu, maxit, status, iters, width=LANES):
    """:func:`graspcli.forces.lmi.newton.initial_points` in lanes (same arguments, same results)."""
    from graspcli.tol import PATH_CENTRING_TOL

    B, n1 = Y.shape
    C = np.zeros((B, n1))
    C[:, n1 - 1] = 1.0
    info = np.zeros((0, 3))
    newton_lanes(Y, DS, C, 0.0, 0.0, 1.0, 0.0, PATH_CENTRING_TOL, 0.0, maxit, 1, True, nu, todo, status, iters, info,
                 width)
