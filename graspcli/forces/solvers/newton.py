"""``newton``: Newton's method with HHM02's estimated step size (MLS §5.6, Algorithm 2).

Helmke, Hüper & Moore (2002) step on the affine slice of S₊₊ along the Newton
direction, α = (1 + 2λ − √(1 + 4λ)) / (2λ²) with λ the Newton decrement,
which needs no line search and keeps P ≻ 0; convergence is quadratic near
the optimum. Newton's method is affine invariant, so the iterates in the
reduced coordinates y (x = x₀ + V y) are those on P. The kernel is
:func:`graspcli.forces.lmi.newton.newton`, run over a stack in SIMD lanes by
:func:`graspcli.forces.lmi.lane_newton.newton_lanes` (the same results bit for bit).
"""
from __future__ import annotations

import numpy as np

from graspcli.forces.lmi.lane_newton import newton_all_lanes
from graspcli.forces.lmi.newton import newton_all
from graspcli.tol import GFO_MAXIT, GFO_TOL

METHOD = "newton"


def objective_weights(objective: str) -> tuple[float, float]:
    """(β, γ) of the kernels' f: analytic centre (1, 0), DEXMART barrier (0, 1)."""
    return (1.0, 0.0) if objective == "analytic_center" else (0.0, 1.0)


def run(R, Y: np.ndarray, todo: np.ndarray, status: np.ndarray, iters: np.ndarray, info: np.ndarray, exact: int = 0) -> None:
    """Solve every problem of the reduced group R with todo[b] from Y[b] (in place).

    HHM02's step (``exact`` = 0) runs LANES problems side by side
    (:mod:`graspcli.forces.lmi.lane_newton`); the exact line search
    (``exact`` = 1: interior_point and the batched method's LMI objectives)
    one problem per call, which measured as fast (see that module).
    """
    beta, gamma = objective_weights(R.programs[0].objective)
    if exact == 0:
        newton_all_lanes(Y, R.D, R.c, R.kappa, beta, gamma, GFO_TOL, GFO_TOL, GFO_MAXIT, todo, status, iters, info)
    else:
        newton_all(Y, R.D, R.c, R.kappa, beta, gamma, GFO_TOL, GFO_TOL, GFO_MAXIT, 1, todo, status, iters, info)
