"""Compiled LMI barrier in SIMD lanes: f and its derivatives, Cholesky, and the exact line search for W problems at once.

The per-problem kernels of :mod:`graspcli.forces.lmi.barrier` and
:mod:`graspcli.forces.lmi.linalg`, with every array carrying the problem
(lane) as its last, contiguous axis, so that each inner loop runs over lanes
and compiles to SIMD instructions (the layout of the batched SOCP kernel,
:func:`graspcli.forces.solvers.batched.pd_socp_lanes`). A lane's data tuple
``Dl`` is the problem's ``D`` (see :mod:`graspcli.forces.lmi.barrier`) with a
trailing lane axis: Z0 (nl, 4, W), NL (nl, 4, n, W), EL (nl, n, W), LL (nl, 4, W),
S0 (nr, W), NR (nr, n, W), LR (nr, W), BAND (nr, W), but for KL, which is
left empty: its entries NLᵀ J NL are formed from NL where they are used, by
the expression of :func:`graspcli.forces.lmi.linalg.assemble` (the same
bits: NL never holds −0, the one value for which the bordered phase-I KL
could differ), which moves a third of the data less.

Each lane's arithmetic is the per-problem kernel's, operation for operation
and in the same order (no fast-math, no contraction into fused
multiply-adds), so a lane gives the same bits as one problem per call. Where
a per-problem kernel returns early (a point outside P ≻ 0), a lane is
flagged instead and keeps computing values that are never read; where it
skips a term (an inactive row), a lane keeps its value by a select, not by
adding zero (which would turn −0 into +0).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from graspcli.forces.lmi.barrier import row_terms
from graspcli.tol import HESSIAN_SHIFT_MAX, HESSIAN_SHIFT_MIN, LINE_SEARCH_SLOPE_RTOL, LINE_SEARCH_STEP_RTOL

_INF = math.inf

#: Problems the LMI lane kernels iterate side by side (the lane axis of their work arrays).
#: 16 was the fastest of 8, 16, 32 in benchmarks/gfo.py.
LANES = 16


@njit(cache=True, error_model="numpy")
def lane_data(DS, W):
    """Empty lane arrays (Z0, NL, KL, EL, LL, S0, NR, LR, BAND) for W lanes of the stacked batch DS."""
    nl = DS[0].shape[1]
    n = DS[1].shape[3]
    nr = DS[5].shape[1]
    return (np.empty((nl, 4, W)), np.empty((nl, 4, n, W)), np.empty((0, 0, 0, W)), np.empty((nl, n, W)),
            np.empty((nl, 4, W)), np.empty((nr, W)), np.empty((nr, n, W)), np.empty((nr, W)), np.empty((nr, W)))


@njit(cache=True, error_model="numpy")
def load_data(p, b, DS, C, Dl, c):
    """Problem b of the stacked batch (DS, C) into lane p of (Dl, c)."""
    Z0, NL, KL, EL, LL, S0, NR, LR, BAND = Dl
    Z0a, NLa, KLa, ELa, LLa, S0a, NRa, LRa, BANDa = DS
    nl, n, nr = Z0.shape[0], c.shape[0], S0.shape[0]
    for k in range(nl):
        for a in range(4):
            Z0[k, a, p] = Z0a[b, k, a]
            LL[k, a, p] = LLa[b, k, a]
            for i in range(n):
                NL[k, a, i, p] = NLa[b, k, a, i]
        for i in range(n):
            EL[k, i, p] = ELa[b, k, i]
    for r in range(nr):
        S0[r, p] = S0a[b, r]
        LR[r, p] = LRa[b, r]
        BAND[r, p] = BANDa[b, r]
        for i in range(n):
            NR[r, i, p] = NRa[b, r, i]
    for i in range(n):
        c[i, p] = C[b, i]


@njit(cache=True, error_model="numpy")
def evaluate_work(n, W):
    """Scratch of :func:`evaluate_lanes`: (z (4, W), v (n, W), per-lane scalars (10, W))."""
    return np.empty((4, W)), np.empty((n, W)), np.empty((10, W))


@njit(cache=True, error_model="numpy")
def evaluate_lanes(y, Dl, c, kappa, t, beta, gamma, order, g, H, f, active, bad, work):
    """:func:`graspcli.forces.lmi.barrier.evaluate` in every lane: f[p] (inf outside P ≻ 0), active[p], and with
    order ≥ 1 g (n, W), with order 2 H (n, n, W). ``t`` (W,) per lane; ``bad`` (W,) receives "outside P ≻ 0"."""
    Z0, NL, KL, EL, LL, S0, NR, LR, BAND = Dl
    n, W = y.shape
    nl = Z0.shape[0]
    nr = S0.shape[0]
    z, v, sc = work
    yy, cy, qq, h, gv, ge, hv, he, vi, s = sc[0], sc[1], sc[2], sc[3], sc[4], sc[5], sc[6], sc[7], sc[8], sc[9]
    for p in range(W):
        yy[p] = 0.0
        cy[p] = 0.0
        bad[p] = False
        active[p] = 0
    for i in range(n):
        for p in range(W):
            yy[p] += y[i, p] * y[i, p]
            cy[p] += c[i, p] * y[i, p]
    for p in range(W):
        f[p] = t[p] * (cy[p] + 0.5 * kappa * yy[p])
    if order >= 1:
        for i in range(n):
            for p in range(W):
                g[i, p] = t[p] * (c[i, p] + kappa * y[i, p])
    if order >= 2:
        for i in range(n):
            for j in range(n):
                for p in range(W):
                    H[i, j, p] = 0.0
            for p in range(W):
                H[i, i, p] = t[p] * kappa
    for b in range(nl):
        for a in range(4):
            for p in range(W):
                z[a, p] = Z0[b, a, p]
        for i in range(n):
            for p in range(W):
                z[0, p] += NL[b, 0, i, p] * y[i, p]
                z[1, p] += NL[b, 1, i, p] * y[i, p]
                z[2, p] += NL[b, 2, i, p] * y[i, p]
                z[3, p] += NL[b, 3, i, p] * y[i, p]
        for p in range(W):
            z0, z1, z2, z3 = z[0, p], z[1, p], z[2, p], z[3, p]
            q = z0 * z0 - z1 * z1 - z2 * z2 - z3 * z3
            qq[p] = q
            bad[p] = bad[p] or z0 <= 0.0 or q <= 0.0
            h[p] = LL[b, 0, p] * z0 + LL[b, 1, p] * z1 + LL[b, 2, p] * z2 + LL[b, 3, p] * z3
        if beta != 0.0:
            for p in range(W):
                f[p] -= beta * math.log(qq[p])
        if gamma != 0.0:
            for p in range(W):
                f[p] += gamma * h[p] / qq[p]
        if order >= 1:
            for i in range(n):  # v = NLᵀ J z
                for p in range(W):
                    v[i, p] = NL[b, 0, i, p] * z[0, p] - NL[b, 1, i, p] * z[1, p] - NL[b, 2, i, p] * z[2, p] - NL[b, 3, i, p] * z[3, p]
            for p in range(W):
                q = qq[p]
                gv[p] = -2.0 * beta / q - 2.0 * gamma * h[p] / (q * q)
            if gamma != 0.0:
                for p in range(W):
                    ge[p] = gamma / qq[p]
                for i in range(n):
                    for p in range(W):
                        g[i, p] += gv[p] * v[i, p] + ge[p] * EL[b, i, p]
            else:
                for i in range(n):
                    for p in range(W):
                        g[i, p] += gv[p] * v[i, p]
            if order >= 2:  # hk of the per-problem kernel is gv (the same expression)
                for p in range(W):
                    q = qq[p]
                    hv[p] = 4.0 * beta / (q * q) + 8.0 * gamma * h[p] / (q * q * q)
                if gamma != 0.0:
                    for p in range(W):
                        q = qq[p]
                        he[p] = -2.0 * gamma / (q * q)
                    for i in range(n):
                        for j in range(i, n):
                            for p in range(W):
                                kl = (NL[b, 0, i, p] * NL[b, 0, j, p] - NL[b, 1, i, p] * NL[b, 1, j, p]
                                      - NL[b, 2, i, p] * NL[b, 2, j, p] - NL[b, 3, i, p] * NL[b, 3, j, p])
                                H[i, j, p] += gv[p] * kl + hv[p] * v[i, p] * v[j, p] + he[p] * (
                                    EL[b, i, p] * v[j, p] + v[i, p] * EL[b, j, p])
                else:
                    for i in range(n):
                        for p in range(W):
                            vi[p] = hv[p] * v[i, p]
                        for j in range(i, n):
                            for p in range(W):
                                kl = (NL[b, 0, i, p] * NL[b, 0, j, p] - NL[b, 1, i, p] * NL[b, 1, j, p]
                                      - NL[b, 2, i, p] * NL[b, 2, j, p] - NL[b, 3, i, p] * NL[b, 3, j, p])
                                H[i, j, p] += gv[p] * kl + vi[p] * v[j, p]
    for r in range(nr):
        for p in range(W):
            s[p] = S0[r, p]
        for i in range(n):
            for p in range(W):
                s[p] += NR[r, i, p] * y[i, p]
        for p in range(W):
            sp = s[p]
            bad[p] = bad[p] or sp <= 0.0
            on = not sp >= BAND[r, p]  # inactive: ψ ≡ 0 beyond the band
            pl, pl1, pl2, pi, pi1, pi2 = row_terms(sp, BAND[r, p])
            if on:
                active[p] += 1
                f[p] += beta * pl + gamma * LR[r, p] * pi
            # per-lane derivative coefficients, used only where the row is on
            gv[p] = beta * pl1 + gamma * LR[r, p] * pi1
            hv[p] = beta * pl2 + gamma * LR[r, p] * pi2
            ge[p] = 1.0 if on else 0.0
        if order >= 1:
            for i in range(n):
                for p in range(W):
                    g[i, p] = g[i, p] + gv[p] * NR[r, i, p] if ge[p] != 0.0 else g[i, p]
            if order >= 2:
                for i in range(n):
                    for j in range(i, n):
                        for p in range(W):
                            H[i, j, p] = H[i, j, p] + hv[p] * NR[r, i, p] * NR[r, j, p] if ge[p] != 0.0 else H[i, j, p]
    if order >= 2:
        for i in range(n):
            for j in range(i):
                for p in range(W):
                    H[i, j, p] = H[j, i, p]
    for p in range(W):
        if bad[p]:
            f[p] = _INF
            active[p] = 0


@njit(cache=True, error_model="numpy")
def cholesky_lanes(H, L, ok, acc):
    """:func:`graspcli.forces.lmi.linalg.cholesky` in every lane; ok[p] False where it fails (L[:, :, p] then unread)."""
    n, _, W = H.shape
    for p in range(W):
        ok[p] = True
    for j in range(n):
        for p in range(W):
            acc[p] = H[j, j, p]
        for k in range(j):
            for p in range(W):
                acc[p] -= L[j, k, p] * L[j, k, p]
        for p in range(W):
            ok[p] = ok[p] and acc[p] > 1e-300
            L[j, j, p] = math.sqrt(acc[p])
        for i in range(j + 1, n):
            for p in range(W):
                acc[p] = H[i, j, p]
            for k in range(j):
                for p in range(W):
                    acc[p] -= L[i, k, p] * L[j, k, p]
            for p in range(W):
                L[i, j, p] = acc[p] / L[j, j, p]
        for i in range(j):
            for p in range(W):
                L[i, j, p] = 0.0


@njit(cache=True, error_model="numpy")
def _cholesky_lane(H, L, p):
    """:func:`graspcli.forces.lmi.linalg.cholesky` of lane p alone."""
    n = H.shape[0]
    for j in range(n):
        acc = H[j, j, p]
        for k in range(j):
            acc -= L[j, k, p] * L[j, k, p]
        if not acc > 1e-300:
            return False
        ljj = math.sqrt(acc)
        L[j, j, p] = ljj
        for i in range(j + 1, n):
            acc = H[i, j, p]
            for k in range(j):
                acc -= L[i, k, p] * L[j, k, p]
            L[i, j, p] = acc / ljj
        for i in range(j):
            L[i, j, p] = 0.0
    return True


@njit(cache=True, error_model="numpy")
def safe_cholesky_lanes(H, L, need, ok, acc):
    """:func:`graspcli.forces.lmi.linalg.safe_cholesky` in the lanes with need[p]; ok[p] its outcome.

    The plain factorisation runs in every lane; the shifted retries (rare)
    one lane at a time, on that lane's H (modified in place, as there).
    """
    cholesky_lanes(H, L, ok, acc)
    n, _, W = H.shape
    for p in range(W):
        if not need[p] or ok[p]:
            continue
        hmax = 0.0
        for i in range(n):
            hmax = max(hmax, abs(H[i, i, p]))
        shift = HESSIAN_SHIFT_MIN * hmax
        applied = 0.0
        while shift <= HESSIAN_SHIFT_MAX * hmax:
            for i in range(n):
                H[i, i, p] += shift - applied
            applied = shift
            if _cholesky_lane(H, L, p):
                ok[p] = True
                break
            shift *= 10.0


@njit(cache=True, error_model="numpy")
def chol_solve_lanes(L, b, x, acc):
    """x = (L Lᵀ)⁻¹ b in every lane (:func:`graspcli.forces.lmi.linalg.chol_solve`)."""
    n, W = b.shape
    for i in range(n):
        for p in range(W):
            acc[p] = b[i, p]
        for k in range(i):
            for p in range(W):
                acc[p] -= L[i, k, p] * x[k, p]
        for p in range(W):
            x[i, p] = acc[p] / L[i, i, p]
    for i in range(n - 1, -1, -1):
        for p in range(W):
            acc[p] = x[i, p]
        for k in range(i + 1, n):
            for p in range(W):
                acc[p] -= L[k, i, p] * x[k, p]
        for p in range(W):
            x[i, p] = acc[p] / L[i, i, p]


@njit(cache=True, error_model="numpy")
def line_setup_lanes(y, d, Dl, zb, dzb, sr, dsr):
    """z, dz of every block and s, ds of every row along y + α d, in every lane (:func:`barrier.line_setup`)."""
    Z0, NL, KL, EL, LL, S0, NR, LR, BAND = Dl
    n, W = y.shape
    for b in range(Z0.shape[0]):
        for a in range(4):
            for p in range(W):
                zb[b, a, p] = Z0[b, a, p]
                dzb[b, a, p] = 0.0
            for i in range(n):
                for p in range(W):
                    zb[b, a, p] += NL[b, a, i, p] * y[i, p]
                    dzb[b, a, p] += NL[b, a, i, p] * d[i, p]
    for r in range(S0.shape[0]):
        for p in range(W):
            sr[r, p] = S0[r, p]
            dsr[r, p] = 0.0
        for i in range(n):
            for p in range(W):
                sr[r, p] += NR[r, i, p] * y[i, p]
                dsr[r, p] += NR[r, i, p] * d[i, p]


@njit(cache=True, error_model="numpy")
def max_step_lanes(zb, dzb, sr, dsr, amax):
    """Largest α with P(y + α d) ≻ 0 in every lane (:func:`barrier.max_step`)."""
    W = amax.shape[0]
    for p in range(W):
        amax[p] = _INF
    for b in range(zb.shape[0]):
        for p in range(W):
            q0 = zb[b, 0, p] * zb[b, 0, p] - zb[b, 1, p] * zb[b, 1, p] - zb[b, 2, p] * zb[b, 2, p] - zb[b, 3, p] * zb[b, 3, p]
            bb = zb[b, 0, p] * dzb[b, 0, p] - zb[b, 1, p] * dzb[b, 1, p] - zb[b, 2, p] * dzb[b, 2, p] - zb[b, 3, p] * dzb[b, 3, p]
            aa = dzb[b, 0, p] * dzb[b, 0, p] - dzb[b, 1, p] * dzb[b, 1, p] - dzb[b, 2, p] * dzb[b, 2, p] - dzb[b, 3, p] * dzb[b, 3, p]
            root = _INF
            if aa < 0.0:
                root = (-bb - math.sqrt(bb * bb - aa * q0)) / aa
            elif aa > 0.0:
                disc = bb * bb - aa * q0
                if bb < 0.0 and disc >= 0.0:
                    root = q0 / (-bb + math.sqrt(disc))
            elif bb < 0.0:
                root = -q0 / (2.0 * bb)
            if root < amax[p]:
                amax[p] = root
    for r in range(sr.shape[0]):
        for p in range(W):
            if dsr[r, p] < 0.0:
                root = -sr[r, p] / dsr[r, p]
                if root < amax[p]:
                    amax[p] = root


@njit(cache=True, error_model="numpy")
def line_eval_lanes(alpha, zb, dzb, sr, dsr, LL, LR, BAND, lq, t, beta, gamma, value, phi, d1, d2, work):
    """(φ, φ', φ'') of φ(α) = f(y + α d) at alpha[p] in every lane (:func:`barrier.line_eval`).

    ``lq`` (6, W): c·y, c·d, κ, y·y, y·d, d·d per lane. With ``value`` false φ
    is left unset (the logarithms, which do not vectorise, are most of its cost).
    """
    W = alpha.shape[0]
    nl = zb.shape[0]
    q_, h_, bad = work[0], work[1], work[2]
    for p in range(W):
        a = alpha[p]
        kappa, yy, yd, dd = lq[2, p], lq[3, p], lq[4, p], lq[5, p]
        if value:
            phi[p] = t[p] * (lq[0, p] + a * lq[1, p] + 0.5 * kappa * (yy + 2.0 * a * yd + a * a * dd))
        d1[p] = t[p] * (lq[1, p] + kappa * (yd + a * dd))
        d2[p] = t[p] * kappa * dd
        bad[p] = 0.0
    for b in range(nl):
        for p in range(W):
            a = alpha[p]
            dz0, dz1, dz2, dz3 = dzb[b, 0, p], dzb[b, 1, p], dzb[b, 2, p], dzb[b, 3, p]
            z0 = zb[b, 0, p] + a * dz0
            z1 = zb[b, 1, p] + a * dz1
            z2 = zb[b, 2, p] + a * dz2
            z3 = zb[b, 3, p] + a * dz3
            q = z0 * z0 - z1 * z1 - z2 * z2 - z3 * z3
            if z0 <= 0.0 or q <= 0.0:
                bad[p] = 1.0
            q1 = 2.0 * (z0 * dz0 - z1 * dz1 - z2 * dz2 - z3 * dz3)
            q2 = 2.0 * (dz0 * dz0 - dz1 * dz1 - dz2 * dz2 - dz3 * dz3)
            q_[p] = q
            if beta != 0.0:
                d1[p] -= beta * q1 / q
                d2[p] -= beta * (q2 / q - q1 * q1 / (q * q))
            if gamma != 0.0:
                h = LL[b, 0, p] * z0 + LL[b, 1, p] * z1 + LL[b, 2, p] * z2 + LL[b, 3, p] * z3
                h1 = LL[b, 0, p] * dz0 + LL[b, 1, p] * dz1 + LL[b, 2, p] * dz2 + LL[b, 3, p] * dz3
                h_[p] = h
                d1[p] += gamma * (h1 / q - h * q1 / (q * q))
                d2[p] += gamma * (-2.0 * h1 * q1 / (q * q) - h * q2 / (q * q) + 2.0 * h * q1 * q1 / (q * q * q))
        if value:  # in loops of their own: a logarithm keeps a loop from vectorising
            if beta != 0.0:
                for p in range(W):
                    phi[p] -= beta * math.log(q_[p])
            if gamma != 0.0:
                for p in range(W):
                    phi[p] += gamma * h_[p] / q_[p]
    for r in range(sr.shape[0]):
        for p in range(W):
            s = sr[r, p] + alpha[p] * dsr[r, p]
            if s <= 0.0:
                bad[p] = 1.0
            if s >= BAND[r, p]:
                continue
            pl, pl1, pl2, pi, pi1, pi2 = row_terms(s, BAND[r, p])
            ds = dsr[r, p]
            if value:
                phi[p] += beta * pl + gamma * LR[r, p] * pi
            d1[p] += (beta * pl1 + gamma * LR[r, p] * pi1) * ds
            d2[p] += (beta * pl2 + gamma * LR[r, p] * pi2) * ds * ds
    for p in range(W):
        if bad[p] != 0.0:
            phi[p] = _INF  # φ′ = +∞ marks "beyond the boundary" for the line search
            d1[p] = _INF
            d2[p] = 0.0


@njit(cache=True, error_model="numpy", inline="always")
def _slope_lane(p, alpha, zb, dzb, sr, dsr, LL, LR, BAND, lq, t, beta, gamma):
    """(φ', φ'') of lane p alone at α (:func:`barrier.line_eval` without φ): the tail of a line search."""
    kappa, yd, dd = lq[2, p], lq[4, p], lq[5, p]
    tp = t[p]
    d1 = tp * (lq[1, p] + kappa * (yd + alpha * dd))
    d2 = tp * kappa * dd
    for b in range(zb.shape[0]):
        dz0, dz1, dz2, dz3 = dzb[b, 0, p], dzb[b, 1, p], dzb[b, 2, p], dzb[b, 3, p]
        z0 = zb[b, 0, p] + alpha * dz0
        z1 = zb[b, 1, p] + alpha * dz1
        z2 = zb[b, 2, p] + alpha * dz2
        z3 = zb[b, 3, p] + alpha * dz3
        q = z0 * z0 - z1 * z1 - z2 * z2 - z3 * z3
        if z0 <= 0.0 or q <= 0.0:
            return _INF, 0.0
        q1 = 2.0 * (z0 * dz0 - z1 * dz1 - z2 * dz2 - z3 * dz3)
        q2 = 2.0 * (dz0 * dz0 - dz1 * dz1 - dz2 * dz2 - dz3 * dz3)
        if beta != 0.0:
            d1 -= beta * q1 / q
            d2 -= beta * (q2 / q - q1 * q1 / (q * q))
        if gamma != 0.0:
            h = LL[b, 0, p] * z0 + LL[b, 1, p] * z1 + LL[b, 2, p] * z2 + LL[b, 3, p] * z3
            h1 = LL[b, 0, p] * dz0 + LL[b, 1, p] * dz1 + LL[b, 2, p] * dz2 + LL[b, 3, p] * dz3
            d1 += gamma * (h1 / q - h * q1 / (q * q))
            d2 += gamma * (-2.0 * h1 * q1 / (q * q) - h * q2 / (q * q) + 2.0 * h * q1 * q1 / (q * q * q))
    for r in range(sr.shape[0]):
        s = sr[r, p] + alpha * dsr[r, p]
        if s <= 0.0:
            return _INF, 0.0
        if s >= BAND[r, p]:
            continue
        pl, pl1, pl2, pi, pi1, pi2 = row_terms(s, BAND[r, p])
        ds = dsr[r, p]
        d1 += (beta * pl1 + gamma * LR[r, p] * pi1) * ds
        d2 += (beta * pl2 + gamma * LR[r, p] * pi2) * ds * ds
    return d1, d2


@njit(cache=True, error_model="numpy", inline="always")
def _search_update(p, s1, s2, g0, lo, hi, al, going, conv):
    """One safeguarded Newton update of lane p's line search from (φ', φ'') at al[p]; returns whether it goes on.

    :func:`barrier.exact_line_search`'s loop body, written as selects so that
    the loop over lanes vectorises; a lane not going keeps its state.
    """
    alpha = al[p]
    g = going[p]
    beyond = s1 == _INF or s1 > 0.0  # beyond the minimiser (or outside P ≻ 0)
    h2 = alpha if beyond else hi[p]
    l2 = lo[p] if beyond else alpha
    nx = alpha - s1 / s2 if (s2 > 0.0 and s2 < _INF) else -1.0
    if not (l2 < nx < h2):
        nx = 2.0 * alpha if h2 == _INF else 0.5 * (l2 + h2)
    cv = abs(nx - alpha) <= LINE_SEARCH_STEP_RTOL * alpha or abs(s1) <= LINE_SEARCH_SLOPE_RTOL * abs(g0[p])
    if g:
        hi[p] = h2
        lo[p] = l2
        if cv:
            conv[p] = True
        else:
            al[p] = nx
    on = g and not cv
    going[p] = on
    return on


#: A line search finishes lane by lane (scalar) once at most 1/TAIL_FRACTION of the lanes are still
#: searching: one lane's scalar slope costs about twice its share of a pass over all lanes (the
#: divisions, which bound both, vectorise only twofold), so past that point the pass costs more.
TAIL_FRACTION = 3


@njit(cache=True, error_model="numpy")
def line_work(nl, nr, W):
    """Scratch of :func:`exact_line_search_lanes`: zb, dzb (nl, 4, W), sr, dsr (nr, W), lq (6, W), scalars (16, W), flags."""
    return (np.empty((nl, 4, W)), np.empty((nl, 4, W)), np.empty((nr, W)), np.empty((nr, W)), np.empty((6, W)),
            np.empty((16, W)), np.empty(W, dtype=np.bool_), np.empty(W, dtype=np.bool_))


@njit(cache=True, error_model="numpy")
def exact_line_search_lanes(want, y, d, Dl, c, kappa, t, beta, gamma, acap, alpha_out, amax, lw, fy, known):
    """:func:`barrier.exact_line_search` in the lanes with want[p]: alpha_out[p] (0: no decrease possible).

    Every lane gets line_setup's z, dz, s, ds (in ``lw``) and ``amax``, the
    largest step inside P ≻ 0 (before the cap ``acap``). ``fy[p]``, where
    ``known[p]``, is f(y) from :func:`evaluate_lanes` at the same y, t, β, γ:
    for the analytic centre (γ = 0) φ(0) is then the same number term for
    term (z = zb + 0·dzb squares to the same q, c·y + 0·c·d is c·y), so its
    logarithms are not taken again; that needs dz, c·d, y·d, d·d finite,
    which is checked.
    """
    zb, dzb, sr, dsr, lq, sc, going, conv = lw
    Z0, NL, KL, EL, LL, S0, NR, LR, BAND = Dl
    n, W = y.shape
    zero, g0, lo, hi, al, phi, d1, d2, phi0 = sc[0], sc[1], sc[2], sc[3], sc[4], sc[5], sc[6], sc[7], sc[8]
    ework = sc[9:13]
    line_setup_lanes(y, d, Dl, zb, dzb, sr, dsr)
    for p in range(W):
        lq[0, p] = 0.0
        lq[1, p] = 0.0
        lq[2, p] = kappa
        lq[3, p] = 0.0
        lq[4, p] = 0.0
        lq[5, p] = 0.0
        zero[p] = 0.0
    for i in range(n):
        for p in range(W):
            lq[0, p] += c[i, p] * y[i, p]
            lq[1, p] += c[i, p] * d[i, p]
            lq[3, p] += y[i, p] * y[i, p]
            lq[4, p] += y[i, p] * d[i, p]
            lq[5, p] += d[i, p] * d[i, p]
    max_step_lanes(zb, dzb, sr, dsr, amax)
    line_eval_lanes(zero, zb, dzb, sr, dsr, LL, LR, BAND, lq, t, beta, gamma, False, phi, g0, d2, ework)
    count = 0
    for p in range(W):
        alpha_out[p] = 0.0
        am = min(amax[p], acap[p])
        going[p] = want[p] and g0[p] < 0.0
        conv[p] = False
        lo[p] = 0.0
        hi[p] = am
        al[p] = 1.0 if am > 1.0 else 0.5 * am
        count += going[p]
    if count == 0:
        return
    for k in range(60):
        if count * TAIL_FRACTION <= W:
            for p in range(W):
                if not going[p]:
                    continue
                for _ in range(k, 60):
                    s1, s2 = _slope_lane(p, al[p], zb, dzb, sr, dsr, LL, LR, BAND, lq, t, beta, gamma)
                    if not _search_update(p, s1, s2, g0, lo, hi, al, going, conv):
                        break
                going[p] = False
            break
        line_eval_lanes(al, zb, dzb, sr, dsr, LL, LR, BAND, lq, t, beta, gamma, False, phi, d1, d2, ework)
        count = 0
        for p in range(W):
            count += _search_update(p, d1[p], d2[p], g0, lo, hi, al, going, conv)
        if count == 0:
            break
    # accept only a step that decreases f in floating point (else the caller stalls)
    reuse = gamma == 0.0
    for p in range(W):
        going[p] = want[p] and g0[p] < 0.0  # the lanes that searched
        if going[p] and not (known[p] and math.isfinite(lq[1, p]) and math.isfinite(lq[4, p])
                             and math.isfinite(lq[5, p])):
            reuse = False
    if reuse:
        for b in range(zb.shape[0]):
            for a in range(4):
                for p in range(W):
                    if going[p] and not math.isfinite(dzb[b, a, p]):
                        reuse = False
        for r in range(sr.shape[0]):
            for p in range(W):
                if going[p] and not math.isfinite(dsr[r, p]):
                    reuse = False
    if reuse:
        for p in range(W):
            phi0[p] = fy[p]
    else:
        line_eval_lanes(zero, zb, dzb, sr, dsr, LL, LR, BAND, lq, t, beta, gamma, True, phi0, d1, d2, ework)
    anyc = False
    for p in range(W):
        anyc = anyc or (going[p] and conv[p])
    if anyc:
        line_eval_lanes(al, zb, dzb, sr, dsr, LL, LR, BAND, lq, t, beta, gamma, True, phi, d1, d2, ework)
        for p in range(W):
            if going[p] and conv[p] and phi[p] < phi0[p]:
                alpha_out[p] = al[p]
                going[p] = False
    anylo = False
    for p in range(W):
        anylo = anylo or (going[p] and lo[p] > 0.0)
    if anylo:  # φ' ≤ 0 on [0, lo]: descent, by convexity
        line_eval_lanes(lo, zb, dzb, sr, dsr, LL, LR, BAND, lq, t, beta, gamma, True, phi, d1, d2, ework)
        for p in range(W):
            if going[p] and lo[p] > 0.0 and phi[p] < phi0[p]:
                alpha_out[p] = lo[p]
