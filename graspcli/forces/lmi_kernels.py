"""Compiled kernels shared by the LMI force methods (one problem per call).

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

(see :mod:`graspcli.forces.lmi`): β = 1, γ = 0 is the analytic centre (and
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
from numba import njit

from graspcli.tol import HESSIAN_SHIFT_MAX, HESSIAN_SHIFT_MIN

# status codes shared with the Python drivers
OK, INFEASIBLE, MAXITER, STALLED = 0, 1, 2, 3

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


@njit(cache=True, error_model="numpy", inline="always")
def cholesky(H, L):
    """Lower Cholesky factor of H into L; False when H is not numerically positive definite."""
    n = H.shape[0]
    for j in range(n):
        acc = H[j, j]
        for k in range(j):
            acc -= L[j, k] * L[j, k]
        if not acc > 1e-300:
            return False
        ljj = math.sqrt(acc)
        L[j, j] = ljj
        for i in range(j + 1, n):
            acc = H[i, j]
            for k in range(j):
                acc -= L[i, k] * L[j, k]
            L[i, j] = acc / ljj
        for i in range(j):
            L[i, j] = 0.0
    return True


@njit(cache=True, error_model="numpy")
def safe_cholesky(H, L):
    """:func:`cholesky`, retried on H + δI (δ from HESSIAN_SHIFT_MIN up to HESSIAN_SHIFT_MAX of max diag H).

    The Hessians of log det near the cone boundaries reach condition numbers
    of 1e18, where the plain factorisation can meet a non-positive pivot; a
    tiny shift keeps the Newton direction a descent direction. H is modified
    in place. False when even the largest shift fails (H is then not
    positive semidefinite).
    """
    if cholesky(H, L):
        return True
    n = H.shape[0]
    hmax = 0.0
    for i in range(n):
        hmax = max(hmax, abs(H[i, i]))
    shift = HESSIAN_SHIFT_MIN * hmax
    applied = 0.0
    while shift <= HESSIAN_SHIFT_MAX * hmax:
        for i in range(n):
            H[i, i] += shift - applied
        applied = shift
        if cholesky(H, L):
            return True
        shift *= 10.0
    return False


@njit(cache=True, error_model="numpy", inline="always")
def chol_solve(L, b, x):
    """x = (L Lᵀ)⁻¹ b."""
    n = b.shape[0]
    for i in range(n):
        acc = b[i]
        for k in range(i):
            acc -= L[i, k] * x[k]
        x[i] = acc / L[i, i]
    for i in range(n - 1, -1, -1):
        acc = x[i]
        for k in range(i + 1, n):
            acc -= L[k, i] * x[k]
        x[i] = acc / L[i, i]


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
        if abs(nxt - alpha) <= 1e-9 * alpha or abs(d1) <= 1e-12 * abs(g0):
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
                if fn <= f - 0.25 * alpha * lam2 or (lam2 < 1e-6 and fn <= f + 4e-16 * abs(f)):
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
    t = nu / max(abs(f0), 1e-12)
    total = 0
    for outer in range(200):
        status, its = newton(y, D, c, kappa, t, 1.0, 0.0, 1e-10, 0.0, maxit, 1, info, stop_index)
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
            status, its = newton(y, D, c, kappa, t, 1.0, 0.0, 1e-16, 0.0, maxit, 1, info)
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


@njit(cache=True, error_model="numpy", inline="always")
def problem(DS, b):
    """The data tuple D of problem b of a stacked batch DS."""
    return (DS[0][b], DS[1][b], DS[2][b], DS[3][b], DS[4][b], DS[5][b], DS[6][b], DS[7][b], DS[8][b])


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


#: Problems the lane kernels (:func:`eliminate_equality`, the batched SOCP
#: kernel) process side by side: the problem index is the innermost,
#: contiguous axis of their work arrays, so the compiler emits SIMD code.
#: 32 was the fastest of 4, 8, 16, 32, 64, 128 in benchmarks/gfo.py.
LANES = 32


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def eliminate_equality(G, tgt, X0, V, ratio):
    """For every b: x₀ = G⁺t and an orthonormal basis V of ker G, by Householder QR of Gᵀ.

    Gᵀ = [Q₁ Q₂] [R; 0] gives x₀ = Q₁ R⁻ᵀ t (in range Gᵀ, so least-norm) and
    V = Q₂. ``ratio[b]`` = min |R_jj| / max |R_jj|: callers treat small
    ratios (rank deficiency, which unpivoted QR does not resolve reliably)
    with an SVD instead. LANES problems at a time, in SIMD lanes.
    """
    B, p, m = G.shape
    W = max(1, min(LANES, B))
    A = np.empty((m, p, W))
    Q = np.empty((m, m, W))
    w = np.empty((m, W))
    u = np.empty((p, W))
    acc = np.empty(W)
    wn = np.empty(W)
    for start in range(0, B, W):
        cnt = min(W, B - start)
        for q in range(W):
            b = start + min(q, cnt - 1)  # idle lanes repeat the last problem
            for i in range(m):
                for j in range(p):
                    A[i, j, q] = G[b, j, i]
        for i in range(m):
            for j in range(m):
                for q in range(W):
                    Q[i, j, q] = 0.0
            for q in range(W):
                Q[i, i, q] = 1.0
        for j in range(p):
            for q in range(W):
                acc[q] = 0.0
            for i in range(j, m):
                for q in range(W):
                    acc[q] += A[i, j, q] * A[i, j, q]
            for i in range(m):
                for q in range(W):
                    w[i, q] = A[i, j, q] if i >= j else 0.0
            for q in range(W):
                nrm = math.sqrt(acc[q])
                w[j, q] -= -nrm if A[j, j, q] >= 0.0 else nrm
                wn[q] = 0.0
            for i in range(j, m):
                for q in range(W):
                    wn[q] += w[i, q] * w[i, q]
            for q in range(W):
                wn[q] = 2.0 / wn[q] if wn[q] > 0.0 else 0.0  # a zero reflector is the identity
            for k in range(j, p):  # A ← (I − 2wwᵀ/wᵀw) A
                for q in range(W):
                    acc[q] = 0.0
                for i in range(j, m):
                    for q in range(W):
                        acc[q] += w[i, q] * A[i, k, q]
                for i in range(j, m):
                    for q in range(W):
                        A[i, k, q] -= acc[q] * wn[q] * w[i, q]
            for r in range(m):  # Q ← Q (I − 2wwᵀ/wᵀw)
                for q in range(W):
                    acc[q] = 0.0
                for i in range(j, m):
                    for q in range(W):
                        acc[q] += Q[r, i, q] * w[i, q]
                for i in range(j, m):
                    for q in range(W):
                        Q[r, i, q] -= acc[q] * wn[q] * w[i, q]
        for q in range(cnt):
            b = start + q
            rmax = 0.0
            rmin = _INF
            for j in range(p):
                rmax = max(rmax, abs(A[j, j, q]))
                rmin = min(rmin, abs(A[j, j, q]))
            ratio[b] = rmin / rmax if rmax > 0.0 else 0.0
            for j in range(p):  # u = R⁻ᵀ t (forward substitution with Rᵀ)
                a = tgt[b, j]
                for k in range(j):
                    a -= A[k, j, q] * u[k, q]
                u[j, q] = a / A[j, j, q] if A[j, j, q] != 0.0 else 0.0
            for i in range(m):
                a = 0.0
                for j in range(p):
                    a += Q[i, j, q] * u[j, q]
                X0[b, i] = a
                for k in range(m - p):
                    V[b, i, k] = Q[i, p + k, q]


@njit(cache=True, error_model="numpy")
def assemble(TL, AR, BR, LL, X0, V, Z0, NL, KL, EL, S0, NR):
    """The reduced blocks of every problem: Z0 = TL x₀, NL = TL V, KL = NLᵀJNL, EL = NLᵀℓ,
    S0 = BR − AR x₀, NR = −AR V (TL is sparse, one entry per z coordinate; zeros are skipped)."""
    B, nl, _, m = TL.shape
    nr = AR.shape[1]
    n = V.shape[2]
    for b in range(B):
        for k in range(nl):
            for a in range(4):
                z = 0.0
                for i in range(n):
                    NL[b, k, a, i] = 0.0
                for j in range(m):
                    t = TL[b, k, a, j]
                    if t != 0.0:
                        z += t * X0[b, j]
                        for i in range(n):
                            NL[b, k, a, i] += t * V[b, j, i]
                Z0[b, k, a] = z
            for i in range(n):
                EL[b, k, i] = NL[b, k, 0, i] * LL[b, k, 0] + NL[b, k, 1, i] * LL[b, k, 1] + NL[b, k, 2, i] * LL[b, k, 2] + NL[b, k, 3, i] * LL[b, k, 3]
                for j in range(i, n):
                    v = NL[b, k, 0, i] * NL[b, k, 0, j] - NL[b, k, 1, i] * NL[b, k, 1, j] - NL[b, k, 2, i] * NL[b, k, 2, j] - NL[b, k, 3, i] * NL[b, k, 3, j]
                    KL[b, k, i, j] = v
                    KL[b, k, j, i] = v
        for r in range(nr):
            s = BR[b, r]
            for i in range(n):
                NR[b, r, i] = 0.0
            for j in range(m):
                t = AR[b, r, j]
                if t != 0.0:
                    s -= t * X0[b, j]
                    for i in range(n):
                        NR[b, r, i] -= t * V[b, j, i]
            S0[b, r] = s
