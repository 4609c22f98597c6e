"""``gradient_flow``: DEXMART's discretised gradient flow (Lippiello, Siciliano & Villani).

The cost Φ(P) = tr(Wp P + Wb P⁻¹) decreases along the linearly constrained
gradient flow

.. math:: ξ(\\dot P) = Q\\,ξ(P^{-1} W_b P^{-1} - W_p),\\qquad Q = I - A^+A,

where ξ(P) = [c; τ_B] stacks the contact forces and the joint-torque slacks
and A ξ = b are the grasp and torque equilibrium equations. In the reduced
coordinates x = x₀ + V y the projection Q becomes the fixed metric
M = I + Σ_limits n_r n_rᵀ (V is orthonormal; the slacks move with NR y), so
the flow is ẏ = −M⁻¹∇f. It is integrated by explicit Euler steps whose
length follows the flow's local stiffness: the Barzilai–Borwein estimate
h = sᵀMs / sᵀ(g_k − g_{k−1}) from the last step s, halved until the step stays
inside P ≻ 0 and decreases Φ below the maximum of the last ten values (a
non-monotone Armijo test, Grippo et al. 1986). Fixed or merely doubled steps
creep along the stiff torsion directions of soft contacts (mn/μt with μt of
millimetres); the spectral step does not. It serves the analytic centre as
well. First order and linearly convergent, like the continuous flow; the
Newton decrement is evaluated every few steps only as the stopping test.
"""
from __future__ import annotations

import numpy as np

from graspcli.forces.lmi import barrier, linalg
from graspcli.forces.lmi.status import MAXITER, OK, STALLED
from graspcli.forces.solvers.newton import objective_weights
from graspcli.kernel_cache import njit
from graspcli.tol import ARMIJO_FRACTION, GFO_FIRST_ORDER_MAXIT, GFO_FIRST_ORDER_TOL

METHOD = "gradient_flow"
CHECK_EVERY = 10
#: Values remembered by the non-monotone step test.
HISTORY = 10


@njit(cache=True, error_model="numpy")
def gradient_flow(y, D, c, kappa, beta, gamma, limit_row, tol, maxit, out):
    """Euler steps of the projected flow from a strictly admissible y (in place)."""
    Z0, NL, KL, EL, LL, S0, NR, LR, BAND = D
    n = y.shape[0]
    M = np.eye(n)
    for r in range(S0.shape[0]):
        if limit_row[r]:
            for i in range(n):
                for j in range(n):
                    M[i, j] += NR[r, i] * NR[r, j]
    Lm = np.empty((n, n))
    if not linalg.cholesky(M, Lm):
        return STALLED, 0
    g = np.empty(n)
    H = np.empty((n, n))
    L = np.empty((n, n))
    d = np.empty(n)
    w = np.empty(n)
    yt = np.empty(n)
    h = 1.0
    gp = np.empty(n)
    yp = np.empty(n)
    hist = np.full(HISTORY, -np.inf)
    nl, nr = Z0.shape[0], S0.shape[0]
    zb, dzb, sr, dsr = barrier.line_workspace(nl, nr)
    barrier.rescale(y, D, c, kappa, 1.0, beta, gamma, zb, dzb, sr, dsr, d)
    for it in range(maxit):
        f, active = barrier.metric_gradient(y, D, c, kappa, 1.0, beta, gamma, Lm, g, H, d)
        if it % CHECK_EVERY == 0:
            lam2 = barrier.newton_decrement(y, D, c, kappa, 1.0, beta, gamma, gp, H, L, w)
            out[0], out[1], out[2] = f, lam2, active
            if lam2 <= 2.0 * tol * (1.0 + abs(f)):
                return OK, it
        if it > 0:  # Barzilai–Borwein step from the last move s = y − yp, r = g − gp
            sms = 0.0
            sr = 0.0
            for i in range(n):
                si = y[i] - yp[i]
                acc = 0.0
                for j in range(n):
                    acc += M[i, j] * (y[j] - yp[j])
                sms += si * acc
                sr += si * (g[i] - gp[i])
            if sr > 0.0 and sms > 0.0:
                h = sms / sr
        hist[it % HISTORY] = f
        fref = hist.max()
        slope = 0.0
        for i in range(n):
            slope += g[i] * d[i]
        if not slope < 0.0:
            return STALLED, it
        accepted = False
        for _ in range(80):
            for i in range(n):
                yt[i] = y[i] + h * d[i]
            ft, _a = barrier.evaluate(yt, D, c, kappa, 1.0, beta, gamma, 0, gp, H)
            if ft <= fref + ARMIJO_FRACTION * h * slope:
                accepted = True
                break
            h *= 0.5
        if not accepted:
            lam2 = barrier.newton_decrement(y, D, c, kappa, 1.0, beta, gamma, gp, H, L, w)
            out[0], out[1], out[2] = f, lam2, active
            return (OK if lam2 <= 2.0 * tol * (1.0 + abs(f)) else STALLED), it
        for i in range(n):
            yp[i] = y[i]
            gp[i] = g[i]
            y[i] = yt[i]
    return MAXITER, maxit


@njit(cache=True, error_model="numpy")
def gradient_flow_all(Y, DS, C, kappa, beta, gamma, limit_row, tol, maxit, todo, status, iters, info):
    for b in range(Y.shape[0]):
        if todo[b]:
            status[b], iters[b] = gradient_flow(Y[b], linalg.problem(DS, b), C[b], kappa, beta, gamma, limit_row, tol, maxit, info[b])


def run(R, Y, todo, status, iters, info) -> None:
    """Solve every problem of R with todo[b] from Y[b] (in place)."""
    beta, gamma = objective_weights(R.programs[0].objective)
    gradient_flow_all(Y, R.D, R.c, R.kappa, beta, gamma, np.ascontiguousarray(R.limit_row, dtype=np.bool_),
                      GFO_FIRST_ORDER_TOL, GFO_FIRST_ORDER_MAXIT, todo, status, iters, info)

