r"""``dikin``: the Dikin-type algorithm of BFM98 (MLS §5.6, Algorithm 1).

Buss, Faybusovich & Moore (1998) move P against the gradient of Φ on the
constraint subspace T, normalised in the Dikin (Riemannian) norm
‖ξ‖_g = √tr(P⁻¹ξP⁻¹ξ), with a line search for the best α ∈ [0, 1):

.. math:: P_{k+1} = P_k - α_k \frac{∇Φ(P_k)}{\lVert ∇Φ(P_k)\rVert_g}

Any α < 1 stays inside the Dikin ellipsoid {ξ : ‖ξ‖_g < 1} and so keeps
P ≻ 0. The lecture notes write the step with the Euclidean (Frobenius)
gradient ∇_TΦ; this kernel takes the gradient in the same Dikin metric g
that normalises it (Dikin's affine scaling: in y, d = −H_g⁻¹∇f with H_g the
Hessian of −log det P, including every limit row), because the Euclidean
step was measured to need over 200 000 iterations when torque limits nearly
bind. For the analytic centre H_g is Φ's own Hessian, so the iteration is
Newton's with a Dikin-capped exact line search; for the DEXMART barrier it is
a well-scaled first-order method.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from graspcli.forces.lmi import barrier, lane_barrier, linalg
from graspcli.forces.lmi.status import MAXITER, OK, STALLED
from graspcli.forces.solvers.newton import objective_weights
from graspcli.tol import DIKIN_STEP_CAP, GFO_FIRST_ORDER_MAXIT, GFO_FIRST_ORDER_TOL

METHOD = "dikin"

#: Steps between two evaluations of the stopping test.
CHECK_EVERY = 10


@njit(cache=True, error_model="numpy")
def dikin_norm2(zb, dzb, sr, dsr):
    """tr(P⁻¹ΔP P⁻¹ΔP) for ΔP along dz, ds: the Hessian of −log det P (all rows)."""
    acc = 0.0
    for b in range(zb.shape[0]):
        z0, z1, z2, z3 = zb[b, 0], zb[b, 1], zb[b, 2], zb[b, 3]
        q = z0 * z0 - z1 * z1 - z2 * z2 - z3 * z3
        jd = z0 * dzb[b, 0] - z1 * dzb[b, 1] - z2 * dzb[b, 2] - z3 * dzb[b, 3]
        dd = dzb[b, 0] * dzb[b, 0] - dzb[b, 1] * dzb[b, 1] - dzb[b, 2] * dzb[b, 2] - dzb[b, 3] * dzb[b, 3]
        acc += -2.0 * dd / q + 4.0 * jd * jd / (q * q)
    for r in range(sr.shape[0]):
        acc += (dsr[r] / sr[r]) ** 2
    return acc


@njit(cache=True, error_model="numpy")
def dikin(y, D, c, kappa, beta, gamma, tol, maxit, out):
    """BFM98 from a strictly admissible y (in place); returns (status, iterations)."""
    Z0, NL, KL, EL, LL, S0, NR, LR, BAND = D
    n = y.shape[0]
    nl, nr = Z0.shape[0], S0.shape[0]
    every_row = (Z0, NL, KL, EL, LL, S0, NR, LR, np.full(nr, np.inf))  # the Dikin metric sees all of P
    zero = np.zeros(n)
    g = np.empty(n)
    H = np.empty((n, n))
    gm = np.empty(n)
    Hm = np.empty((n, n))
    L = np.empty((n, n))
    d = np.empty(n)
    w = np.empty(n)
    zb, dzb, sr, dsr = barrier.line_workspace(nl, nr)
    # for the analytic centre with every row always active, f's own Hessian is the metric
    own_metric = beta == 1.0 and gamma == 0.0 and kappa == 0.0
    for r in range(nr):
        if BAND[r] != np.inf:
            own_metric = False
    barrier.rescale(y, D, c, kappa, 1.0, beta, gamma, zb, dzb, sr, dsr, d)
    for it in range(maxit):
        if own_metric:
            f, active = barrier.evaluate(y, D, c, kappa, 1.0, beta, gamma, 2, g, Hm)
        else:
            f, active = barrier.evaluate(y, D, c, kappa, 1.0, beta, gamma, 1, g, H)
            barrier.evaluate(y, every_row, zero, 0.0, 0.0, 1.0, 0.0, 2, gm, Hm)
        if not linalg.safe_cholesky(Hm, L):
            return STALLED, it
        linalg.chol_solve(L, g, d)
        dec = 0.0
        for i in range(n):
            d[i] = -d[i]
            dec -= g[i] * d[i]
        if it % CHECK_EVERY == 0 or dec <= 2.0 * tol * (1.0 + abs(f)):
            lam2 = dec if own_metric else barrier.newton_decrement(y, D, c, kappa, 1.0, beta, gamma, gm, H, L, w)
            out[0], out[1], out[2] = f, lam2, active
            if lam2 <= 2.0 * tol * (1.0 + abs(f)):
                return OK, it
        if own_metric:  # ‖d‖²_g = dᵀ H d = gᵀH⁻¹g
            nrm = math.sqrt(dec)
        else:
            barrier.line_setup(y, d, D, zb, dzb, sr, dsr)
            nrm = math.sqrt(dikin_norm2(zb, dzb, sr, dsr))
        if not nrm > 0.0:
            return STALLED, it
        for i in range(n):
            d[i] /= nrm
        alpha = barrier.exact_line_search(y, d, D, c, kappa, 1.0, beta, gamma, zb, dzb, sr, dsr, DIKIN_STEP_CAP)
        if alpha == 0.0:
            lam2 = dec if own_metric else barrier.newton_decrement(y, D, c, kappa, 1.0, beta, gamma, gm, H, L, w)
            out[0], out[1], out[2] = f, lam2, active
            return (OK if lam2 <= 2.0 * tol * (1.0 + abs(f)) else STALLED), it
        for i in range(n):
            y[i] += alpha * d[i]
    return MAXITER, maxit


@njit(cache=True, error_model="numpy")
def dikin_all(Y, DS, C, kappa, beta, gamma, tol, maxit, todo, status, iters, info):
    for b in range(Y.shape[0]):
        if todo[b]:
            status[b], iters[b] = dikin(Y[b], linalg.problem(DS, b), C[b], kappa, beta, gamma, tol, maxit, info[b])


@njit(cache=True, error_model="numpy")
def dikin_norm2_lanes(zb, dzb, sr, dsr, out):
    """:func:`dikin_norm2` in every lane (the lane being the last axis)."""
    W = out.shape[0]
    for p in range(W):
        out[p] = 0.0
    for b in range(zb.shape[0]):
        for p in range(W):
            z0, z1, z2, z3 = zb[b, 0, p], zb[b, 1, p], zb[b, 2, p], zb[b, 3, p]
            q = z0 * z0 - z1 * z1 - z2 * z2 - z3 * z3
            jd = z0 * dzb[b, 0, p] - z1 * dzb[b, 1, p] - z2 * dzb[b, 2, p] - z3 * dzb[b, 3, p]
            dd = dzb[b, 0, p] * dzb[b, 0, p] - dzb[b, 1, p] * dzb[b, 1, p] - dzb[b, 2, p] * dzb[b, 2, p] - dzb[b, 3, p] * dzb[b, 3, p]
            out[p] += -2.0 * dd / q + 4.0 * jd * jd / (q * q)
    for r in range(sr.shape[0]):
        for p in range(W):
            out[p] += (dsr[r, p] / sr[r, p]) ** 2


_START, _ITER, _IDLE = 0, 1, 2


@njit(cache=True, error_model="numpy")
def dikin_lanes(Y, DS, C, kappa, beta, gamma, tol, maxit, todo, status, iters, info, width):
    """:func:`dikin_all` with ``width`` problems side by side in SIMD lanes (same results bit for bit).

    The lanes of :mod:`graspcli.forces.lmi.lane_barrier`: each pass takes
    every busy lane one BFM98 step (a lane just loaded takes the rescaling
    line search of :func:`dikin`'s start), and a lane whose problem has
    finished stores it and takes the next. Where a lane's metric is not f's
    own Hessian, f's Hessian is evaluated every pass (not only every
    CHECK_EVERY steps) so that its Newton decrement is at hand whenever that
    lane's test needs it: the same numbers, computed more often.
    """
    B, n = Y.shape
    order = np.nonzero(todo)[0]
    count = order.shape[0]
    if count == 0:
        return
    W = max(1, min(width, count))
    nl = DS[0].shape[1]
    nr = DS[5].shape[1]
    Dl = lane_barrier.lane_data(DS, W)
    every_row = (Dl[0], Dl[1], Dl[2], Dl[3], Dl[4], Dl[5], Dl[6], Dl[7], np.full((nr, W), np.inf))  # the Dikin metric sees all of P
    c = np.empty((n, W))
    zero = np.zeros((n, W))
    ones = np.ones(W)
    zeros = np.zeros(W)
    y = np.empty((n, W))
    d = np.empty((n, W))
    w = np.empty((n, W))
    g = np.empty((n, W))
    gm = np.empty((n, W))
    H = np.empty((n, n, W))
    Hm = np.empty((n, n, W))
    L = np.empty((n, n, W))
    Ld = np.empty((n, n, W))
    work = lane_barrier.evaluate_work(n, W)
    lw = lane_barrier.line_work(nl, nr, W)
    f = np.empty(W)
    fm = np.empty(W)
    act = np.zeros(W, dtype=np.int64)
    actm = np.zeros(W, dtype=np.int64)
    bad = np.empty(W, dtype=np.bool_)
    dec = np.empty(W)
    lam2d = np.empty(W)  # f's Newton decrement where the metric is not f's Hessian
    nrm = np.empty(W)
    out = np.zeros((W, 3))
    acap = np.empty(W)
    asol = np.empty(W)
    amax = np.empty(W)
    acc = np.empty(W)
    ok = np.empty(W, dtype=np.bool_)
    okd = np.empty(W, dtype=np.bool_)
    need = np.zeros(W, dtype=np.bool_)
    needd = np.zeros(W, dtype=np.bool_)
    want = np.zeros(W, dtype=np.bool_)
    own = np.zeros(W, dtype=np.bool_)
    mode = np.full(W, _IDLE, dtype=np.int64)
    lit = np.zeros(W, dtype=np.int64)
    lane = np.full(W, -1, dtype=np.int64)
    nxt = 0
    for p in range(W):
        nxt = _dikin_load(p, order, nxt, Y, DS, C, Dl, c, y, kappa, beta, gamma, out, info, own, mode, lit, lane)
    while True:
        busy = False
        anyiter = False
        allown = True
        anyown = False
        for p in range(W):
            if mode[p] == _IDLE:
                continue
            busy = True
            if mode[p] == _ITER:
                anyiter = True
                allown = allown and own[p]
                anyown = anyown or own[p]
        if not busy:
            break
        if anyiter:
            # for the analytic centre with every row always active, f's own Hessian is the metric
            lane_barrier.evaluate_lanes(y, Dl, c, kappa, ones, beta, gamma, 2, g, H, f, act, bad, work)
            metric = H
            if not allown:
                lane_barrier.evaluate_lanes(y, every_row, zero, 0.0, zeros, 1.0, 0.0, 2, gm, Hm, fm, actm, bad, work)
                if anyown:
                    for i in range(n):
                        for j in range(n):
                            for p in range(W):
                                Hm[i, j, p] = H[i, j, p] if own[p] else Hm[i, j, p]
                metric = Hm
            for p in range(W):
                need[p] = mode[p] == _ITER
                needd[p] = need[p] and not own[p]
            lane_barrier.safe_cholesky_lanes(metric, L, need, ok, acc)
            lane_barrier.chol_solve_lanes(L, g, d, acc)
            for p in range(W):
                dec[p] = 0.0
            for i in range(n):
                for p in range(W):
                    d[i, p] = -d[i, p]
                    dec[p] -= g[i, p] * d[i, p]
            if not allown:  # barrier.newton_decrement of f at y
                lane_barrier.safe_cholesky_lanes(H, Ld, needd, okd, acc)
                lane_barrier.chol_solve_lanes(Ld, g, w, acc)
                for p in range(W):
                    lam2d[p] = 0.0
                for i in range(n):
                    for p in range(W):
                        lam2d[p] += g[i, p] * w[i, p]
                for p in range(W):
                    if not okd[p]:
                        lam2d[p] = np.inf
                lane_barrier.line_setup_lanes(y, d, Dl, lw[0], lw[1], lw[2], lw[3])
                dikin_norm2_lanes(lw[0], lw[1], lw[2], lw[3], nrm)
        for p in range(W):
            want[p] = False
            if mode[p] == _START:
                for i in range(n):
                    d[i, p] = -y[i, p]
                acap[p] = 1.0
                want[p] = True
                continue
            if mode[p] != _ITER:
                continue
            it = lit[p]
            if not ok[p]:
                nxt = _dikin_retire(p, STALLED, it, order, nxt, Y, DS, C, Dl, c, y, kappa, beta, gamma, out, info, own,
                                    mode, lit, lane, status, iters)
                continue
            fp = f[p]
            if it % CHECK_EVERY == 0 or dec[p] <= 2.0 * tol * (1.0 + abs(fp)):
                lam2 = dec[p] if own[p] else lam2d[p]
                out[p, 0], out[p, 1], out[p, 2] = fp, lam2, act[p]
                if lam2 <= 2.0 * tol * (1.0 + abs(fp)):
                    nxt = _dikin_retire(p, OK, it, order, nxt, Y, DS, C, Dl, c, y, kappa, beta, gamma, out, info, own,
                                        mode, lit, lane, status, iters)
                    continue
            nr_ = math.sqrt(dec[p]) if own[p] else math.sqrt(nrm[p])  # own: ‖d‖²_g = dᵀ H d = gᵀH⁻¹g
            if not nr_ > 0.0:
                nxt = _dikin_retire(p, STALLED, it, order, nxt, Y, DS, C, Dl, c, y, kappa, beta, gamma, out, info, own,
                                    mode, lit, lane, status, iters)
                continue
            for i in range(n):
                d[i, p] /= nr_
            acap[p] = DIKIN_STEP_CAP
            want[p] = True
        lane_barrier.exact_line_search_lanes(want, y, d, Dl, c, kappa, ones, beta, gamma, acap, asol, amax, lw)
        for p in range(W):
            if not want[p]:
                continue
            if mode[p] == _START:
                for i in range(n):
                    y[i, p] += asol[p] * d[i, p]
                mode[p] = _ITER
                lit[p] = 0
                continue
            it = lit[p]
            if asol[p] == 0.0:
                lam2 = dec[p] if own[p] else lam2d[p]
                fp = f[p]
                out[p, 0], out[p, 1], out[p, 2] = fp, lam2, act[p]
                st = OK if lam2 <= 2.0 * tol * (1.0 + abs(fp)) else STALLED
                nxt = _dikin_retire(p, st, it, order, nxt, Y, DS, C, Dl, c, y, kappa, beta, gamma, out, info, own,
                                    mode, lit, lane, status, iters)
                continue
            for i in range(n):
                y[i, p] += asol[p] * d[i, p]
            lit[p] += 1
            if lit[p] == maxit:
                nxt = _dikin_retire(p, MAXITER, maxit, order, nxt, Y, DS, C, Dl, c, y, kappa, beta, gamma, out, info,
                                    own, mode, lit, lane, status, iters)


@njit(cache=True, error_model="numpy")
def _dikin_load(p, order, nxt, Y, DS, C, Dl, c, y, kappa, beta, gamma, out, info, own, mode, lit, lane):
    """The next problem of ``order`` into lane p (idle when none is left); returns the new position in ``order``."""
    if nxt >= order.shape[0]:
        mode[p] = _IDLE
        lane[p] = -1
        return nxt
    b = order[nxt]
    lane[p] = b
    lane_barrier.load_data(p, b, DS, C, Dl, c)
    for i in range(Y.shape[1]):
        y[i, p] = Y[b, i]
    for k in range(3):
        out[p, k] = info[b, k]
    o = beta == 1.0 and gamma == 0.0 and kappa == 0.0
    BAND = DS[8]
    for r in range(BAND.shape[1]):
        if BAND[b, r] != np.inf:
            o = False
    own[p] = o
    mode[p] = _START
    lit[p] = 0
    return nxt + 1


@njit(cache=True, error_model="numpy")
def _dikin_retire(p, st, its, order, nxt, Y, DS, C, Dl, c, y, kappa, beta, gamma, out, info, own, mode, lit, lane,
                  status, iters):
    """Store lane p's problem (y, status, iterations, info) and load the next one."""
    b = lane[p]
    for i in range(Y.shape[1]):
        Y[b, i] = y[i, p]
    status[b] = st
    iters[b] = its
    for k in range(3):
        info[b, k] = out[p, k]
    return _dikin_load(p, order, nxt, Y, DS, C, Dl, c, y, kappa, beta, gamma, out, info, own, mode, lit, lane)


def run(R, Y, todo, status, iters, info) -> None:
    """Solve every problem of R with todo[b] from Y[b] (in place), LANES problems side by side."""
    beta, gamma = objective_weights(R.programs[0].objective)
    dikin_lanes(Y, R.D, R.c, R.kappa, beta, gamma, GFO_FIRST_ORDER_TOL, GFO_FIRST_ORDER_MAXIT, todo, status, iters, info,
                lane_barrier.LANES)

