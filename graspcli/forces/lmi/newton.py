"""Compiled Newton's method and barrier path following on the LMI barrier (one problem per call).

:func:`newton` minimises the f of :mod:`graspcli.forces.lmi.barrier` from a
strictly admissible point (HHM02's step or an exact line search);
:func:`path_following` follows the central path of a linear objective, which
is HTL00's phase I (:func:`initial_points`); :func:`newton_all` runs Newton
over a stacked batch.
"""
from __future__ import annotations

import math

import numpy as np

from graspcli.forces.lmi.barrier import evaluate, exact_line_search, line_setup, line_workspace, max_step, rescale
from graspcli.forces.lmi.linalg import chol_solve, cholesky, problem, safe_cholesky
from graspcli.forces.lmi.status import INFEASIBLE, MAXITER, OK, STALLED
from graspcli.kernel_cache import njit
from graspcli.tol import (
    NEWTON_ROUNDING_DECREMENT,
    NEWTON_ROUNDING_RTOL,
    PATH_CENTRING_TOL,
    PATH_FINAL_CENTRING_TOL,
    PATH_START_FLOOR,
)

_INF = math.inf


@njit(cache=True, error_model="numpy")
def newton(y, D, c, kappa, t, beta, gamma, atol, rtol, maxit, exact, out, stop_index=-1):
    """Damped Newton on f from a strictly admissible y (updated in place).

    ``exact`` = 0: the step of HHM02, α = 2 / (1 + 2λ + √(1 + 4λ)) (the
    seeds' (1 + 2λ − √(1 + 4λ)) / (2λ²) in a form free of cancellation) with
    λ the Newton decrement; it keeps P ≻ 0 and decreases a self-concordant f,
    and a backtracking safeguard covers the barrier objective, which is not.
    ``exact`` = 1: exact line search along the Newton direction (HTL00's
    interior-point centring). Stops when λ²/2 ≤ atol + rtol·|f|, which bounds
    f − f* for a self-concordant f, or, with ``stop_index`` ≥ 0, as soon as
    y[stop_index] < 0 (HTL00's phase I needs a strictly interior point, not
    a centred one).

    ``out`` receives (f, λ², active rows). Returns (status, iterations).
    """
    n = y.shape[0]
    nl = D[0].shape[0]
    nr = D[5].shape[0]
    g = np.empty(n)
    H = np.empty((n, n))
    L = np.empty((n, n))
    d = np.empty(n)
    yt = np.empty(n)
    zb, dzb, sr, dsr = line_workspace(nl, nr)
    f, active = evaluate(y, D, c, kappa, t, beta, gamma, 2, g, H)
    if f == _INF:
        return INFEASIBLE, 0
    if exact == 1:
        # HHM02's damped step handles a far start by itself (measured: fewer
        # iterations without this); the exact search is better off near the load's scale
        rescale(y, D, c, kappa, t, beta, gamma, zb, dzb, sr, dsr, d)
        f, active = evaluate(y, D, c, kappa, t, beta, gamma, 2, g, H)
    for it in range(maxit):
        if not safe_cholesky(H, L):
            out[0], out[1], out[2] = f, _INF, active
            return STALLED, it
        chol_solve(L, g, d)
        lam2 = 0.0
        for i in range(n):
            d[i] = -d[i]
            lam2 -= g[i] * d[i]
        out[0], out[1], out[2] = f, lam2, active
        if lam2 <= 2.0 * (atol + rtol * abs(f)):
            return OK, it
        if exact == 1:
            alpha = exact_line_search(y, d, D, c, kappa, t, beta, gamma, zb, dzb, sr, dsr, _INF)
            if alpha == 0.0:
                return STALLED, it
            for i in range(n):
                y[i] += alpha * d[i]
        else:
            lam = math.sqrt(lam2)
            alpha = 2.0 / (1.0 + 2.0 * lam + math.sqrt(1.0 + 4.0 * lam))
            accepted = False
            for _ in range(60):
                for i in range(n):
                    yt[i] = y[i] + alpha * d[i]
                # g and H at the trial point: the step is almost always accepted, and then they are the next ones
                fn, act = evaluate(yt, D, c, kappa, t, beta, gamma, 2, g, H)
                # Armijo, or a rounding-level step once λ² is tiny
                if fn <= f - 0.25 * alpha * lam2 or (lam2 < NEWTON_ROUNDING_DECREMENT and fn <= f + NEWTON_ROUNDING_RTOL * abs(f)):
                    accepted = True
                    break
                alpha *= 0.5
            if not accepted:
                return STALLED, it
            for i in range(n):
                y[i] = yt[i]
            f, active = fn, act
        if stop_index >= 0 and y[stop_index] < 0.0:
            if exact == 1:
                f, active = evaluate(y, D, c, kappa, t, beta, gamma, 0, g, H)
            out[0], out[1], out[2] = f, lam2, active
            return OK, it + 1
        if exact == 1:
            f, active = evaluate(y, D, c, kappa, t, beta, gamma, 2, g, H)
    out[0], out[1], out[2] = f, lam2, active
    return MAXITER, maxit


@njit(cache=True, error_model="numpy")
def path_following(y, D, c, kappa, const, nu, rtol, maxit, stop_index, out):
    """Barrier path following for min c·y + κ/2‖y‖² over P(y) ≻ 0 (Boyd & Vandenberghe §11.3); HTL00's phase I.

    Centres t·f₀ − log det P with :func:`newton` for t growing by a factor 20,
    predicting each new centre along the central path's tangent
    dy/dt = −H⁻¹∇f₀. The centred point at t is ν/t-suboptimal, so the loop
    stops when ν/t ≤ rtol·|f₀ + const|. With ``stop_index`` ≥ 0 (the HTL00
    phase-I problem, whose variable y[stop_index] is the shift σ of
    P + σI ⪰ 0) it stops as soon as σ < 0 (y is then strictly interior),
    checked after every Newton step rather than after each centring, and
    reports infeasibility once σ − ν/t > 0 (a lower bound on σ*).

    ``out`` receives (f₀ + const, ν/t). Returns (status, Newton iterations).
    """
    n = y.shape[0]
    g = np.empty(n)
    H = np.empty((n, n))
    L = np.empty((n, n))
    dy = np.empty(n)
    g0 = np.empty(n)
    nl = D[0].shape[0]
    nr = D[5].shape[0]
    zb, dzb, sr, dsr = line_workspace(nl, nr)
    info = np.zeros(3)
    f0 = const
    for i in range(n):
        f0 += c[i] * y[i] + 0.5 * kappa * y[i] * y[i]
    t = nu / max(abs(f0), PATH_START_FLOOR)
    total = 0
    for outer in range(200):
        status, its = newton(y, D, c, kappa, t, 1.0, 0.0, PATH_CENTRING_TOL, 0.0, maxit, 1, info, stop_index)
        total += its
        if status == INFEASIBLE:
            return INFEASIBLE, total
        f0 = const
        for i in range(n):
            f0 += c[i] * y[i] + 0.5 * kappa * y[i] * y[i]
        out[0], out[1] = f0, nu / t
        if stop_index >= 0:
            if y[stop_index] < 0.0:
                return OK, total
            if y[stop_index] - nu / t > 0.0:
                return INFEASIBLE, total
        elif nu / t <= rtol * max(abs(f0), 1e-300):
            # one tight re-centring makes the ν/t bound hold to rounding
            status, its = newton(y, D, c, kappa, t, 1.0, 0.0, PATH_FINAL_CENTRING_TOL, 0.0, maxit, 1, info)
            total += its
            f0 = const
            for i in range(n):
                f0 += c[i] * y[i] + 0.5 * kappa * y[i] * y[i]
            out[0] = f0
            return OK, total
        if status != OK and status != STALLED:
            return status, total
        if total > 20 * maxit:
            return MAXITER, total
        # predictor: y(μt) ≈ y(t) + (μ − 1) t · dy/dt
        evaluate(y, D, c, kappa, t, 1.0, 0.0, 2, g, H)
        if cholesky(H, L):
            for i in range(n):
                g0[i] = -(c[i] + kappa * y[i])
            chol_solve(L, g0, dy)
            step = 19.0 * t
            for i in range(n):
                dy[i] *= step
            line_setup(y, dy, D, zb, dzb, sr, dsr)
            amax = max_step(zb, dzb, sr, dsr)
            a = 1.0 if amax > 1.0 / 0.9 else 0.9 * amax
            for i in range(n):
                y[i] += a * dy[i]
        t *= 20.0
    return MAXITER, total


@njit(cache=True, error_model="numpy")
def initial_points(Y, DS, todo, nu, maxit, status, iters):
    """HTL00 Problem 5 for every problem b with todo[b]: min σ s.t. P(y) + σI ⪰ 0.

    DS is the phase-I batch (variables (y, σ), one extra bounding row), Y
    holds the start (0, σ₀) with σ₀ = −λmin(P(x₀)) + β; on success Y[b] is
    strictly interior for the original problem.
    """
    n1 = Y.shape[1]
    c = np.zeros(n1)
    c[n1 - 1] = 1.0
    out = np.zeros(2)
    for b in range(Y.shape[0]):
        if not todo[b]:
            continue
        st, it = path_following(Y[b], problem(DS, b), c, 0.0, 0.0, nu, 0.0, maxit, n1 - 1, out)
        status[b] = st
        iters[b] = it


@njit(cache=True, error_model="numpy")
def newton_all(Y, DS, C, kappa, beta, gamma, atol, rtol, maxit, exact, todo, status, iters, info):
    """:func:`newton` over every problem b with todo[b] (Y updated in place)."""
    for b in range(Y.shape[0]):
        if todo[b]:
            st, it = newton(Y[b], problem(DS, b), C[b], kappa, 1.0, beta, gamma, atol, rtol, maxit, exact, info[b])
            status[b] = st
            iters[b] = it
