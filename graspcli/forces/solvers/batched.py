"""``batched``: many force programs of one shape solved by one compiled kernel.

``min_normal_sum`` and ``min_norm`` are second-order-cone programs on the LMI
blocks. In the reduced coordinates y (x = x₀ + V y) they read

.. math:: \\min_y\\; c·y + \\tfrac{κ}{2}\\lVert y\\rVert^2 \\quad\\text{s.t.}\\quad
          s = h - G y \\in K = L^{n_l} \\times \\mathbb{R}_+^{n_r},\\qquad h = (Z_0, S_0),\\; G = -(N_L, N_R)

and are solved by a primal–dual interior-point method with Nesterov–Todd
scaling and Mehrotra's predictor–corrector, in the form of CVXOPT's coneqp
(Vandenberghe 2010, "The CVXOPT linear and quadratic cone program solvers"):
an infeasible start (no phase I), one n×n Cholesky factorisation and two
solves per iteration, 8–15 iterations. Each iterate's own dual point gives a
weak-duality bound on f(y) − f* (:func:`_certified_bound`); a lane keeps its
best iterate and stops when that bound is below GFO_GAP_RTOL·|f|, or when it
stops falling (CERT_STALL_ITERATIONS) with the best within GFO_CERT_RTOL·|f|.
A lane whose dual iterate has become a ray (‖Nᵀz‖ ≤ SOCP_RAY_RTOL·(−h·z), the
sign of an infeasible primal) stops as INFEASIBLE, and the stacked driver
looks for the exact Farkas certificate; anything else is reported
unfinished (and the stacked driver hands it to clarabel). Near the optimum the corrector's KKT solve is refined on the full
system, whose dual row the reduced one leaves to W⁻²-amplified rounding. The 2×2
blocks are Lorentz cones padded to 4 coordinates; a padded coordinate stays
exactly 0 in s, z and every step, so a stack whose 4th coordinate is 0 in
all its data (point contacts) is iterated in 3 live coordinates: the
products with N of the 4th are skipped, with the same answers bit for bit
(:func:`_live_coordinates`; the layout of ``DS`` is unchanged). The kernel runs LANES problems side by
side, the problem index being the innermost (contiguous) axis of every
array, so that the compiler turns each loop into SIMD instructions; a lane
that finishes takes the next problem at once (benchmarks/gfo.py measures the
throughput against one problem per call).

``analytic_center`` and ``barrier`` are solved by Newton's method with an
exact line search, from the closed-form :func:`graspcli.forces.lmi.reduction.squeeze_start`
where it applies (HTL00's phase I otherwise).

The stacked driver :func:`graspcli.forces.stacked.solve_batch` runs it;
a single program is a stack of one.
"""
from __future__ import annotations

import math

import numpy as np

from graspcli.forces.lmi.lane_qr import LANES as LANES_QR
from graspcli.forces.lmi.linalg import chol_solve_lanes
from graspcli.forces.lmi.status import INFEASIBLE, MAXITER, OK, STALLED
from graspcli.forces.program import LMI_OBJECTIVES
from graspcli.forces.solvers import newton
from graspcli.kernel_cache import njit
from graspcli.tol import (
    CERT_STALL_ITERATIONS,
    DUAL_STALL_FACTOR,
    GFO_CERT_RTOL,
    GFO_GAP_RTOL,
    GFO_MAXIT,
    GFO_TOL_K,
    REFINE_BELOW,
    REFINE_STOP_RATIO,
    REGULARIZATION,
    SOCP_RAY_RTOL,
    SOCP_START_SHIFT_TOL,
)

METHOD = "batched"

#: Fraction of the step to the cone boundary taken by the primal–dual method.
STEP_FRACTION = 0.99


#: Most iterative-refinement steps per corrector solve of the KKT system, once
#: the gap is below REFINE_BELOW. The refinement is on the full system (both
#: block rows, see :func:`_lanes_direction`) with the factor of the
#: equilibrated reduced matrix (:func:`_lanes_kkt`); a lane stops as soon as
#: its residual no longer falls by REFINE_STOP_RATIO, usually after one or two
#: steps; the cap only bounds a lane that keeps creeping.
REFINEMENT_STEPS = 30

#: Problems solved side by side by :func:`pd_socp_lanes`.
LANES = LANES_QR


@njit(cache=True, error_model="numpy", inline="always")
def _lanes_w(wb, beta, v, out):
    """out = W v for every lane (wb, v, out: (4, W); beta: (W,)); W = β(2 w̄ w̄ᵀ − J)."""
    for q in range(beta.shape[0]):
        t = 2.0 * (wb[0, q] * v[0, q] + wb[1, q] * v[1, q] + wb[2, q] * v[2, q] + wb[3, q] * v[3, q])
        out[0, q] = beta[q] * (t * wb[0, q] - v[0, q])
        out[1, q] = beta[q] * (t * wb[1, q] + v[1, q])
        out[2, q] = beta[q] * (t * wb[2, q] + v[2, q])
        out[3, q] = beta[q] * (t * wb[3, q] + v[3, q])


@njit(cache=True, error_model="numpy", inline="always")
def _lanes_winv(wb, beta, v, out):
    """out = W⁻¹ v for every lane; W⁻¹ = (2 J w̄ w̄ᵀ J − J)/β."""
    for q in range(beta.shape[0]):
        t = 2.0 * (wb[0, q] * v[0, q] - wb[1, q] * v[1, q] - wb[2, q] * v[2, q] - wb[3, q] * v[3, q])
        out[0, q] = (t * wb[0, q] - v[0, q]) / beta[q]
        out[1, q] = (v[1, q] - t * wb[1, q]) / beta[q]
        out[2, q] = (v[2, q] - t * wb[2, q]) / beta[q]
        out[3, q] = (v[3, q] - t * wb[3, q]) / beta[q]


@njit(cache=True, error_model="numpy", inline="always")
def _lanes_max_step(s, ds, sr, dsr, amax):
    """amax[q] = largest α with s + α ds in the cones (inf when the ray stays inside)."""
    for q in range(amax.shape[0]):
        amax[q] = math.inf
    for b in range(s.shape[0]):
        for q in range(amax.shape[0]):
            q0 = s[b, 0, q] * s[b, 0, q] - s[b, 1, q] * s[b, 1, q] - s[b, 2, q] * s[b, 2, q] - s[b, 3, q] * s[b, 3, q]
            bb = s[b, 0, q] * ds[b, 0, q] - s[b, 1, q] * ds[b, 1, q] - s[b, 2, q] * ds[b, 2, q] - s[b, 3, q] * ds[b, 3, q]
            aa = ds[b, 0, q] * ds[b, 0, q] - ds[b, 1, q] * ds[b, 1, q] - ds[b, 2, q] * ds[b, 2, q] - ds[b, 3, q] * ds[b, 3, q]
            disc = bb * bb - aa * q0
            root = math.inf
            if aa < 0.0:
                root = (-bb - math.sqrt(disc)) / aa
            elif aa > 0.0:
                if bb < 0.0 and disc >= 0.0:
                    root = q0 / (-bb + math.sqrt(disc))
            elif bb < 0.0:
                root = -q0 / (2.0 * bb)
            amax[q] = min(amax[q], root)
    for r in range(sr.shape[0]):
        for q in range(amax.shape[0]):
            if dsr[r, q] < 0.0:
                amax[q] = min(amax[q], -sr[r, q] / dsr[r, q])


@njit(cache=True, error_model="numpy", inline="always")
def _lanes_scaled_solve(L, dsc, b, x, bs, tmp):
    """x = H⁻¹ b for every lane, L Lᵀ the factor of the equilibrated D H D (D = diag(dsc))."""
    n = b.shape[0]
    W = b.shape[1]
    for i in range(n):
        for q in range(W):
            bs[i, q] = dsc[i, q] * b[i, q]
    chol_solve_lanes(L, bs, x, tmp)
    for i in range(n):
        for q in range(W):
            x[i, q] *= dsc[i, q]


@njit(cache=True, error_model="numpy", inline="always")
def _load_lane(q, b, Z0a, NLa, S0a, NRa, C, CONST, kappa, Z0, NL, S0, NR, c, sig, kap, const, cnorm, hnorm,
               yp, s, z, sr, zr, lane):
    """Problem b into lane q of :func:`pd_socp_lanes`: its data, scaling and starting point."""
    nl, n, nr = Z0.shape[0], NL.shape[2], S0.shape[0]
    lane[q] = b
    sg = 1.0  # scale the slacks to O(1): y = σ y', h = σ h'; κ' = σ κ
    for k in range(nl):
        for a in range(4):
            Z0[k, a, q] = Z0a[b, k, a]
            sg = max(sg, abs(Z0a[b, k, a]))
            for i in range(n):
                NL[k, a, i, q] = NLa[b, k, a, i]
    for r in range(nr):
        S0[r, q] = S0a[b, r]
        sg = max(sg, abs(S0a[b, r]))
        for i in range(n):
            NR[r, i, q] = NRa[b, r, i]
    sig[q] = sg
    kap[q] = sg * kappa
    const[q] = CONST[b]
    cn = 0.0
    for i in range(n):
        c[i, q] = C[b, i]
        cn += C[b, i] * C[b, i]
        yp[i, q] = 0.0  # y' = y/σ starts at 0 (x = x₀)
    cnorm[q] = max(1.0, math.sqrt(cn))
    # start: s = h shifted into the cone, z = e (CVXOPT's shift rule, on the scaled data)
    alpha_p = -1e300
    hn = 0.0
    for k in range(nl):
        for a in range(4):
            s[k, a, q] = Z0[k, a, q] / sg
            hn += s[k, a, q] * s[k, a, q]
        alpha_p = max(alpha_p, -(s[k, 0, q] - math.sqrt(s[k, 1, q] ** 2 + s[k, 2, q] ** 2 + s[k, 3, q] ** 2)))
    for r in range(nr):
        sr[r, q] = S0[r, q] / sg
        hn += sr[r, q] * sr[r, q]
        alpha_p = max(alpha_p, -sr[r, q])
    hnorm[q] = max(1.0, math.sqrt(hn))
    if alpha_p >= -SOCP_START_SHIFT_TOL:
        for k in range(nl):
            s[k, 0, q] += 1.0 + alpha_p
        for r in range(nr):
            sr[r, q] += 1.0 + alpha_p
    for k in range(nl):
        z[k, 0, q] = 1.0
        z[k, 1, q] = 0.0
        z[k, 2, q] = 0.0
        z[k, 3, q] = 0.0
    for r in range(nr):
        zr[r, q] = 1.0


@njit(cache=True, error_model="numpy", inline="always")
def _retire_lane(q, code, it, f, gap, dres, Y, status, iters, info, lane, sig, yp, ZD, z, zr):
    """Store the result of lane q's problem: status, iterations, (f, gap, dual residual), y = σ y'
    and the dual point z of the scaled problem (Lorentz blocks, then linear rows) in ``ZD[b]``."""
    b = lane[q]
    nl = z.shape[0]
    for k in range(nl):
        for a in range(4):
            ZD[b, 4 * k + a] = z[k, a, q]
    for r in range(zr.shape[0]):
        ZD[b, 4 * nl + r] = zr[r, q]
    status[b] = code
    iters[b] = it
    info[b, 0] = f
    info[b, 1] = gap
    info[b, 2] = dres
    for i in range(yp.shape[0]):
        Y[b, i] = sig[q] * yp[i, q]


@njit(cache=True, error_model="numpy", fastmath={"contract"}, inline="always")
def _lanes_residuals(Z0, NL, S0, NR, c, kap, sig, yp, s, z, sr, zr, rx, rz, rzr, pcost, gap, pres, dres, zh, cz2, yn2,
                     acc, da, q0, q1):
    """Residuals of every lane: rx = P y' + c + Gᵀz (G = −N), rz = s − (h + N y'); cost, gap sᵀz, ‖rz‖², ‖rx‖²,
    and what the weak-duality bound of :func:`_certified_bound` needs: z·h', ‖c − Nᵀz‖², ‖y'‖², of lanes q0…q1−1."""
    n = yp.shape[0]
    nl = s.shape[0]
    nr = sr.shape[0]
    for q in range(q0, q1):
        pcost[q] = 0.0
        gap[q] = 0.0
        pres[q] = 0.0
        dres[q] = 0.0
        zh[q] = 0.0
        cz2[q] = 0.0
        yn2[q] = 0.0
    for i in range(n):
        for q in range(q0, q1):
            rx[i, q] = c[i, q] + kap[q] * yp[i, q]
            yn2[q] += yp[i, q] * yp[i, q]
            pcost[q] += c[i, q] * yp[i, q] + 0.5 * kap[q] * yp[i, q] * yp[i, q]
    # one pass over a block's N for its coordinates together (rz[k] holds h' + N y' until the end);
    # every sum keeps its order of terms, so the bits are those of one coordinate at a time
    for k in range(nl):
        for a in range(4):
            for q in range(q0, q1):
                rz[k, a, q] = Z0[k, a, q] / sig[q]
                zh[q] += rz[k, a, q] * z[k, a, q]
        if da == 4:
            for i in range(n):
                for q in range(q0, q1):
                    rz[k, 0, q] += NL[k, 0, i, q] * yp[i, q]
                    rz[k, 1, q] += NL[k, 1, i, q] * yp[i, q]
                    rz[k, 2, q] += NL[k, 2, i, q] * yp[i, q]
                    rz[k, 3, q] += NL[k, 3, i, q] * yp[i, q]
                    rx[i, q] -= NL[k, 0, i, q] * z[k, 0, q]
                    rx[i, q] -= NL[k, 1, i, q] * z[k, 1, q]
                    rx[i, q] -= NL[k, 2, i, q] * z[k, 2, q]
                    rx[i, q] -= NL[k, 3, i, q] * z[k, 3, q]
        else:  # the 4th coordinate is 0 in NL (see _live_coordinates)
            for i in range(n):
                for q in range(q0, q1):
                    rz[k, 0, q] += NL[k, 0, i, q] * yp[i, q]
                    rz[k, 1, q] += NL[k, 1, i, q] * yp[i, q]
                    rz[k, 2, q] += NL[k, 2, i, q] * yp[i, q]
                    rx[i, q] -= NL[k, 0, i, q] * z[k, 0, q]
                    rx[i, q] -= NL[k, 1, i, q] * z[k, 1, q]
                    rx[i, q] -= NL[k, 2, i, q] * z[k, 2, q]
        for a in range(4):
            for q in range(q0, q1):
                rz[k, a, q] = s[k, a, q] - rz[k, a, q]
                gap[q] += s[k, a, q] * z[k, a, q]
                pres[q] += rz[k, a, q] * rz[k, a, q]
    for r in range(nr):
        for q in range(q0, q1):
            acc[q] = S0[r, q] / sig[q]
            zh[q] += acc[q] * zr[r, q]
        for i in range(n):
            for q in range(q0, q1):
                acc[q] += NR[r, i, q] * yp[i, q]
                rx[i, q] -= NR[r, i, q] * zr[r, q]
        for q in range(q0, q1):
            rzr[r, q] = sr[r, q] - acc[q]
            gap[q] += sr[r, q] * zr[r, q]
            pres[q] += rzr[r, q] * rzr[r, q]
    for i in range(n):
        for q in range(q0, q1):
            dres[q] += rx[i, q] * rx[i, q]
            cz2[q] += (rx[i, q] - kap[q] * yp[i, q]) ** 2


@njit(cache=True, error_model="numpy", inline="always")
def _certified_bound(q, sig, pcost, zh, cz2, yn2, dres, kap):
    """Weak-duality bound on f(y) − f* of lane q's iterate [objective units], its own z being the dual point.

    For z ∈ K (an interior-point iterate is strictly inside) f* ≥ g(z) = const − z·h − ‖c − Nᵀz‖²/(2κ)
    (κ > 0); for κ = 0 the residual r = c − Nᵀz is charged as ‖r‖·‖y‖. In the scaled problem
    (y = σy', h = σh', κ' = σκ) the bound is σ(c·y' + κ'/2‖y'‖² + z·h' + ‖c − Nᵀz‖²/(2κ')).
    :func:`graspcli.forces.certificates.kernel_dual_gaps` evaluates the same bound on the unscaled data.
    """
    if kap[q] > 0.0:
        return sig[q] * (pcost[q] + zh[q] + cz2[q] / (2.0 * kap[q]))
    return sig[q] * (pcost[q] + zh[q] + math.sqrt(dres[q] * yn2[q]))


@njit(cache=True, error_model="numpy", inline="always")
def _reset_best(q, best, fbest, gbest, dbest, sig, const):
    """No certified iterate yet in lane q (its start y' = 0 stands in for the answer of a lane that never has one)."""
    best[q] = math.inf
    fbest[q] = const[q]
    gbest[q] = math.inf
    dbest[q] = math.inf


@njit(cache=True, error_model="numpy", inline="always")
def _keep_lane(q, yp, z, zr, ybest, zbest, zrbest):
    """Copy lane q's iterate (y', z) into its best-so-far store."""
    for i in range(yp.shape[0]):
        ybest[i, q] = yp[i, q]
    for k in range(z.shape[0]):
        for a in range(4):
            zbest[k, a, q] = z[k, a, q]
    for r in range(zr.shape[0]):
        zrbest[r, q] = zr[r, q]


@njit(cache=True, error_model="numpy", fastmath={"contract"}, inline="always")
def _lanes_kkt(NL, NR, kap, yp, s, z, sr, zr, wbar, beta, lam, wr, lamr, M, H, dsc, acc, da):
    """Nesterov–Todd scaling (W, λ = W z) of every lane and its reduced KKT matrix H = P + Gᵀ W⁻² G (lower triangle).

    H is equilibrated, D H D with D = diag(H)^(-1/2) in ``dsc``, and gets the
    static regularisation REGULARIZATION on its unit diagonal. Near the optimum the diagonal of
    Gᵀ W⁻² G spans many orders of magnitude (W⁻² grows without bound on the active blocks); most
    of cond(H) is that spread, which the scaling removes, so the regularisation only touches
    directions that are singular in their own scale and the iterative refinement converges in a
    step or two (a shift relative to max diag H stalled it on the small rows).
    """
    n = yp.shape[0]
    nl = s.shape[0]
    nr = sr.shape[0]
    W = acc.shape[0]
    # only the lower triangle (i ≥ j) is built: it is all that the factorisation reads
    for i in range(n):
        for j in range(i):
            for q in range(W):
                H[i, j, q] = 0.0
        for q in range(W):
            H[i, i, q] = kap[q]
    for k in range(nl):
        for q in range(W):
            sn = math.sqrt(s[k, 0, q] ** 2 - s[k, 1, q] ** 2 - s[k, 2, q] ** 2 - s[k, 3, q] ** 2)
            zn = math.sqrt(z[k, 0, q] ** 2 - z[k, 1, q] ** 2 - z[k, 2, q] ** 2 - z[k, 3, q] ** 2)
            dot = (s[k, 0, q] * z[k, 0, q] + s[k, 1, q] * z[k, 1, q] + s[k, 2, q] * z[k, 2, q]
                   + s[k, 3, q] * z[k, 3, q]) / (sn * zn)
            gam = math.sqrt(0.5 * (1.0 + dot))
            w0 = (s[k, 0, q] / sn + z[k, 0, q] / zn) / (2.0 * gam)
            kk = 1.0 / math.sqrt(2.0 * (w0 + 1.0))
            wbar[k, 0, q] = (w0 + 1.0) * kk
            wbar[k, 1, q] = (s[k, 1, q] / sn - z[k, 1, q] / zn) / (2.0 * gam) * kk
            wbar[k, 2, q] = (s[k, 2, q] / sn - z[k, 2, q] / zn) / (2.0 * gam) * kk
            wbar[k, 3, q] = (s[k, 3, q] / sn - z[k, 3, q] / zn) / (2.0 * gam) * kk
            beta[k, q] = math.sqrt(sn / zn)
        _lanes_w(wbar[k], beta[k], z[k], lam[k])
        # the block's NLᵀ W⁻² NL = MᵀM with M = W⁻¹ NL: positive semidefinite by construction
        for q in range(W):
            acc[q] = 1.0 / beta[k, q]  # one reciprocal per block, the same for each column of M
        if da == 4:
            for i in range(n):
                for q in range(W):
                    tq = 2.0 * (wbar[k, 0, q] * NL[k, 0, i, q] - wbar[k, 1, q] * NL[k, 1, i, q]
                                - wbar[k, 2, q] * NL[k, 2, i, q] - wbar[k, 3, q] * NL[k, 3, i, q])
                    ib = acc[q]
                    M[0, i, q] = (tq * wbar[k, 0, q] - NL[k, 0, i, q]) * ib
                    M[1, i, q] = (NL[k, 1, i, q] - tq * wbar[k, 1, q]) * ib
                    M[2, i, q] = (NL[k, 2, i, q] - tq * wbar[k, 2, q]) * ib
                    M[3, i, q] = (NL[k, 3, i, q] - tq * wbar[k, 3, q]) * ib
            for i in range(n):
                for j in range(i, n):
                    for q in range(W):
                        H[j, i, q] += (M[0, i, q] * M[0, j, q] + M[1, i, q] * M[1, j, q]
                                       + M[2, i, q] * M[2, j, q] + M[3, i, q] * M[3, j, q])
        else:  # 3 live coordinates: w̄₃ = 0 and NL₃ = 0, so M₃ = 0
            for i in range(n):
                for q in range(W):
                    tq = 2.0 * (wbar[k, 0, q] * NL[k, 0, i, q] - wbar[k, 1, q] * NL[k, 1, i, q]
                                - wbar[k, 2, q] * NL[k, 2, i, q])
                    ib = acc[q]
                    M[0, i, q] = (tq * wbar[k, 0, q] - NL[k, 0, i, q]) * ib
                    M[1, i, q] = (NL[k, 1, i, q] - tq * wbar[k, 1, q]) * ib
                    M[2, i, q] = (NL[k, 2, i, q] - tq * wbar[k, 2, q]) * ib
            for i in range(n):
                for j in range(i, n):
                    for q in range(W):
                        H[j, i, q] += M[0, i, q] * M[0, j, q] + M[1, i, q] * M[1, j, q] + M[2, i, q] * M[2, j, q]
    for r in range(nr):
        for q in range(W):
            wr[r, q] = math.sqrt(sr[r, q] / zr[r, q])
            lamr[r, q] = math.sqrt(sr[r, q] * zr[r, q])
            acc[q] = zr[r, q] / sr[r, q]
        for i in range(n):
            for j in range(i, n):
                for q in range(W):
                    H[j, i, q] += acc[q] * NR[r, i, q] * NR[r, j, q]
    for i in range(n):
        for q in range(W):
            # a zero column (a direction no constraint sees) keeps scale 1 and fails the factorisation
            dsc[i, q] = 1.0 / math.sqrt(H[i, i, q]) if H[i, i, q] > 0.0 else 1.0
    for i in range(n):
        for j in range(i + 1):
            for q in range(W):
                H[i, j, q] *= dsc[i, q] * dsc[j, q]


@njit(cache=True, error_model="numpy", fastmath={"contract"}, inline="always")
def _lanes_cholesky(H, L, factored, acc):
    """Lane-wise Cholesky H = L Lᵀ of the equilibrated matrix, pivots floored at REGULARIZATION."""
    n = H.shape[0]
    W = acc.shape[0]
    for q in range(W):
        factored[q] = True
    for j in range(n):
        for q in range(W):
            acc[q] = H[j, j, q]
        for kq in range(j):
            for q in range(W):
                acc[q] -= L[j, kq, q] * L[j, kq, q]
        for q in range(W):
            if not acc[q] > REGULARIZATION:
                # a pivot at rounding level of the unit diagonal: raised to the floor (dynamic
                # regularisation, which the refinement on the full system then corrects); a
                # pivot that is not a number fails the lane
                if not acc[q] == acc[q]:
                    factored[q] = False
                acc[q] = REGULARIZATION if acc[q] == acc[q] else 1.0
            L[j, j, q] = math.sqrt(acc[q])
        for i in range(j + 1, n):
            for q in range(W):
                acc[q] = H[i, j, q]
            for kq in range(j):
                for q in range(W):
                    acc[q] -= L[i, kq, q] * L[j, kq, q]
            for q in range(W):
                L[i, j, q] = acc[q] / L[j, j, q]


@njit(cache=True, error_model="numpy", fastmath={"contract"}, inline="always")
def _lanes_kkt_solve(NL, NR, scaling, L, zr, sr, e1, e2, e2r, dy, dz, dzr, rhs, bs, u, v, acc, da):
    """[κ, −Nᵀ; N, W²] [dy; dz] = [e1; e2] for every lane: H dy = e1 + Nᵀ W⁻² e2, dz = W⁻²(e2 − N dy).

    ``e2`` are the Lorentz blocks' rows, ``e2r`` the linear rows'; H's factor L is of the
    equilibrated matrix (see :func:`_lanes_kkt`).
    """
    wbar, beta, lam, wr, lamr, dsc = scaling
    n = dy.shape[0]
    nl = dz.shape[0]
    nr = dzr.shape[0]
    W = acc.shape[0]
    for i in range(n):
        for q in range(W):
            rhs[i, q] = e1[i, q]
    for k in range(nl):
        _lanes_winv(wbar[k], beta[k], e2[k], u)
        _lanes_winv(wbar[k], beta[k], u, v)  # W⁻² e2
        if da == 4:
            for i in range(n):
                for q in range(W):
                    rhs[i, q] += NL[k, 0, i, q] * v[0, q] + NL[k, 1, i, q] * v[1, q] + NL[k, 2, i, q] * v[2, q] + NL[k, 3, i, q] * v[3, q]
        else:
            for i in range(n):
                for q in range(W):
                    rhs[i, q] += NL[k, 0, i, q] * v[0, q] + NL[k, 1, i, q] * v[1, q] + NL[k, 2, i, q] * v[2, q]
    for r in range(nr):
        for i in range(n):
            for q in range(W):
                rhs[i, q] += NR[r, i, q] * e2r[r, q] * zr[r, q] / sr[r, q]
    _lanes_scaled_solve(L, dsc, rhs, dy, bs, acc)
    for k in range(nl):
        for a in range(4):
            for q in range(W):
                v[a, q] = e2[k, a, q]
        if da == 4:
            for i in range(n):
                for q in range(W):
                    v[0, q] -= NL[k, 0, i, q] * dy[i, q]
                    v[1, q] -= NL[k, 1, i, q] * dy[i, q]
                    v[2, q] -= NL[k, 2, i, q] * dy[i, q]
                    v[3, q] -= NL[k, 3, i, q] * dy[i, q]
        else:
            for i in range(n):
                for q in range(W):
                    v[0, q] -= NL[k, 0, i, q] * dy[i, q]
                    v[1, q] -= NL[k, 1, i, q] * dy[i, q]
                    v[2, q] -= NL[k, 2, i, q] * dy[i, q]
        _lanes_winv(wbar[k], beta[k], v, u)
        _lanes_winv(wbar[k], beta[k], u, dz[k])
    for r in range(nr):
        for q in range(W):
            acc[q] = e2r[r, q]
        for i in range(n):
            for q in range(W):
                acc[q] -= NR[r, i, q] * dy[i, q]
        for q in range(W):
            dzr[r, q] = acc[q] * zr[r, q] / sr[r, q]


@njit(cache=True, error_model="numpy", fastmath={"contract"}, inline="always")
def _lanes_kkt_residual(NL, NR, kap, scaling, zr, sr, rx, t, tr, dy, dz, dzr, e1, e2, e2r, u, v, acc, da):
    """Residuals of [κ, −Nᵀ; N, W²] [dy; dz] = [−rx; t] for every lane: e1, e2 (blocks), e2r (rows),
    and acc[q] = the largest of their magnitudes."""
    wbar, beta, lam, wr, lamr, dsc = scaling
    n = dy.shape[0]
    nl = dz.shape[0]
    nr = dzr.shape[0]
    W = acc.shape[0]
    for i in range(n):
        for q in range(W):
            e1[i, q] = -rx[i, q] - kap[q] * dy[i, q]
    for k in range(nl):
        _lanes_w(wbar[k], beta[k], dz[k], u)
        _lanes_w(wbar[k], beta[k], u, v)  # W² dz
        for a in range(4):
            for q in range(W):
                e2[k, a, q] = t[k, a, q] - v[a, q]
        if da == 4:
            for i in range(n):
                for q in range(W):
                    e2[k, 0, q] -= NL[k, 0, i, q] * dy[i, q]
                    e1[i, q] += NL[k, 0, i, q] * dz[k, 0, q]
                    e2[k, 1, q] -= NL[k, 1, i, q] * dy[i, q]
                    e1[i, q] += NL[k, 1, i, q] * dz[k, 1, q]
                    e2[k, 2, q] -= NL[k, 2, i, q] * dy[i, q]
                    e1[i, q] += NL[k, 2, i, q] * dz[k, 2, q]
                    e2[k, 3, q] -= NL[k, 3, i, q] * dy[i, q]
                    e1[i, q] += NL[k, 3, i, q] * dz[k, 3, q]
        else:
            for i in range(n):
                for q in range(W):
                    e2[k, 0, q] -= NL[k, 0, i, q] * dy[i, q]
                    e1[i, q] += NL[k, 0, i, q] * dz[k, 0, q]
                    e2[k, 1, q] -= NL[k, 1, i, q] * dy[i, q]
                    e1[i, q] += NL[k, 1, i, q] * dz[k, 1, q]
                    e2[k, 2, q] -= NL[k, 2, i, q] * dy[i, q]
                    e1[i, q] += NL[k, 2, i, q] * dz[k, 2, q]
    for r in range(nr):
        for q in range(W):
            acc[q] = tr[r, q] - dzr[r, q] * sr[r, q] / zr[r, q]
        for i in range(n):
            for q in range(W):
                acc[q] -= NR[r, i, q] * dy[i, q]
                e1[i, q] += NR[r, i, q] * dzr[r, q]
        for q in range(W):
            e2r[r, q] = acc[q]
    for q in range(W):
        acc[q] = 0.0
    for i in range(n):
        for q in range(W):
            acc[q] = max(acc[q], abs(e1[i, q]))
    for k in range(nl):
        for a in range(4):
            for q in range(W):
                acc[q] = max(acc[q], abs(e2[k, a, q]))
    for r in range(nr):
        for q in range(W):
            acc[q] = max(acc[q], abs(e2r[r, q]))


@njit(cache=True, error_model="numpy", fastmath={"contract"}, inline="always")
def _lanes_direction(phase, NL, NR, kap, rx, rz, rzr, yp, s, z, sr, zr, scaling, L, refine, sigma, mu, work, da):
    """One Mehrotra phase of every lane: the affine predictor (phase 0, which also sets σ) or the corrector.

    Solves the reduced KKT system for (Δy, Δz, Δs) with iterative refinement
    and leaves in ``ap`` the largest step that keeps s and z in their cones.
    ``scaling`` is (wbar, beta, lam, wr, lamr) of :func:`_lanes_kkt`; ``work``
    the direction arrays (a call takes at most 30 arguments to stay inlinable).
    """
    wbar, beta, lam, wr, lamr, dsc = scaling
    t, tr, rhs, dy, res, ddy, ds, dz, dsr, dzr, dsa, dza, dsra, dzra, u, v, dd, ap, ap2, acc, bs, dyp, rprev, going = work[0]
    e2, e2r, ddz, ddzr, dzp, dzrp = work[1]
    n = yp.shape[0]
    nl = s.shape[0]
    nr = sr.shape[0]
    W = acc.shape[0]
    # right-hand side d_s of λ ∘ (W Δz + W⁻¹ Δs) = d_s; then t = rz + W(λ⧵d_s)
    for k in range(nl):
        if phase == 0:
            # d_s = −λ∘λ, so W(λ⧵d_s) = −W λ = −s
            for a in range(4):
                for q in range(W):
                    t[k, a, q] = rz[k, a, q] - s[k, a, q]
        else:
            _lanes_winv(wbar[k], beta[k], dsa[k], u)  # W⁻¹Δs_aff
            _lanes_w(wbar[k], beta[k], dza[k], v)  # W Δz_aff
            for q in range(W):
                l0 = lam[k, 0, q]
                l1 = lam[k, 1, q]
                l2 = lam[k, 2, q]
                l3 = lam[k, 3, q]
                d0 = (-(l0 * l0 + l1 * l1 + l2 * l2 + l3 * l3)
                      - (u[0, q] * v[0, q] + u[1, q] * v[1, q] + u[2, q] * v[2, q] + u[3, q] * v[3, q])
                      + sigma[q] * mu[q])
                d1 = -2.0 * l0 * l1 - (u[0, q] * v[1, q] + v[0, q] * u[1, q])
                d2 = -2.0 * l0 * l2 - (u[0, q] * v[2, q] + v[0, q] * u[2, q])
                d3 = -2.0 * l0 * l3 - (u[0, q] * v[3, q] + v[0, q] * u[3, q])
                # λ⧵d: the x with λ ∘ x = d (x∘y = (xᵀy, x0 y1 + y0 x1))
                x0 = (l0 * d0 - l1 * d1 - l2 * d2 - l3 * d3) / (l0 * l0 - l1 * l1 - l2 * l2 - l3 * l3)
                dd[0, q] = x0
                dd[1, q] = (d1 - x0 * l1) / l0
                dd[2, q] = (d2 - x0 * l2) / l0
                dd[3, q] = (d3 - x0 * l3) / l0
            _lanes_w(wbar[k], beta[k], dd, u)
            for a in range(4):
                for q in range(W):
                    t[k, a, q] = rz[k, a, q] + u[a, q]
    for r in range(nr):
        for q in range(W):
            if phase == 0:
                tr[r, q] = rzr[r, q] - sr[r, q]
            else:
                d0 = -lamr[r, q] * lamr[r, q] - (dsra[r, q] / wr[r, q]) * (dzra[r, q] * wr[r, q]) + sigma[q] * mu[q]
                tr[r, q] = rzr[r, q] + wr[r, q] * d0 / lamr[r, q]
    # the KKT system [κ, −Nᵀ; N, W²] [Δy; Δz] = [−rx; t], reduced to H Δy = −rx + Nᵀ W⁻² t
    for i in range(n):
        for q in range(W):
            res[i, q] = -rx[i, q]
    _lanes_kkt_solve(NL, NR, scaling, L, zr, sr, res, t, tr, dy, dz, dzr, rhs, bs, u, v, acc, da)
    # iterative refinement on the full system, once it is ill-conditioned: each lane goes on while the
    # largest residual of its two block rows falls by REFINE_STOP_RATIO per step, and keeps its best step.
    # Refining the reduced system alone leaves Δz = W⁻²(t − N Δy) with the rounding of t − N Δy
    # amplified by W⁻² (up to 1/gap on the active blocks), which is what the dual residual inherits.
    for q in range(W):
        # the predictor only sets σ and the corrector's second-order term: it needs no refinement
        going[q] = phase == 1 and refine[q] != 0.0
        rprev[q] = math.inf
    for _ in range(REFINEMENT_STEPS + 1):
        if not np.any(going):
            break
        _lanes_kkt_residual(NL, NR, kap, scaling, zr, sr, rx, t, tr, dy, dz, dzr, res, e2, e2r, u, v, acc, da)
        more = False
        for q in range(W):
            if going[q]:
                if acc[q] < REFINE_STOP_RATIO * rprev[q]:
                    rprev[q] = acc[q]
                    more = True
                else:
                    going[q] = False
                    if not acc[q] <= rprev[q]:  # the last correction made it worse: undo it
                        for i in range(n):
                            dy[i, q] = dyp[i, q]
                        for k in range(nl):
                            for a in range(4):
                                dz[k, a, q] = dzp[k, a, q]
                        for r in range(nr):
                            dzr[r, q] = dzrp[r, q]
        if not more:
            break
        _lanes_kkt_solve(NL, NR, scaling, L, zr, sr, res, e2, e2r, ddy, ddz, ddzr, rhs, bs, u, v, acc, da)
        for q in range(W):
            if going[q]:
                for i in range(n):
                    dyp[i, q] = dy[i, q]
                    dy[i, q] += ddy[i, q]
                for k in range(nl):
                    for a in range(4):
                        dzp[k, a, q] = dz[k, a, q]
                        dz[k, a, q] += ddz[k, a, q]
                for r in range(nr):
                    dzrp[r, q] = dzr[r, q]
                    dzr[r, q] += ddzr[r, q]
    # Δs from the linear equation, Δs = N Δy − rz, which keeps the primal residual exactly (1 − α)·rz
    for k in range(nl):
        for a in range(4):
            for q in range(W):
                ds[k, a, q] = 0.0
        if da == 4:
            for i in range(n):
                for q in range(W):
                    ds[k, 0, q] += NL[k, 0, i, q] * dy[i, q]
                    ds[k, 1, q] += NL[k, 1, i, q] * dy[i, q]
                    ds[k, 2, q] += NL[k, 2, i, q] * dy[i, q]
                    ds[k, 3, q] += NL[k, 3, i, q] * dy[i, q]
        else:
            for i in range(n):
                for q in range(W):
                    ds[k, 0, q] += NL[k, 0, i, q] * dy[i, q]
                    ds[k, 1, q] += NL[k, 1, i, q] * dy[i, q]
                    ds[k, 2, q] += NL[k, 2, i, q] * dy[i, q]
        for a in range(4):
            for q in range(W):
                ds[k, a, q] = ds[k, a, q] - rz[k, a, q]
    for r in range(nr):
        for q in range(W):
            acc[q] = 0.0
        for i in range(n):
            for q in range(W):
                acc[q] += NR[r, i, q] * dy[i, q]
        for q in range(W):
            dsr[r, q] = acc[q] - rzr[r, q]
    _lanes_max_step(s, ds, sr, dsr, ap)
    _lanes_max_step(z, dz, zr, dzr, ap2)
    for q in range(W):
        ap[q] = min(ap[q], ap2[q])
    if phase == 0:
        for q in range(W):
            a_aff = min(1.0, ap[q])
            sigma[q] = (1.0 - a_aff) ** 3
        for k in range(nl):
            for a in range(4):
                for q in range(W):
                    dsa[k, a, q] = ds[k, a, q]
                    dza[k, a, q] = dz[k, a, q]
        for r in range(nr):
            for q in range(W):
                dsra[r, q] = dsr[r, q]
                dzra[r, q] = dzr[r, q]


@njit(cache=True, error_model="numpy", fastmath={"contract"}, inline="always")
def _lanes_take_step(active, singular, ap, lit, step, dy, ds, dz, dsr, dzr, yp, s, z, sr, zr):
    """Move every stepping lane by min(1, STEP_FRACTION·α) along its direction; the others are left exactly as they are."""
    n = yp.shape[0]
    nl = s.shape[0]
    nr = sr.shape[0]
    W = ap.shape[0]
    for q in range(W):
        if active[q] and not singular[q]:
            step[q] = min(1.0, STEP_FRACTION * ap[q])
            lit[q] += 1
        else:
            step[q] = 0.0
    # a lane that takes no step is left exactly as it is: its direction may be
    # inf or nan (computed from a finished problem's residuals), and 0·nan is nan
    for i in range(n):
        for q in range(W):
            if step[q] != 0.0:
                yp[i, q] += step[q] * dy[i, q]
    for k in range(nl):
        for a in range(4):
            for q in range(W):
                if step[q] != 0.0:
                    s[k, a, q] += step[q] * ds[k, a, q]
                    z[k, a, q] += step[q] * dz[k, a, q]
    for r in range(nr):
        for q in range(W):
            if step[q] != 0.0:
                sr[r, q] += step[q] * dsr[r, q]
                zr[r, q] += step[q] * dzr[r, q]


@njit(cache=True, error_model="numpy", inline="always")
def _live_coordinates(Z0a, NLa, order):
    """Lorentz coordinates the blocks of problems ``order`` use: 4, or 3 when the last one is exactly 0 in
    every block's data (point contacts: a real 2×2 block has no σy term; the 4-coordinate layout pads it).

    A coordinate that is 0 in h and N stays exactly 0 in s, z and every step (the module docstring), so
    the kernel skips its products with N, the bulk of a block's arithmetic: the answers are the same.
    """
    for b in order:
        for k in range(Z0a.shape[1]):
            if Z0a[b, k, 3] != 0.0:
                return 4
            for i in range(NLa.shape[3]):
                if NLa[b, k, 3, i] != 0.0:
                    return 4
    return 3


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def pd_socp_lanes(Y, DS, C, kappa, CONST, rtol, maxit, todo, status, iters, info, width, ZD):
    """Primal–dual IPM for min c·y + κ/2‖y‖² s.t. Z0 + NL y ∈ L, S0 + NR y ≥ 0, for every b with todo[b].

    ``width`` problems are iterated together, each array carrying the lane
    (problem) as its last, contiguous axis, so that every inner loop runs over
    lanes and compiles to SIMD instructions. A lane whose problem has
    converged stores its result and takes the next problem, so no lane idles
    while a slow problem finishes (only the last ``width`` problems of a batch
    run with idle lanes, which keep computing on their last state and are
    never read). The arithmetic of each lane is that of one problem: CVXOPT's coneqp
    with Nesterov–Todd scaling and Mehrotra's predictor–corrector (see the
    module docstring). ``Y[b]`` receives the solution, ``info[b]`` (primal
    objective + const, complementarity gap sᵀz, relative dual residual),
    ``status[b]`` and ``iters[b]`` the outcome, ``ZD[b]`` the dual point (for
    :func:`graspcli.forces.certificates.certify_socp`).
    """
    Z0a, NLa, _KL, _EL, _LL, S0a, NRa, _LR, _BAND = DS
    n = Y.shape[1]
    nl = Z0a.shape[1]
    nr = S0a.shape[1]
    deg = nl + nr
    order = np.nonzero(todo)[0]
    count = order.shape[0]
    if count == 0:
        return
    W = max(1, min(width, count))
    da = _live_coordinates(Z0a, NLa, order)
    Z0 = np.empty((nl, 4, W))
    NL = np.empty((nl, 4, n, W))
    M = np.empty((4, n, W))
    S0 = np.empty((nr, W))
    NR = np.empty((nr, n, W))
    c = np.empty((n, W))
    sig = np.empty(W)
    kap = np.empty(W)
    const = np.empty(W)
    cnorm = np.empty(W)
    hnorm = np.empty(W)
    active = np.empty(W, dtype=np.bool_)
    lit = np.zeros(W, dtype=np.int64)  # iterations of each lane's problem
    stalls = np.zeros(W, dtype=np.int64)  # iterations since the certified bound last fell
    best = np.empty(W)  # each lane's best certified bound, and its iterate's f, gap, dual residual, y', z
    fbest = np.empty(W)
    gbest = np.empty(W)
    dbest = np.empty(W)
    singular = np.empty(W, dtype=np.bool_)  # the KKT matrix could not be factored
    lane = np.empty(W, dtype=np.int64)
    s = np.empty((nl, 4, W))
    z = np.empty((nl, 4, W))
    ds = np.empty((nl, 4, W))
    dz = np.empty((nl, 4, W))
    dsa = np.empty((nl, 4, W))
    dza = np.empty((nl, 4, W))
    rz = np.empty((nl, 4, W))
    t = np.empty((nl, 4, W))
    wbar = np.empty((nl, 4, W))
    lam = np.empty((nl, 4, W))
    beta = np.empty((nl, W))
    sr = np.empty((nr, W))
    zr = np.empty((nr, W))
    dsr = np.empty((nr, W))
    dzr = np.empty((nr, W))
    dsra = np.empty((nr, W))
    dzra = np.empty((nr, W))
    rzr = np.empty((nr, W))
    tr = np.empty((nr, W))
    wr = np.empty((nr, W))
    lamr = np.empty((nr, W))
    yp = np.empty((n, W))
    ybest = np.empty((n, W))
    zbest = np.empty((nl, 4, W))
    zrbest = np.empty((nr, W))
    zh = np.empty(W)
    cz2 = np.empty(W)
    yn2 = np.empty(W)
    rx = np.empty((n, W))
    rhs = np.empty((n, W))
    dy = np.empty((n, W))
    res = np.empty((n, W))
    ddy = np.empty((n, W))
    H = np.empty((n, n, W))
    L = np.empty((n, n, W))
    u = np.empty((4, W))
    v = np.empty((4, W))
    dd = np.empty((4, W))
    pcost = np.empty(W)
    gap = np.empty(W)
    pres = np.empty(W)
    dres = np.empty(W)
    fabs = np.empty(W)
    factored = np.empty(W, dtype=np.bool_)
    refine = np.empty(W)
    mu = np.empty(W)
    sigma = np.empty(W)
    ap = np.empty(W)
    ap2 = np.empty(W)
    step = np.empty(W)
    acc = np.empty(W)
    dsc = np.empty((n, W))
    bs = np.empty((n, W))
    dyp = np.empty((n, W))
    e2 = np.empty((nl, 4, W))
    e2r = np.empty((nr, W))
    ddz = np.empty((nl, 4, W))
    ddzr = np.empty((nr, W))
    dzp = np.empty((nl, 4, W))
    dzrp = np.empty((nr, W))
    rprev = np.empty(W)
    going = np.empty(W, dtype=np.bool_)
    for q in range(W):
        _load_lane(q, order[q], Z0a, NLa, S0a, NRa, C, CONST, kappa, Z0, NL, S0, NR, c, sig, kap, const, cnorm, hnorm,
                   yp, s, z, sr, zr, lane)
    nxt = W  # position in `order` of the next problem to load
    active[:] = True
    lit[:] = 0
    stalls[:] = 0
    for q in range(W):
        _reset_best(q, best, fbest, gbest, dbest, sig, const)
        _keep_lane(q, yp, z, zr, ybest, zbest, zrbest)
    singular[:] = False
    while True:
        _lanes_residuals(Z0, NL, S0, NR, c, kap, sig, yp, s, z, sr, zr, rx, rz, rzr, pcost, gap, pres, dres, zh, cz2,
                         yn2, acc, da, 0, W)
        left = 0
        for q in range(W):
            while active[q]:  # a lane that takes a new problem checks its start in this pass and iterates in it
                it = lit[q]
                pr = math.sqrt(pres[q]) / hnorm[q]
                dr = math.sqrt(dres[q]) / cnorm[q]
                f = sig[q] * pcost[q] + const[q]
                fabs[q] = max(abs(f), 1e-300)
                refine[q] = 1.0 if sig[q] * gap[q] <= REFINE_BELOW * fabs[q] else 0.0
                # Each lane keeps its best certified iterate. Once the gap is far below the
                # target, W⁻² amplifies the rounding of Δz and the dual residual grows again
                # (soft contacts: from 1e-9 to 1e-5 in two iterations); the bound sees that,
                # so the answer is the best iterate, and only a certified one is accepted.
                bound = _certified_bound(q, sig, pcost, zh, cz2, yn2, dres, kap)
                # a stall: once the best is acceptable, an iteration that gains less than a factor
                # DUAL_STALL_FACTOR on it; before, one that does not improve it at all
                good = best[q] <= GFO_CERT_RTOL * max(abs(fbest[q]), 1e-300)
                if pr <= GFO_TOL_K and bound < best[q]:
                    stalls[q] = stalls[q] + 1 if good and bound >= DUAL_STALL_FACTOR * best[q] else 0
                    best[q] = bound
                    fbest[q] = f
                    gbest[q] = sig[q] * gap[q]
                    dbest[q] = dr
                    _keep_lane(q, yp, z, zr, ybest, zbest, zrbest)
                elif best[q] < math.inf:
                    stalls[q] += 1
                scale = max(abs(fbest[q]), 1e-300)
                code = -1
                if best[q] <= rtol * scale:
                    code = OK
                elif pr > GFO_TOL_K and zh[q] < 0.0 and cnorm[q] + math.sqrt(cz2[q]) <= SOCP_RAY_RTOL * -zh[q]:
                    # z ∈ K with ‖Nᵀz‖ ≤ max(1, ‖c‖) + ‖c − Nᵀz‖ tiny against −h·z: were some y feasible,
                    # z·(h + N y) ≥ 0 would bound −h·z by ‖Nᵀz‖‖y‖. Iterating on only inflates z, so
                    # the lane stops here; the driver's exact Farkas check decides.
                    code = INFEASIBLE
                elif singular[q] or stalls[q] >= CERT_STALL_ITERATIONS or it == maxit:
                    # no further progress (W⁻² outgrew double precision, or the bound stopped falling)
                    if best[q] <= GFO_CERT_RTOL * scale:
                        code = OK
                    else:
                        code = MAXITER if it == maxit and not singular[q] else STALLED
                if code < 0:
                    break
                _retire_lane(q, code, it, fbest[q], gbest[q], dbest[q], Y, status, iters, info, lane, sig, ybest, ZD,
                             zbest, zrbest)
                active[q] = False
                if nxt < count:  # the lane takes the next problem at once
                    _load_lane(q, order[nxt], Z0a, NLa, S0a, NRa, C, CONST, kappa, Z0, NL, S0, NR, c, sig, kap, const,
                               cnorm, hnorm, yp, s, z, sr, zr, lane)
                    nxt += 1
                    active[q] = True
                    lit[q] = 0
                    stalls[q] = 0
                    _reset_best(q, best, fbest, gbest, dbest, sig, const)
                    _keep_lane(q, yp, z, zr, ybest, zbest, zrbest)
                    singular[q] = False
                    _lanes_residuals(Z0, NL, S0, NR, c, kap, sig, yp, s, z, sr, zr, rx, rz, rzr, pcost, gap, pres, dres, zh,
                                     cz2, yn2, acc, da, q, q + 1)
            if active[q]:
                left += 1
        if left == 0:
            break
        _lanes_kkt(NL, NR, kap, yp, s, z, sr, zr, wbar, beta, lam, wr, lamr, M, H, dsc, acc, da)
        _lanes_cholesky(H, L, factored, acc)
        for q in range(W):
            if active[q] and not factored[q]:
                singular[q] = True  # retired at the next pass, its state unchanged by this one
            mu[q] = gap[q] / deg
            sigma[q] = 0.0
        for phase in range(2):
            _lanes_direction(phase, NL, NR, kap, rx, rz, rzr, yp, s, z, sr, zr, (wbar, beta, lam, wr, lamr, dsc), L, refine,
                             sigma, mu, ((t, tr, rhs, dy, res, ddy, ds, dz, dsr, dzr, dsa, dza, dsra, dzra, u, v, dd, ap, ap2, acc,
                                          bs, dyp, rprev, going), (e2, e2r, ddz, ddzr, dzp, dzrp)), da)
        _lanes_take_step(active, singular, ap, lit, step, dy, ds, dz, dsr, dzr, yp, s, z, sr, zr)


def dual_size(R) -> int:
    """Length of one SOCP dual point: 4 per Lorentz block, 1 per linear row."""
    return 4 * R.D[0].shape[1] + R.D[5].shape[1]


def run(R, Y, todo, status, iters, info, duals=None) -> None:
    """Solve every problem of R with todo[b] (Y[b]: the start for LMI objectives; the SOCPs start at y = 0).

    ``duals`` (B, :func:`dual_size`), when given, receives each SOCP's final dual point.
    """
    if R.programs[0].objective in LMI_OBJECTIVES:
        newton.run(R, Y, todo, status, iters, info, exact=1)
        return
    ZD = np.zeros((R.size, dual_size(R))) if duals is None else duals
    pd_socp_lanes(Y, R.D, R.c, R.kappa, R.const, GFO_GAP_RTOL, GFO_MAXIT, todo, status, iters, info, LANES, ZD)


#: the SOCPs need no interior start (the primal–dual method starts infeasible)
NEEDS_START = ("analytic_center", "barrier")

