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

from graspcli.forces.lmi import barrier, linalg
from graspcli.forces.lmi.status import MAXITER, OK, STALLED
from graspcli.forces.solvers.newton import objective_weights
from graspcli.kernel_cache import njit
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


def run(R, Y, todo, status, iters, info) -> None:
    """Solve every problem of R with todo[b] from Y[b] (in place)."""
    beta, gamma = objective_weights(R.programs[0].objective)
    dikin_all(Y, R.D, R.c, R.kappa, beta, gamma, GFO_FIRST_ORDER_TOL, GFO_FIRST_ORDER_MAXIT, todo, status, iters, info)

