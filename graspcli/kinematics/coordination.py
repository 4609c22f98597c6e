"""Coordinated finger motion for a desired object twist (MLS §5.7, Problem 6).

The object is to move with body twist ``V = [v; ω]`` (object frame; v the
velocity of the torque reference point, the centre of mass). Every contact
keeps what its model constrains — the normal velocity (frictionless), the
velocity of the contact point (point contact: no slip, rolling and spin
free), and the spin too (soft finger: rolling only) — exactly when the joint
rates satisfy the fundamental grasp constraint (MLS eq. 5.15)

.. math:: J_h(\\theta, x_o, \\eta)\\,\\dot\\theta = G^T(\\eta)\\,V .

The joint rates are the least-squares solution within the joint-speed
bounds ``|θ̇_j| ≤ θ̇_max,j`` (bounded-variable least squares, Stark & Parker
1995). Rows are the λ-scaled ones of :mod:`graspcli.hands.properties`
(a soft contact's spin row times λ, so every row is a velocity in m/s) and
columns are normalised; the minimum-norm solution is taken in those
columns, i.e. each joint weighted by how fast it moves its contact.

Evidence, for every twist:

* ``residual`` ‖Ŝ(J_h θ̇ − GᵀV)‖ [m/s]; the motion is ``feasible`` when it is
  at most SUBSPACE_RTOL·‖Ĝ‖‖V̂‖ (V̂ = [v; λω]).
* ``direction_feasible``: the same test without the bounds (GᵀV ∈ R(J_h)).
  Its tolerance is the one of the manipulability test of Table 5.4, and it
  is normalised by ‖Ĝ‖‖V̂‖ as that test is, so a grasp is manipulable exactly
  when every twist is direction-feasible; the twist the Table 5.4 test
  reports as unfollowable is refused here with the same residual.
* ``max_scale``: the largest factor s for which s·V can be followed within the
  bounds (a linear program); feasible within the bounds ⇔ max_scale ≥ 1.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspcli.hands.properties import column_normalizer
from graspcli.tol import AT_LIMIT_RTOL, RANK_RTOL, SUBSPACE_RTOL
from graspcli.typed import ArrayLike, FloatArray, frozen
from graspcli.wrench.system import WrenchSystem



@dataclass(frozen=True)
class CoordinatedMotion:
    """Joint rates for one object twist, with their evidence.

    Attributes
    ----------
    twist : (6,) float
        V, object frame [m/s, rad/s].
    required : (m,) float
        GᵀV: the object's velocity in each contact's constrained directions
        [m/s; rad/s for a soft contact's spin].
    joint_rates : (n,) float
        θ̇ within the bounds [rad/s or m/s].
    residual : float
        ‖Ŝ(J_h θ̇ − GᵀV)‖ [m/s].
    relative_residual : float
        residual / (‖Ĝ‖‖V̂‖).
    feasible : bool
    direction_residual : float
        The relative residual without bounds.
    direction_feasible : bool
        GᵀV ∈ R(J_h): some joint rates follow the twist (however fast).
    max_scale : float or None
        Largest s with s·V feasible within the bounds (inf without bounds or
        for V = 0; 0 when V's direction cannot be followed; None if the
        linear program failed or was not asked for).
    at_limit : tuple of int
        Joints whose rate is at its bound.
    speed_limits : (n,) float or None
        θ̇_max [rad/s or m/s].
    """

    twist: FloatArray
    required: FloatArray
    joint_rates: FloatArray
    residual: float
    relative_residual: float
    feasible: bool
    direction_residual: float
    direction_feasible: bool
    max_scale: float | None
    at_limit: tuple[int, ...]
    speed_limits: FloatArray | None


def _range_split(A: FloatArray, rtol: float = RANK_RTOL) -> tuple[FloatArray, FloatArray]:
    """(U_r, Σ_r V_rᵀ): A's numerical range basis and the reduced rows, with the same cut as Table 5.4."""
    U, s, Vt = np.linalg.svd(A, full_matrices=False)
    r = int(np.sum(s > rtol * s[0])) if s.size and s[0] > 0 else 0
    return U[:, :r], s[:r, None] * Vt[:r]


def _max_scale(A_r: FloatArray, b_r: FloatArray, bound: FloatArray) -> float | None:
    """1 / min{t : A_r θ = b_r, |θ_j| ≤ t·bound_j} over the joints with a finite bound.

    The linear program that scales the twist into the bounds (HiGHS).
    """
    from scipy.optimize import linprog

    n = A_r.shape[1]
    lim = np.flatnonzero(np.isfinite(bound))
    if not np.any(b_r) or lim.size == 0:
        return float("inf")
    c = np.zeros(n + 1)
    c[-1] = 1.0
    S = np.zeros((lim.size, n))
    S[np.arange(lim.size), lim] = 1.0
    col = -bound[lim, None]
    A_ub = np.block([[S, col], [-S, col]])
    res = linprog(c, A_ub=A_ub, b_ub=np.zeros(2 * lim.size), A_eq=np.hstack((A_r, np.zeros((A_r.shape[0], 1)))),
                  b_eq=b_r, bounds=[(None, None)] * n + [(0.0, None)], method="highs")
    if res.status != 0 or res.x is None:
        return None
    t = float(res.x[-1])
    return float("inf") if t <= 0 else 1.0 / t


def coordinated_motion(system: WrenchSystem, hand_jacobian: ArrayLike, twist: ArrayLike,
                       speed_limits: ArrayLike | None = None, *, max_scale: bool = True) -> CoordinatedMotion:
    """Joint rates that move the grasped object with body twist ``twist`` (6,) (MLS Problem 6).

    Parameters
    ----------
    system : WrenchSystem
        The contacts at this instant (G, their models, λ).
    hand_jacobian : (m, n) float
        J_h at this instant (:func:`graspcli.hands.jacobian.hand_jacobian`).
    speed_limits : (n,) float, optional
        θ̇_max per joint (> 0; inf for none) [rad/s or m/s].
    max_scale : bool
        Solve the linear program for ``max_scale`` (None when False).
    """
    Jh = np.asarray(hand_jacobian, dtype=float)
    V = np.asarray(twist, dtype=float).reshape(system.p)
    if Jh.shape[0] != system.m:
        raise ValueError(f"hand_jacobian: expected {system.m} rows, got {Jh.shape[0]}")
    n = Jh.shape[1]
    cs, rs = system.col_scale, system.row_scale
    required = system.grasp_map.T @ V
    b = cs * required  # Ĝᵀ V̂, every row in m/s
    Js = cs[:, None] * Jh
    D = column_normalizer(Js)  # the columns of the Table 5.4 test
    A = Js * D[None, :]
    norm = float(np.linalg.norm(system.scaled_grasp_map, 2)) * float(np.linalg.norm(V / rs))
    rel = (lambda r: r / norm if norm > 0 else 0.0)  # noqa: E731

    U_r, A_r = _range_split(A)
    b_r = U_r.T @ b
    out_of_range = float(np.linalg.norm(b - U_r @ b_r))
    # minimum norm; A_r has full row rank (no rows when J_h = 0)
    x_free = np.linalg.lstsq(A_r, b_r, rcond=None)[0] if A_r.shape[0] else np.zeros(n)
    dir_res = rel(out_of_range)
    direction_ok = dir_res <= SUBSPACE_RTOL

    limits = None if speed_limits is None else np.asarray(speed_limits, dtype=float).reshape(n)
    if limits is not None and np.any(~(limits > 0)):
        raise ValueError("speed_limits: expected positive joint-speed bounds (inf for none)")
    x = x_free
    if limits is not None:
        bound = limits / D  # in the normalised columns
        if np.any(np.abs(x) > bound) and A_r.shape[0]:
            from scipy.optimize import lsq_linear

            x = lsq_linear(A_r, b_r, bounds=(-bound, bound), method="bvls", lsq_solver="exact").x
        x = np.clip(x, -bound, bound)
    inner = np.linalg.norm(A_r @ x - b_r)  # 0 when J_h is zero (r = 0)
    residual = float(np.hypot(inner, out_of_range))
    rates = D * x
    if not max_scale:
        scale: float | None = None
    elif not direction_ok:
        scale = 0.0
    elif limits is None:
        scale = float("inf")
    else:
        scale = _max_scale(A_r, b_r, limits / D)
    at_limit = () if limits is None else tuple(
        int(j) for j in np.flatnonzero(np.abs(rates) >= limits * (1.0 - AT_LIMIT_RTOL)))
    return CoordinatedMotion(
        twist=frozen(V), required=frozen(required), joint_rates=frozen(rates), residual=residual,
        relative_residual=rel(residual), feasible=rel(residual) <= SUBSPACE_RTOL, direction_residual=dir_res,
        direction_feasible=direction_ok, max_scale=scale, at_limit=at_limit,
        speed_limits=None if limits is None else frozen(limits),
    )
