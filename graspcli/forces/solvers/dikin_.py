"""``dikin``: the Dikin-type Euclidean gradient algorithm of BFM98 (MLS §5.6, Algorithm 1).

Buss, Faybusovich & Moore (1998): move P along the Euclidean gradient of Φ
projected onto the constraint subspace T, normalised in the Dikin (Riemannian)
norm ‖ξ‖_g = √tr(P⁻¹ξP⁻¹ξ), with a line search for the best α ∈ [0, 1):

.. math:: P_{k+1} = P_k - α_k \\frac{∇_TΦ(P_k)}{\\lVert ∇_TΦ(P_k)\\rVert_g}

The Euclidean metric is the Frobenius one on P's (Hermitian) blocks, which in
z-coordinates weighs a 2×2 block by 2 and a 1×1 row by 1; projected onto
x = x₀ + V y it is the fixed metric M = Σ_b 2 N_bᵀN_b + Σ_r n_r n_rᵀ, so the
projected gradient is −M⁻¹∇f. Any α < 1 stays inside the Dikin ellipsoid and
so keeps P ≻ 0. The method is first order: it converges linearly, and the
Newton decrement is evaluated every few steps only as its stopping test.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from graspcli.forces import lmi_kernels as K
from graspcli.forces.batch import solve_one
from graspcli.forces.program import ForceProgram
from graspcli.forces.solution import ForceSolution
from graspcli.forces.solvers.newton_ import objective_weights
from graspcli.tol import GFO_FIRST_ORDER_MAXIT, GFO_FIRST_ORDER_TOL

METHOD = "dikin"

#: Steps between two evaluations of the stopping test.
CHECK_EVERY = 10


@njit(cache=True)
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


@njit(cache=True)
def dikin(y, D, c, kappa, beta, gamma, tol, maxit, out):
    """BFM98 from a strictly admissible y (in place); returns (status, iterations)."""
    Z0, NL, KL, EL, LL, S0, NR, LR, BAND = D
    n = y.shape[0]
    nl, nr = Z0.shape[0], S0.shape[0]
    M = np.zeros((n, n))
    for b in range(nl):
        for a in range(4):
            for i in range(n):
                for j in range(n):
                    M[i, j] += 2.0 * NL[b, a, i] * NL[b, a, j]
    for r in range(nr):
        for i in range(n):
            for j in range(n):
                M[i, j] += NR[r, i] * NR[r, j]
    Lm = np.empty((n, n))
    if not K.cholesky(M, Lm):
        return K.STALLED, 0
    g = np.empty(n)
    H = np.empty((n, n))
    L = np.empty((n, n))
    d = np.empty(n)
    w = np.empty(n)
    zb = np.empty((nl, 4))
    dzb = np.empty((nl, 4))
    sr = np.empty(nr)
    dsr = np.empty(nr)
    for it in range(maxit):
        f, active = K.metric_gradient(y, D, c, kappa, 1.0, beta, gamma, Lm, g, H, d)
        if it % CHECK_EVERY == 0:
            lam2 = K.newton_decrement(y, D, c, kappa, 1.0, beta, gamma, g, H, L, w)
            out[0], out[1], out[2] = f, lam2, active
            if lam2 <= 2.0 * tol * (1.0 + abs(f)):
                return K.OK, it
        K.line_setup(y, d, D, zb, dzb, sr, dsr)
        nrm = math.sqrt(dikin_norm2(zb, dzb, sr, dsr))
        if not nrm > 0.0:
            return K.STALLED, it
        for i in range(n):
            d[i] /= nrm
        alpha, _f = K.exact_line_search(y, d, D, c, kappa, 1.0, beta, gamma, zb, dzb, sr, dsr, 1.0 - 1e-9)
        if alpha == 0.0:
            lam2 = K.newton_decrement(y, D, c, kappa, 1.0, beta, gamma, g, H, L, w)
            out[0], out[1], out[2] = f, lam2, active
            return (K.OK if lam2 <= 2.0 * tol * (1.0 + abs(f)) else K.STALLED), it
        for i in range(n):
            y[i] += alpha * d[i]
    return K.MAXITER, maxit


@njit(cache=True)
def dikin_all(Y, DS, C, kappa, beta, gamma, tol, maxit, todo, status, iters, info):
    for b in range(Y.shape[0]):
        if todo[b]:
            status[b], iters[b] = dikin(Y[b], K.problem(DS, b), C[b], kappa, beta, gamma, tol, maxit, info[b])


def run(R, Y, todo, status, iters, info) -> None:
    """Solve every problem of R with todo[b] from Y[b] (in place)."""
    beta, gamma = objective_weights(R.programs[0].objective)
    dikin_all(Y, R.D, R.c, R.kappa, beta, gamma, GFO_FIRST_ORDER_TOL, GFO_FIRST_ORDER_MAXIT, todo, status, iters, info)


def solve(program: ForceProgram) -> ForceSolution:
    """Solve an ``analytic_center`` or ``barrier`` program."""
    return solve_one(program, METHOD)
