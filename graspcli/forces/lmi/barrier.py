"""Compiled barrier of the LMI force methods: f, its derivatives, and the exact line search (one problem per call).

A reduced problem lives in y ∈ Rⁿ, x = x₀ + V y with V an orthonormal basis
of ker G, so G x = −w_ext holds by construction (MLS §5.6, "elimination of
linear constraints"). Its data ``D`` is a tuple of arrays:

=====  ==============  ==================================================
Z0     (nl, 4)         z of each 2×2 block at y = 0
NL     (nl, 4, n)      ∂z/∂y
KL     (nl, n, n)      NLᵀ J NL (J = diag(1, −1, −1, −1)), precomputed
EL     (nl, n)         NLᵀ ℓ (ℓ: inverse-barrier weight of the block)
LL     (nl, 4)         ℓ
S0     (nr,)           row slacks at y = 0
NR     (nr, n)         ∂s/∂y
LR     (nr,)           inverse-barrier weight of each row
BAND   (nr,)           activation band of each row (inf: always active)
=====  ==============  ==================================================

The function minimised is

.. math:: f(y) = t\\,(c·y + \\tfrac{κ}{2}\\lVert y\\rVert^2)
          + β\\Big(-\\sum_b \\log q_b - \\sum_r ψ^{\\log}_{δ_r}(s_r)\\Big)
          + γ\\Big(\\sum_b \\frac{ℓ_b·z_b}{q_b} + \\sum_r LR_r\\,ψ^{inv}_{δ_r}(s_r)\\Big)

(see :mod:`graspcli.forces.lmi.model`): β = 1, γ = 0 is the analytic centre (and
every barrier subproblem of the path-following method), β = 0, γ = 1 the
DEXMART barrier. Rows whose slack is at or beyond their band contribute
nothing and are skipped: dynamic selection of the torque constraints.

numba compiles these on first use and caches the machine code on disk, so a
later process pays only for loading it. Nothing here allocates per iteration
beyond a few n-vectors.
"""
from __future__ import annotations

import math

import numpy as np

from graspcli.forces.lmi.linalg import chol_solve, safe_cholesky
from graspcli.kernel_cache import njit
from graspcli.tol import LINE_SEARCH_SLOPE_RTOL, LINE_SEARCH_STEP_RTOL

_INF = math.inf


@njit(cache=True, error_model="numpy", inline="always")
def row_terms(s, delta):
    """(ψlog, ψlog', ψlog'', ψinv, ψinv', ψinv'') of a row slack s with band δ."""
    if delta == _INF:
        return -math.log(s), -1.0 / s, 1.0 / (s * s), 1.0 / s, -1.0 / (s * s), 2.0 / (s * s * s)
    d = s - delta
    pl = -math.log(s) + math.log(delta) + d / delta - d * d / (2.0 * delta * delta)
    pl1 = -1.0 / s + 1.0 / delta - d / (delta * delta)
    pl2 = 1.0 / (s * s) - 1.0 / (delta * delta)
    pi = 1.0 / s - 3.0 / delta + 3.0 * s / (delta * delta) - s * s / (delta * delta * delta)
    pi1 = -1.0 / (s * s) + 3.0 / (delta * delta) - 2.0 * s / (delta * delta * delta)
    pi2 = 2.0 / (s * s * s) - 2.0 / (delta * delta * delta)
    return pl, pl1, pl2, pi, pi1, pi2


@njit(cache=True, error_model="numpy")
def evaluate(y, D, c, kappa, t, beta, gamma, order, g, H):
    """f(y); with order ≥ 1 fills g = ∇f, with order 2 also H = ∇²f. inf outside P ≻ 0.

    Returns (f, number of active rows).
    """
    Z0, NL, KL, EL, LL, S0, NR, LR, BAND = D
    n = y.shape[0]
    nl = Z0.shape[0]
    nr = S0.shape[0]
    yy = 0.0
    cy = 0.0
    for i in range(n):
        yy += y[i] * y[i]
        cy += c[i] * y[i]
    f = t * (cy + 0.5 * kappa * yy)
    if order >= 1:
        for i in range(n):
            g[i] = t * (c[i] + kappa * y[i])
    if order >= 2:
        for i in range(n):
            for j in range(n):
                H[i, j] = 0.0
            H[i, i] = t * kappa
    # f alone (line searches, backtracking) needs no scratch vector
    v = np.empty(n if order >= 1 else 0)
    for b in range(nl):
        z0 = Z0[b, 0]
        z1 = Z0[b, 1]
        z2 = Z0[b, 2]
        z3 = Z0[b, 3]
        for i in range(n):
            z0 += NL[b, 0, i] * y[i]
            z1 += NL[b, 1, i] * y[i]
            z2 += NL[b, 2, i] * y[i]
            z3 += NL[b, 3, i] * y[i]
        q = z0 * z0 - z1 * z1 - z2 * z2 - z3 * z3
        if z0 <= 0.0 or q <= 0.0:
            return _INF, 0
        h = LL[b, 0] * z0 + LL[b, 1] * z1 + LL[b, 2] * z2 + LL[b, 3] * z3
        if beta != 0.0:
            f -= beta * math.log(q)
        if gamma != 0.0:
            f += gamma * h / q
        if order >= 1:
            for i in range(n):  # v = NLᵀ J z
                v[i] = NL[b, 0, i] * z0 - NL[b, 1, i] * z1 - NL[b, 2, i] * z2 - NL[b, 3, i] * z3
            # coefficients of ∇ = gv·v + ge·e and ∇² = hk·K + hv·v vᵀ + he·(e vᵀ + v eᵀ)
            gv = -2.0 * beta / q - 2.0 * gamma * h / (q * q)
            if gamma != 0.0:
                ge = gamma / q
                for i in range(n):
                    g[i] += gv * v[i] + ge * EL[b, i]
            else:
                for i in range(n):
                    g[i] += gv * v[i]
            if order >= 2:
                hk = -2.0 * beta / q - 2.0 * gamma * h / (q * q)
                hv = 4.0 * beta / (q * q) + 8.0 * gamma * h / (q * q * q)
                if gamma != 0.0:
                    he = -2.0 * gamma / (q * q)
                    for i in range(n):
                        for j in range(i, n):
                            H[i, j] += hk * KL[b, i, j] + hv * v[i] * v[j] + he * (EL[b, i] * v[j] + v[i] * EL[b, j])
                else:
                    for i in range(n):
                        vi = hv * v[i]
                        for j in range(i, n):
                            H[i, j] += hk * KL[b, i, j] + vi * v[j]
    active = 0
    for r in range(nr):
        s = S0[r]
        for i in range(n):
            s += NR[r, i] * y[i]
        if s <= 0.0:
            return _INF, 0
        if s >= BAND[r]:
            continue  # inactive: ψ ≡ 0 beyond the band
        active += 1
        pl, pl1, pl2, pi, pi1, pi2 = row_terms(s, BAND[r])
        f += beta * pl + gamma * LR[r] * pi
        if order >= 1:
            d1 = beta * pl1 + gamma * LR[r] * pi1
            for i in range(n):
                g[i] += d1 * NR[r, i]
            if order >= 2:
                d2 = beta * pl2 + gamma * LR[r] * pi2
                for i in range(n):
                    for j in range(i, n):
                        H[i, j] += d2 * NR[r, i] * NR[r, j]
    if order >= 2:
        for i in range(n):
            for j in range(i):
                H[i, j] = H[j, i]
    return f, active


@njit(cache=True, error_model="numpy")
def line_workspace(nl, nr):
    """Arrays (z, dz, s, ds) for :func:`line_setup` on nl blocks and nr rows."""
    return np.empty((nl, 4)), np.empty((nl, 4)), np.empty(nr), np.empty(nr)


@njit(cache=True, error_model="numpy", inline="always")
def line_setup(y, d, D, zb, dzb, sr, dsr):
    """z, dz of every block and s, ds of every row along y + α d."""
    Z0, NL, KL, EL, LL, S0, NR, LR, BAND = D
    n = y.shape[0]
    for b in range(Z0.shape[0]):
        for a in range(4):
            acc = Z0[b, a]
            dacc = 0.0
            for i in range(n):
                acc += NL[b, a, i] * y[i]
                dacc += NL[b, a, i] * d[i]
            zb[b, a] = acc
            dzb[b, a] = dacc
    for r in range(S0.shape[0]):
        acc = S0[r]
        dacc = 0.0
        for i in range(n):
            acc += NR[r, i] * y[i]
            dacc += NR[r, i] * d[i]
        sr[r] = acc
        dsr[r] = dacc


@njit(cache=True, error_model="numpy", inline="always")
def max_step(zb, dzb, sr, dsr):
    """Largest α with P(y + α d) ≻ 0 (inf when the ray stays inside)."""
    amax = _INF
    for b in range(zb.shape[0]):
        q0 = zb[b, 0] * zb[b, 0] - zb[b, 1] * zb[b, 1] - zb[b, 2] * zb[b, 2] - zb[b, 3] * zb[b, 3]
        bb = zb[b, 0] * dzb[b, 0] - zb[b, 1] * dzb[b, 1] - zb[b, 2] * dzb[b, 2] - zb[b, 3] * dzb[b, 3]
        aa = dzb[b, 0] * dzb[b, 0] - dzb[b, 1] * dzb[b, 1] - dzb[b, 2] * dzb[b, 2] - dzb[b, 3] * dzb[b, 3]
        # q(α) = aa α² + 2 bb α + q0 > 0; the first positive root, if any, ends the step
        root = _INF
        if aa < 0.0:
            root = (-bb - math.sqrt(bb * bb - aa * q0)) / aa
        elif aa > 0.0:
            disc = bb * bb - aa * q0
            if bb < 0.0 and disc >= 0.0:
                root = q0 / (-bb + math.sqrt(disc))
        elif bb < 0.0:
            root = -q0 / (2.0 * bb)
        if root < amax:
            amax = root
    for r in range(sr.shape[0]):
        if dsr[r] < 0.0:
            root = -sr[r] / dsr[r]
            if root < amax:
                amax = root
    return amax


@njit(cache=True, error_model="numpy", inline="always")
def line_eval(alpha, zb, dzb, sr, dsr, LL, LR, BAND, lin, quad, t, beta, gamma, value=True):
    """(φ, φ', φ'') of φ(α) = f(y + α d) from :func:`line_setup` data.

    ``lin`` = (c·y, c·d), ``quad`` = (κ, y·y, y·d, d·d). With ``value`` false φ
    is not computed (0 is returned for it): the logarithms are most of the
    cost, and the line search steers by φ' and φ'' alone. Only the arrays it
    reads are passed (not the whole data tuple D): the call is in the inner
    loop, and each array argument costs.
    """
    kappa, yy, yd, dd = quad
    phi = t * (lin[0] + alpha * lin[1] + 0.5 * kappa * (yy + 2.0 * alpha * yd + alpha * alpha * dd))
    d1 = t * (lin[1] + kappa * (yd + alpha * dd))
    d2 = t * kappa * dd
    for b in range(zb.shape[0]):
        z0 = zb[b, 0] + alpha * dzb[b, 0]
        z1 = zb[b, 1] + alpha * dzb[b, 1]
        z2 = zb[b, 2] + alpha * dzb[b, 2]
        z3 = zb[b, 3] + alpha * dzb[b, 3]
        q = z0 * z0 - z1 * z1 - z2 * z2 - z3 * z3
        if z0 <= 0.0 or q <= 0.0:
            return _INF, _INF, 0.0  # φ′ = +∞ marks "beyond the boundary" for the line search
        q1 = 2.0 * (z0 * dzb[b, 0] - z1 * dzb[b, 1] - z2 * dzb[b, 2] - z3 * dzb[b, 3])
        q2 = 2.0 * (dzb[b, 0] * dzb[b, 0] - dzb[b, 1] * dzb[b, 1] - dzb[b, 2] * dzb[b, 2] - dzb[b, 3] * dzb[b, 3])
        if beta != 0.0:
            if value:
                phi -= beta * math.log(q)
            d1 -= beta * q1 / q
            d2 -= beta * (q2 / q - q1 * q1 / (q * q))
        if gamma != 0.0:
            h = LL[b, 0] * z0 + LL[b, 1] * z1 + LL[b, 2] * z2 + LL[b, 3] * z3
            h1 = LL[b, 0] * dzb[b, 0] + LL[b, 1] * dzb[b, 1] + LL[b, 2] * dzb[b, 2] + LL[b, 3] * dzb[b, 3]
            phi += gamma * h / q
            d1 += gamma * (h1 / q - h * q1 / (q * q))
            d2 += gamma * (-2.0 * h1 * q1 / (q * q) - h * q2 / (q * q) + 2.0 * h * q1 * q1 / (q * q * q))
    for r in range(sr.shape[0]):
        s = sr[r] + alpha * dsr[r]
        if s <= 0.0:
            return _INF, _INF, 0.0  # φ′ = +∞ marks "beyond the boundary" for the line search
        if s >= BAND[r]:
            continue
        pl, pl1, pl2, pi, pi1, pi2 = row_terms(s, BAND[r])
        ds = dsr[r]
        phi += beta * pl + gamma * LR[r] * pi
        d1 += (beta * pl1 + gamma * LR[r] * pi1) * ds
        d2 += (beta * pl2 + gamma * LR[r] * pi2) * ds * ds
    return phi, d1, d2


@njit(cache=True, error_model="numpy")
def exact_line_search(y, d, D, c, kappa, t, beta, gamma, zb, dzb, sr, dsr, acap):
    """argmin over α ∈ (0, min(αmax, acap)) of f(y + α d) by safeguarded Newton on the convex φ(α).

    Returns α; α = 0 when no decrease is possible in floating point.
    """
    line_setup(y, d, D, zb, dzb, sr, dsr)
    LL, LR, BAND = D[4], D[7], D[8]
    n = y.shape[0]
    cy = 0.0
    cd = 0.0
    yy = 0.0
    yd = 0.0
    dd = 0.0
    for i in range(n):
        cy += c[i] * y[i]
        cd += c[i] * d[i]
        yy += y[i] * y[i]
        yd += y[i] * d[i]
        dd += d[i] * d[i]
    lin = (cy, cd)
    quad = (kappa, yy, yd, dd)
    amax = min(max_step(zb, dzb, sr, dsr), acap)
    _p, g0, _ = line_eval(0.0, zb, dzb, sr, dsr, LL, LR, BAND, lin, quad, t, beta, gamma, False)
    if not g0 < 0.0:
        return 0.0
    lo, hi = 0.0, amax
    alpha = 1.0 if amax > 1.0 else 0.5 * amax
    converged = False
    for _ in range(60):
        _p, d1, d2 = line_eval(alpha, zb, dzb, sr, dsr, LL, LR, BAND, lin, quad, t, beta, gamma, False)
        if d1 == _INF or d1 > 0.0:  # beyond the minimiser (or outside P ≻ 0)
            hi = alpha
        else:
            lo = alpha
        if d2 > 0.0 and d2 < _INF:
            nxt = alpha - d1 / d2
        else:
            nxt = -1.0
        if not (lo < nxt < hi):
            nxt = 2.0 * alpha if hi == _INF else 0.5 * (lo + hi)
        if abs(nxt - alpha) <= LINE_SEARCH_STEP_RTOL * alpha or abs(d1) <= LINE_SEARCH_SLOPE_RTOL * abs(g0):
            converged = True  # Newton on φ converges quadratically: 1e-9 in α is ~1e-18 in φ
            break
        alpha = nxt
    # accept only a step that decreases f in floating point (else the caller stalls)
    phi0, _a, _b = line_eval(0.0, zb, dzb, sr, dsr, LL, LR, BAND, lin, quad, t, beta, gamma)
    if converged:
        phi, _a, _b = line_eval(alpha, zb, dzb, sr, dsr, LL, LR, BAND, lin, quad, t, beta, gamma)
        if phi < phi0:
            return alpha
    if lo > 0.0:  # φ' ≤ 0 on [0, lo]: descent, by convexity
        phi, _a, _b = line_eval(lo, zb, dzb, sr, dsr, LL, LR, BAND, lin, quad, t, beta, gamma)
        if phi < phi0:
            return lo
    return 0.0


@njit(cache=True, error_model="numpy")
def rescale(y, D, c, kappa, t, beta, gamma, zb, dzb, sr, dsr, d):
    """One exact line search from y towards y = 0 (x = x₀): y ← (1 − α) y.

    An interior point found far out along an internal force (HTL00's phase I
    on a force-closure grasp, whose admissible set is a cone) is pulled back
    to the scale of the load, where Newton's method converges fast.
    """
    for i in range(y.shape[0]):
        d[i] = -y[i]
    alpha = exact_line_search(y, d, D, c, kappa, t, beta, gamma, zb, dzb, sr, dsr, 1.0)
    for i in range(y.shape[0]):
        y[i] += alpha * d[i]


@njit(cache=True, error_model="numpy")
def metric_gradient(y, D, c, kappa, t, beta, gamma, Lm, g, H, d):
    """d = −M⁻¹∇f for the metric M = Lm Lmᵀ; returns (f, active rows)."""
    f, active = evaluate(y, D, c, kappa, t, beta, gamma, 1, g, H)
    chol_solve(Lm, g, d)
    for i in range(d.shape[0]):
        d[i] = -d[i]
    return f, active


@njit(cache=True, error_model="numpy")
def newton_decrement(y, D, c, kappa, t, beta, gamma, g, H, L, d):
    """λ² = ∇fᵀ H⁻¹ ∇f at y: the first-order methods' stopping test (f − f* ≈ λ²/2)."""
    evaluate(y, D, c, kappa, t, beta, gamma, 2, g, H)
    if not safe_cholesky(H, L):
        return _INF
    chol_solve(L, g, d)
    lam2 = 0.0
    for i in range(y.shape[0]):
        lam2 += g[i] * d[i]
    return lam2
