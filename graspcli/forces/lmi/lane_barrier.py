"""Compiled LMI barrier in SIMD lanes: f and its derivatives, and the Cholesky factorisation, for W problems at once.

The per-problem kernels of :mod:`graspcli.forces.lmi.barrier` and
:mod:`graspcli.forces.lmi.linalg`, with every array carrying the problem
(lane) as its last, contiguous axis, so that each inner loop runs over lanes
and compiles to SIMD instructions (the layout of the batched SOCP kernel,
:func:`graspcli.forces.solvers.batched.pd_socp_lanes`). A lane's data tuple
``Dl`` is the problem's ``D`` (see :mod:`graspcli.forces.lmi.barrier`) with a
trailing lane axis: Z0 (nl, 4, W), NL (nl, 4, n, W), EL (nl, n, W), LL (nl, 4, W),
S0 (nr, W), NR (nr, n, W), LR (nr, W), BAND (nr, W), but for KL, which is
left empty: its entries NLᵀ J NL are formed from NL where they are used, by
the expression of :func:`graspcli.forces.lmi.linalg.assemble` (so the same
bits), which moves a third of the data less.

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

from graspcli.forces.lmi.barrier import row_terms
from graspcli.kernel_cache import njit
from graspcli.tol import HESSIAN_SHIFT_MAX, HESSIAN_SHIFT_MIN

_INF = math.inf

#: Problems the LMI lane kernels iterate side by side (the lane axis of their work arrays).
#: 16 and 32 were the fastest of 8, 16, 32, 64 (HHM02's Newton, 200 problems of 4 soft contacts).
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
