"""Rigid-body maths, the one home: skew matrices, roll–pitch–yaw, poses, twists,
exponentials, adjoints.

Twists are ``ξ = [v; ω]`` (linear part first, matching the wrench order
``[f; τ]`` of the contract) and poses are 4×4 homogeneous matrices
``g = [[R, p], [0, 1]]``. Formulas are those of MLS ch. 2.
"""
from __future__ import annotations

import math

import numpy as np

from graspcli.tol import RPY_GIMBAL_LOCK
from graspcli.typed import ArrayLike, FloatArray


def skew(v: ArrayLike) -> FloatArray:
    """The (3, 3) matrix v̂ with v̂ u = v × u, of a 3-vector ``v``."""
    x, y, z = np.asarray(v, dtype=float)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def rpy_matrix(rpy: ArrayLike) -> FloatArray:
    """R (3, 3) of roll, pitch, yaw [rad] about the fixed X, Y, Z axes, in that order
    (the contract's pose convention).

    .. math::  R = R_z(\\text{yaw})\\,R_y(\\text{pitch})\\,R_x(\\text{roll})
    """
    r, p, y = np.asarray(rpy, dtype=float)
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def rpy_from_matrix(R: ArrayLike) -> FloatArray:
    """Roll, pitch, yaw (3,) [rad] of a rotation (3, 3), inverse of :func:`rpy_matrix`.

    Pitch is in [−π/2, π/2]; at gimbal lock (pitch = ±π/2) roll is taken as 0.
    """
    R = np.asarray(R, dtype=float)
    sp = -float(np.clip(R[2, 0], -1.0, 1.0))
    p = math.asin(sp)
    if abs(sp) > 1.0 - RPY_GIMBAL_LOCK:
        return np.array([0.0, p, math.atan2(-R[0, 1], R[1, 1])])
    return np.array([math.atan2(R[2, 1], R[2, 2]), p, math.atan2(R[1, 0], R[0, 0])])


def planar_rotation(angle: float) -> FloatArray:
    """R (2, 2) of a rotation by ``angle`` [rad] about the plane's normal."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s], [s, c]])


def pose(rotation: ArrayLike | None = None, position: ArrayLike | None = None) -> FloatArray:
    """Homogeneous matrix (4, 4) of a rotation (3, 3) and a position (3,) [m]."""
    g = np.eye(4)
    if rotation is not None:
        g[:3, :3] = np.asarray(rotation, dtype=float)
    if position is not None:
        g[:3, 3] = np.asarray(position, dtype=float)
    return g


def inverse(g: FloatArray) -> FloatArray:
    """g⁻¹ = [[Rᵀ, −Rᵀp], [0, 1]]."""
    R, p = g[:3, :3], g[:3, 3]
    return pose(R.T, -R.T @ p)


def adjoint(g: FloatArray) -> FloatArray:
    """Ad_g (6, 6) acting on twists [v; ω]: [[R, p̂R], [0, R]] (MLS eq. 2.58)."""
    R, p = g[:3, :3], g[:3, 3]
    out = np.zeros((6, 6))
    out[:3, :3] = R
    out[:3, 3:] = skew(p) @ R
    out[3:, 3:] = R
    return out


def rotation_exp(omega: FloatArray, theta: float) -> FloatArray:
    """Rodrigues' formula e^{ω̂θ} for a unit axis ω (MLS eq. 2.14)."""
    w = skew(omega)
    return np.eye(3) + math.sin(theta) * w + (1.0 - math.cos(theta)) * (w @ w)


def twist_exp(xi: FloatArray, theta: float) -> FloatArray:
    """e^{ξ̂θ} (4, 4) of a unit twist: ‖ω‖ = 1 (revolute) or ω = 0, ‖v‖ = 1 (prismatic).

    .. math:: e^{\\hat\\xi\\theta} = \\begin{bmatrix} e^{\\hat\\omega\\theta} &
              (I - e^{\\hat\\omega\\theta})(\\omega\\times v) + \\omega\\omega^T v\\theta \\\\
              0 & 1\\end{bmatrix}   \\qquad (\\text{MLS eq. 2.36})
    """
    v, w = xi[:3], xi[3:]
    if not np.any(w):
        return pose(None, v * theta)
    R = rotation_exp(w, theta)
    wxv = np.array([w[1] * v[2] - w[2] * v[1], w[2] * v[0] - w[0] * v[2], w[0] * v[1] - w[1] * v[0]])  # ω × v (np.cross is slow on 3-vectors)
    p = (np.eye(3) - R) @ wxv + w * float(w @ v) * theta
    return pose(R, p)


def revolute_twist(axis: ArrayLike, point: ArrayLike) -> FloatArray:
    """ξ = [−ω × q; ω] of a revolute joint with unit axis ω through q [m]."""
    w = np.asarray(axis, dtype=float)
    return np.concatenate((-np.cross(w, np.asarray(point, dtype=float)), w))


def prismatic_twist(axis: ArrayLike) -> FloatArray:
    """ξ = [v; 0] of a prismatic joint sliding along the unit axis v."""
    return np.concatenate((np.asarray(axis, dtype=float), np.zeros(3)))


def twist_vee(xi_hat: FloatArray) -> FloatArray:
    """[v; ω] of a 4×4 twist matrix ξ̂ = [[ω̂, v], [0, 0]]."""
    return np.array([xi_hat[0, 3], xi_hat[1, 3], xi_hat[2, 3], xi_hat[2, 1], xi_hat[0, 2], xi_hat[1, 0]])


def point_velocity_map(point: ArrayLike) -> FloatArray:
    """(6, 6) map from a spatial twist [v; ω] to [velocity of ``point``; ω]: [[I, −p̂], [0, I]].

    A spatial twist's v is the velocity of the body point at the origin, so the
    point p moves with v + ω × p = v − p̂ω.
    """
    out = np.eye(6)
    out[:3, 3:] = -skew(point)
    return out
