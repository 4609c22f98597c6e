"""``batched``: many force programs of one shape solved by one compiled kernel.

``min_normal_sum`` and ``min_norm`` are second-order-cone programs on the LMI
blocks. In the reduced coordinates y (x = x₀ + V y) they read

.. math:: \\min_y\\; c·y + \\tfrac{κ}{2}\\lVert y\\rVert^2 \\quad\\text{s.t.}\\quad
          s = h - G y \\in K = L^{n_l} \\times \\mathbb{R}_+^{n_r},\\qquad h = (Z_0, S_0),\\; G = -(N_L, N_R)

and are solved by a primal–dual interior-point method with Nesterov–Todd
scaling and Mehrotra's predictor–corrector, in the form of CVXOPT's coneqp
(Vandenberghe 2010, "The CVXOPT linear and quadratic cone program solvers"):
an infeasible start (no phase I), one n×n Cholesky factorisation and two
solves per iteration, 8–15 iterations. It stops when the primal and dual
residuals are below GFO_TOL relative and the duality gap sᵀz is below
GFO_GAP_RTOL·|f|: a certified relative accuracy of the optimum. The 2×2
blocks are Lorentz cones padded to 4 coordinates; a padded coordinate stays
exactly 0 in s, z and every step.

``analytic_center`` and ``barrier`` are solved by Newton's method with an
exact line search, from the closed-form :func:`graspcli.forces.batch.squeeze_start`
where it applies (HTL00's phase I otherwise).

Use :func:`graspcli.forces.batch.solve_batch` for many programs at once;
``solve`` here is a batch of one.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from graspcli.forces import lmi_kernels as K
from graspcli.forces.batch import solve_one
from graspcli.forces.program import LMI_OBJECTIVES, ForceProgram
from graspcli.forces.solution import ForceSolution
from graspcli.forces.solvers import newton_
from graspcli.tol import DUAL_TOL, GFO_GAP_RTOL, GFO_MAXIT, GFO_TOL_K

METHOD = "batched"

#: Fraction of the step to the cone boundary taken by the primal–dual method.
STEP_FRACTION = 0.99


#: Iterative-refinement steps per solve of the reduced KKT system.
REFINEMENT_STEPS = 1

#: Refinement starts once the gap is below this fraction of |f|: before that
#: W⁻² is mild and the plain Cholesky solve is accurate enough.
REFINE_BELOW = 1e-5

#: Relative static regularisation of the reduced KKT matrix (keeps the
#: Cholesky factorisation defined as W⁻² grows without bound).
REGULARIZATION = 1e-13


@njit(cache=True, error_model="numpy")
def nt_scaling(s, z, v):
    """Nesterov–Todd scaling of one Lorentz block: fills v (4,), returns β.

    With s̄ = s/√(sᵀJs), z̄ = z/√(zᵀJz), γ = √((1 + s̄ᵀz̄)/2), w̄ = (s̄ + J z̄)/(2γ)
    and v = (w̄ + e)/√(2(w̄₀ + 1)) (so vᵀJv = 1), W = β(2 v vᵀ − J) with
    β = √(√(sᵀJs)/√(zᵀJz)) satisfies W z = W⁻¹ s (= λ); W⁻¹ = (2 J v vᵀ J − J)/β.
    """
    sn = math.sqrt(s[0] * s[0] - s[1] * s[1] - s[2] * s[2] - s[3] * s[3])
    zn = math.sqrt(z[0] * z[0] - z[1] * z[1] - z[2] * z[2] - z[3] * z[3])
    dot = (s[0] * z[0] + s[1] * z[1] + s[2] * z[2] + s[3] * z[3]) / (sn * zn)
    gam = math.sqrt(0.5 * (1.0 + dot))
    w0 = (s[0] / sn + z[0] / zn) / (2.0 * gam)
    k = 1.0 / math.sqrt(2.0 * (w0 + 1.0))
    v[0] = (w0 + 1.0) * k
    for a in range(1, 4):
        v[a] = (s[a] / sn - z[a] / zn) / (2.0 * gam) * k
    return math.sqrt(sn / zn)


@njit(cache=True, error_model="numpy")
def apply_w(wbar, beta, v, out, inverse):
    """out = W v (inverse=False) or W⁻¹ v, for W = β(2 w̄ w̄ᵀ − J)."""
    if not inverse:
        t = 2.0 * (wbar[0] * v[0] + wbar[1] * v[1] + wbar[2] * v[2] + wbar[3] * v[3])
        out[0] = beta * (t * wbar[0] - v[0])
        for a in range(1, 4):
            out[a] = beta * (t * wbar[a] + v[a])
    else:
        # J w̄ = (w̄0, −w̄1, −w̄2, −w̄3)
        t = 2.0 * (wbar[0] * v[0] - wbar[1] * v[1] - wbar[2] * v[2] - wbar[3] * v[3])
        out[0] = (t * wbar[0] - v[0]) / beta
        for a in range(1, 4):
            out[a] = (-t * wbar[a] + v[a]) / beta


@njit(cache=True, error_model="numpy")
def jordan_divide(lam, d, out):
    """out = λ⧵d, the x with λ ∘ x = d (x∘y = (xᵀy, x0 y1 + y0 x1))."""
    det = lam[0] * lam[0] - lam[1] * lam[1] - lam[2] * lam[2] - lam[3] * lam[3]
    x0 = (lam[0] * d[0] - lam[1] * d[1] - lam[2] * d[2] - lam[3] * d[3]) / det
    out[0] = x0
    for a in range(1, 4):
        out[a] = (d[a] - x0 * lam[a]) / lam[0]


@njit(cache=True, error_model="numpy")
def pd_socp(y, D, c, kappa, const, rtol, maxit, out):
    """Primal–dual IPM for min c·y + κ/2‖y‖² s.t. Z0 + NL y ∈ L, S0 + NR y ≥ 0 (y updated in place).

    ``out`` receives (primal objective + const, complementarity gap sᵀz, relative
    dual residual).
    Returns (status, iterations).
    """
    Z0, NL, KL, EL, LL, S0, NR, LR, BAND = D
    n = y.shape[0]
    nl, nr = Z0.shape[0], S0.shape[0]
    # scale the slacks to O(1): y = σ y', h = σ h'; κ' = σ κ
    sig = 1.0
    for b in range(nl):
        for a in range(4):
            sig = max(sig, abs(Z0[b, a]))
    for r in range(nr):
        sig = max(sig, abs(S0[r]))
    kap = sig * kappa
    deg = nl + nr
    s = np.empty((nl, 4))
    z = np.empty((nl, 4))
    sr = np.empty(nr)
    zr = np.empty(nr)
    ds = np.empty((nl, 4))
    dz = np.empty((nl, 4))
    dsr = np.empty(nr)
    dzr = np.empty(nr)
    rz = np.empty((nl, 4))
    rzr = np.empty(nr)
    rx = np.empty(n)
    wbar = np.empty((nl, 4))
    beta = np.empty(nl)
    lam = np.empty((nl, 4))
    lamr = np.empty(nr)
    wr = np.empty(nr)
    H = np.empty((n, n))
    L = np.empty((n, n))
    Hraw = np.empty((n, n))
    res = np.empty(n)
    ddy = np.empty(n)
    dy = np.empty(n)
    rhs = np.empty(n)
    t = np.empty((nl, 4))
    tr = np.empty(nr)
    u = np.empty(4)
    v = np.empty(4)
    gw = np.empty(n)
    gu = np.empty(n)
    dsa = np.empty((nl, 4))
    dza = np.empty((nl, 4))
    dsra = np.empty(nr)
    dzra = np.empty(nr)
    dd = np.empty(4)
    yp = np.zeros(n)  # y' = y/σ; starts at 0 (x = x₀)
    # start: s = h shifted into the cone, z = e (CVXOPT's shift rule, on the scaled data)
    alpha_p = -1e300
    for b in range(nl):
        for a in range(4):
            s[b, a] = Z0[b, a] / sig
        alpha_p = max(alpha_p, -(s[b, 0] - math.sqrt(s[b, 1] ** 2 + s[b, 2] ** 2 + s[b, 3] ** 2)))
    for r in range(nr):
        sr[r] = S0[r] / sig
        alpha_p = max(alpha_p, -sr[r])
    if alpha_p >= -1e-8:
        for b in range(nl):
            s[b, 0] += 1.0 + alpha_p
        for r in range(nr):
            sr[r] += 1.0 + alpha_p
    for b in range(nl):
        z[b, 0] = 1.0
        z[b, 1] = 0.0
        z[b, 2] = 0.0
        z[b, 3] = 0.0
    for r in range(nr):
        zr[r] = 1.0
    cnorm = 0.0
    for i in range(n):
        cnorm += c[i] * c[i]
    cnorm = max(1.0, math.sqrt(cnorm))
    hnorm = 0.0
    for b in range(nl):
        for a in range(4):
            hnorm += (Z0[b, a] / sig) ** 2
    for r in range(nr):
        hnorm += (S0[r] / sig) ** 2
    hnorm = max(1.0, math.sqrt(hnorm))
    for it in range(maxit + 1):
        # residuals: rx = P y' + c + Gᵀz with G = −N; rz = s + G y' − h = s − (h + N y')
        pcost = 0.0
        for i in range(n):
            rx[i] = c[i] + kap * yp[i]
            pcost += c[i] * yp[i] + 0.5 * kap * yp[i] * yp[i]
        gap = 0.0
        hz = 0.0
        for b in range(nl):
            for a in range(4):
                acc = Z0[b, a] / sig
                for i in range(n):
                    acc += NL[b, a, i] * yp[i]
                rz[b, a] = s[b, a] - acc
                gap += s[b, a] * z[b, a]
                hz += Z0[b, a] / sig * z[b, a]
            for i in range(n):
                rx[i] -= NL[b, 0, i] * z[b, 0] + NL[b, 1, i] * z[b, 1] + NL[b, 2, i] * z[b, 2] + NL[b, 3, i] * z[b, 3]
        for r in range(nr):
            acc = S0[r] / sig
            for i in range(n):
                acc += NR[r, i] * yp[i]
                rx[i] -= NR[r, i] * zr[r]
            rzr[r] = sr[r] - acc
            gap += sr[r] * zr[r]
            hz += S0[r] / sig * zr[r]
        pres = 0.0
        for b in range(nl):
            for a in range(4):
                pres += rz[b, a] * rz[b, a]
        for r in range(nr):
            pres += rzr[r] * rzr[r]
        pres = math.sqrt(pres) / hnorm
        dres = 0.0
        for i in range(n):
            dres += rx[i] * rx[i]
        dres = math.sqrt(dres) / cnorm
        out[0] = sig * pcost + const
        out[1] = sig * gap
        out[2] = dres
        for i in range(n):
            y[i] = sig * yp[i]
        fabs = max(abs(sig * pcost + const), 1e-300)
        primal_done = pres <= GFO_TOL_K and sig * gap <= rtol * fabs
        if primal_done and dres <= DUAL_TOL:
            return K.OK, it
        if it == maxit:
            break
        # Nesterov–Todd scaling and the reduced KKT matrix H = P + Gᵀ W⁻² G
        for i in range(n):
            for j in range(n):
                H[i, j] = 0.0
            H[i, i] = kap
        for b in range(nl):
            beta[b] = nt_scaling(s[b], z[b], wbar[b])
            apply_w(wbar[b], beta[b], z[b], lam[b], False)
            # W⁻² = (4(uᵀu) u uᵀ − 2(u w̄ᵀ + w̄ uᵀ) + I)/β² with u = J w̄
            u[0] = wbar[b, 0]
            for a in range(1, 4):
                u[a] = -wbar[b, a]
            uu = u[0] * u[0] + u[1] * u[1] + u[2] * u[2] + u[3] * u[3]
            for i in range(n):
                gu[i] = NL[b, 0, i] * u[0] + NL[b, 1, i] * u[1] + NL[b, 2, i] * u[2] + NL[b, 3, i] * u[3]
                gw[i] = NL[b, 0, i] * wbar[b, 0] + NL[b, 1, i] * wbar[b, 1] + NL[b, 2, i] * wbar[b, 2] + NL[b, 3, i] * wbar[b, 3]
            ib2 = 1.0 / (beta[b] * beta[b])
            for i in range(n):
                a4 = 4.0 * uu * gu[i]
                n0 = 2.0 * NL[b, 0, i]
                for j in range(i, n):
                    # NLᵀNL = 2 n₀n₀ᵀ − NLᵀJNL (KL is precomputed)
                    nn = n0 * NL[b, 0, j] - KL[b, i, j]
                    H[i, j] += ib2 * (a4 * gu[j] - 2.0 * (gu[i] * gw[j] + gw[i] * gu[j]) + nn)
        for r in range(nr):
            wr[r] = math.sqrt(sr[r] / zr[r])
            lamr[r] = math.sqrt(sr[r] * zr[r])
            f = zr[r] / sr[r]
            for i in range(n):
                for j in range(i, n):
                    H[i, j] += f * NR[r, i] * NR[r, j]
        hmax = 0.0
        for i in range(n):
            hmax = max(hmax, H[i, i])
            for j in range(i):
                H[i, j] = H[j, i]
        for i in range(n):
            for j in range(n):
                Hraw[i, j] = H[i, j]
            H[i, i] += REGULARIZATION * hmax  # static regularisation, as clarabel's
        if not K.cholesky(H, L):
            # W⁻² outgrew double precision: the primal point is done if its residual and gap are
            return (K.OK if primal_done else K.STALLED), it
        mu = gap / deg
        sigma = 0.0
        refine = sig * gap <= REFINE_BELOW * fabs
        for phase in range(2):
            # right-hand side d_s of λ ∘ (W Δz + W⁻¹ Δs) = d_s; then t = rz + W(λ⧵d_s)
            for b in range(nl):
                if phase == 0:
                    # d_s = −λ∘λ, so W(λ⧵d_s) = −W λ = −s
                    for a in range(4):
                        t[b, a] = rz[b, a] - s[b, a]
                else:
                    apply_w(wbar[b], beta[b], dsa[b], u, True)  # W⁻¹Δs_aff
                    apply_w(wbar[b], beta[b], dza[b], v, False)  # W Δz_aff
                    lamsq0 = lam[b, 0] ** 2 + lam[b, 1] ** 2 + lam[b, 2] ** 2 + lam[b, 3] ** 2
                    uv0 = u[0] * v[0] + u[1] * v[1] + u[2] * v[2] + u[3] * v[3]
                    dd[0] = -lamsq0 - uv0 + sigma * mu
                    for a in range(1, 4):
                        dd[a] = -2.0 * lam[b, 0] * lam[b, a] - (u[0] * v[a] + v[0] * u[a])
                    jordan_divide(lam[b], dd, v)
                    apply_w(wbar[b], beta[b], v, u, False)
                    for a in range(4):
                        t[b, a] = rz[b, a] + u[a]
            for r in range(nr):
                if phase == 0:
                    tr[r] = rzr[r] - sr[r]
                else:
                    dd0 = -lamr[r] * lamr[r] - (dsra[r] / wr[r]) * (dzra[r] * wr[r]) + sigma * mu
                    tr[r] = rzr[r] + wr[r] * dd0 / lamr[r]
            # Δy = H⁻¹(−rx − Gᵀ W⁻² t); with G = −N: −Gᵀ W⁻² t = Nᵀ W⁻² t
            for i in range(n):
                rhs[i] = -rx[i]
            for b in range(nl):
                apply_w(wbar[b], beta[b], t[b], u, True)
                apply_w(wbar[b], beta[b], u, v, True)  # W⁻² t
                for a in range(4):
                    dz[b, a] = v[a]
                for i in range(n):
                    rhs[i] += NL[b, 0, i] * v[0] + NL[b, 1, i] * v[1] + NL[b, 2, i] * v[2] + NL[b, 3, i] * v[3]
            for r in range(nr):
                dzr[r] = tr[r] * zr[r] / sr[r]
                for i in range(n):
                    rhs[i] += NR[r, i] * dzr[r]
            K.chol_solve(L, rhs, dy)
            for _ in range(REFINEMENT_STEPS if refine else 0):  # iterative refinement, once H is ill-conditioned
                for i in range(n):
                    acc = rhs[i]
                    for j in range(n):
                        acc -= Hraw[i, j] * dy[j]
                    res[i] = acc
                K.chol_solve(L, res, ddy)
                for i in range(n):
                    dy[i] += ddy[i]
            # Δz = W⁻²(G Δy + t) = W⁻²(t − N Δy); Δs from the linear equation, Δs = N Δy − rz,
            # which keeps the primal residual exactly (1 − α)·rz (W² Δz loses digits near the optimum)
            for b in range(nl):
                for a in range(4):
                    acc = 0.0
                    for i in range(n):
                        acc += NL[b, a, i] * dy[i]
                    v[a] = -acc
                    ds[b, a] = acc - rz[b, a]
                apply_w(wbar[b], beta[b], v, u, True)
                apply_w(wbar[b], beta[b], u, v, True)
                for a in range(4):
                    dz[b, a] += v[a]
            for r in range(nr):
                acc = 0.0
                for i in range(n):
                    acc += NR[r, i] * dy[i]
                dzr[r] += -acc * zr[r] / sr[r]
                dsr[r] = acc - rzr[r]
            ap = min(K.max_step(s, ds, sr, dsr), K.max_step(z, dz, zr, dzr))
            if phase == 0:
                a_aff = min(1.0, ap)
                sigma = (1.0 - a_aff) ** 3
                for b in range(nl):
                    for a in range(4):
                        dsa[b, a] = ds[b, a]
                        dza[b, a] = dz[b, a]
                for r in range(nr):
                    dsra[r] = dsr[r]
                    dzra[r] = dzr[r]
        step = min(1.0, STEP_FRACTION * ap)
        for i in range(n):
            yp[i] += step * dy[i]
        for b in range(nl):
            for a in range(4):
                s[b, a] += step * ds[b, a]
                z[b, a] += step * dz[b, a]
        for r in range(nr):
            sr[r] += step * dsr[r]
            zr[r] += step * dzr[r]
    return K.MAXITER, maxit


@njit(cache=True, error_model="numpy")
def pd_socp_all(Y, DS, C, kappa, CONST, rtol, maxit, todo, status, iters, info):
    for b in range(Y.shape[0]):
        if todo[b]:
            status[b], iters[b] = pd_socp(Y[b], K.problem(DS, b), C[b], kappa, CONST[b], rtol, maxit, info[b])


def run(R, Y, todo, status, iters, info) -> None:
    """Solve every problem of R with todo[b] (Y[b]: the start for LMI objectives; the SOCPs start at y = 0)."""
    if R.programs[0].objective in LMI_OBJECTIVES:
        newton_.run(R, Y, todo, status, iters, info, exact=1)
        return
    pd_socp_all(Y, R.D, R.c, R.kappa, R.const, GFO_GAP_RTOL, GFO_MAXIT, todo, status, iters, info)


#: the SOCPs need no interior start (the primal–dual method starts infeasible)
NEEDS_START = ("analytic_center", "barrier")


def solve(program: ForceProgram) -> ForceSolution:
    """Solve one program (min_normal_sum, min_norm, analytic_center or barrier)."""
    return solve_one(program, METHOD)
