"""The simplified grasp measure ψ of MLS §5.5 and its gradient over surface coordinates.

With unit normal forces ξ on every contact (the centre of each friction cone),

.. math:: ψ(α) = ξ^T G^T A G ξ = \\Big\\|\\sum_i w_i\\Big\\|^2,\\qquad
          w_i = \\begin{bmatrix} n_i \\\\ (p_i - c)\\times n_i/λ \\end{bmatrix}

(A = diag(I, I/λ²): torques about the reference point c scaled by λ, the
contract's ``psi`` metric). ψ = 0 exactly when ξ is an internal force, so a
minimiser with ψ = 0 and a full-rank G is force closure with the unit normal
forces deep inside every cone (MLS §5.5, Problem 4 simplified).

The gradient follows from the surface geometry of each contact's chart
(MLS §5.3): ``∂p_i/∂α_i = [x y] M`` and, for the inward normal n = −N,
``∂n_i/∂α_i = −[x y] K M``.
"""
from __future__ import annotations

import numpy as np

from graspcli.typed import ArrayLike, FloatArray


def contact_wrenches(points: ArrayLike, normals: ArrayLike, reference: ArrayLike, torque_length: float) -> FloatArray:
    """(k, 6) λ-scaled wrenches w_i of unit normal forces [-]."""
    p = np.asarray(points, dtype=float) - np.asarray(reference, dtype=float)
    n = np.asarray(normals, dtype=float)
    return np.hstack((n, np.cross(p, n) / torque_length))


def psi_value(points: ArrayLike, normals: ArrayLike, reference: ArrayLike, torque_length: float) -> float:
    """ψ = ‖Σ_i w_i‖² [-]."""
    s = contact_wrenches(points, normals, reference, torque_length).sum(axis=0)
    return float(s @ s)


def psi_and_gradient(
    points: ArrayLike,
    normals: ArrayLike,
    point_jacobians: ArrayLike,
    normal_jacobians: ArrayLike,
    reference: ArrayLike,
    torque_length: float,
) -> tuple[float, FloatArray]:
    """ψ and ∂ψ/∂α_i (k, 2).

    Parameters
    ----------
    points, normals : (k, 3) float
        Contact positions [m] and inward unit normals.
    point_jacobians, normal_jacobians : (k, 3, 2) float
        ∂p_i/∂α_i [m per unit α] and ∂n_i/∂α_i of the inward normal.
    reference : (3,) float
        Torque reference point c [m].
    torque_length : float
        λ [m].
    """
    p = np.asarray(points, dtype=float) - np.asarray(reference, dtype=float)
    n = np.asarray(normals, dtype=float)
    Jp = np.asarray(point_jacobians, dtype=float)
    Jn = np.asarray(normal_jacobians, dtype=float)
    s = contact_wrenches(points, normals, reference, torque_length).sum(axis=0)
    # ∂(p × n) = ∂p × n + p × ∂n, column by column
    dtorque = np.cross(np.swapaxes(Jp, 1, 2), n[:, None, :]) + np.cross(p[:, None, :], np.swapaxes(Jn, 1, 2))
    dw = np.concatenate((np.swapaxes(Jn, 1, 2), dtorque / torque_length), axis=2)  # (k, 2, 6)
    return float(s @ s), 2.0 * dw @ s
