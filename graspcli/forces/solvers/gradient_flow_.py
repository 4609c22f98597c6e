"""``gradient_flow``: DEXMART's discretised gradient flow (Lippiello, Siciliano & Villani).

The cost Φ(P) = tr(Wp P + Wb P⁻¹) decreases along the linearly constrained
gradient flow

.. math:: ξ(\\dot P) = Q\\,ξ(P^{-1} W_b P^{-1} - W_p),\\qquad Q = I - A^+A,

where ξ(P) = [c; τ_B] stacks the contact forces and the joint-torque slacks
and A ξ = b are the grasp and torque equilibrium equations. In the reduced
coordinates x = x₀ + V y the projection Q becomes the fixed metric
M = I + Σ_limits n_r n_rᵀ (V is orthonormal; the slacks move with NR y), so
the flow is ẏ = −M⁻¹∇f. It is integrated by explicit Euler steps whose
length adapts (doubled after an accepted step, halved until the step stays
inside P ≻ 0 and decreases Φ enough), and it serves the analytic centre as
well. First order and linearly convergent, like the continuous flow; the
Newton decrement is evaluated every few steps only as the stopping test.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from graspcli.forces import lmi_kernels as K
from graspcli.forces.batch import solve_one
from graspcli.forces.program import ForceProgram
from graspcli.forces.solution import ForceSolution
from graspcli.forces.solvers.newton_ import objective_weights
from graspcli.tol import GFO_FIRST_ORDER_MAXIT, GFO_FIRST_ORDER_TOL

METHOD = "gradient_flow"
CHECK_EVERY = 10


@njit(cache=True)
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
    if not K.cholesky(M, Lm):
        return K.STALLED, 0
    g = np.empty(n)
    H = np.empty((n, n))
    L = np.empty((n, n))
    d = np.empty(n)
    w = np.empty(n)
    yt = np.empty(n)
    h = -1.0
    for it in range(maxit):
        f, active = K.metric_gradient(y, D, c, kappa, 1.0, beta, gamma, Lm, g, H, d)
        if it % CHECK_EVERY == 0:
            lam2 = K.newton_decrement(y, D, c, kappa, 1.0, beta, gamma, g, H, L, w)
            out[0], out[1], out[2] = f, lam2, active
            if lam2 <= 2.0 * tol * (1.0 + abs(f)):
                return K.OK, it
        slope = 0.0
        for i in range(n):
            slope += g[i] * d[i]
        if not slope < 0.0:
            return K.STALLED, it
        if h < 0.0:
            h = 1.0
        accepted = False
        for _ in range(80):
            for i in range(n):
                yt[i] = y[i] + h * d[i]
            ft, _a = K.evaluate(yt, D, c, kappa, 1.0, beta, gamma, 0, g, H)
            if ft <= f + 0.25 * h * slope:
                accepted = True
                break
            h *= 0.5
        if not accepted:
            lam2 = K.newton_decrement(y, D, c, kappa, 1.0, beta, gamma, g, H, L, w)
            out[0], out[1], out[2] = f, lam2, active
            return (K.OK if lam2 <= 2.0 * tol * (1.0 + abs(f)) else K.STALLED), it
        for i in range(n):
            y[i] = yt[i]
        h *= 2.0
    return K.MAXITER, maxit


@njit(cache=True)
def gradient_flow_all(Y, DS, C, kappa, beta, gamma, limit_row, tol, maxit, todo, status, iters, info):
    for b in range(Y.shape[0]):
        if todo[b]:
            status[b], iters[b] = gradient_flow(Y[b], K.problem(DS, b), C[b], kappa, beta, gamma, limit_row, tol, maxit, info[b])


def run(R, Y, todo, status, iters, info) -> None:
    """Solve every problem of R with todo[b] from Y[b] (in place)."""
    beta, gamma = objective_weights(R.programs[0].objective)
    gradient_flow_all(Y, R.D, R.c, R.kappa, beta, gamma, np.ascontiguousarray(R.limit_row, dtype=np.bool_),
                      GFO_FIRST_ORDER_TOL, GFO_FIRST_ORDER_MAXIT, todo, status, iters, info)


def solve(program: ForceProgram) -> ForceSolution:
    """Solve an ``analytic_center`` or ``barrier`` program."""
    return solve_one(program, METHOD)
