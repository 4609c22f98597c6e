"""Roll–pitch–yaw angles → rotation matrices (the contract's pose convention)."""
from __future__ import annotations

import math

import numpy as np

from graspcli.typed import ArrayLike, FloatArray


def rpy_matrix(rpy: ArrayLike) -> FloatArray:
    """R (3, 3) of roll, pitch, yaw [rad] about the fixed X, Y, Z axes, in that order.

    .. math::  R = R_z(\\text{yaw})\\,R_y(\\text{pitch})\\,R_x(\\text{roll})
    """
    r, p, y = np.asarray(rpy, dtype=float)
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def planar_rotation(angle: float) -> FloatArray:
    """R (2, 2) of a rotation by ``angle`` [rad] about the plane's normal."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s], [s, c]])


def rpy_from_matrix(R: ArrayLike) -> FloatArray:
    """Roll, pitch, yaw (3,) [rad] of a rotation, inverse of :func:`rpy_matrix`.

    Pitch is in [−π/2, π/2]; at gimbal lock (pitch = ±π/2) roll is taken as 0.
    """
    R = np.asarray(R, dtype=float)
    sp = -float(np.clip(R[2, 0], -1.0, 1.0))
    p = math.asin(sp)
    if abs(sp) > 1.0 - 1e-12:
        return np.array([0.0, p, math.atan2(-R[0, 1], R[1, 1])])
    return np.array([math.atan2(R[2, 1], R[2, 2]), p, math.atan2(R[1, 0], R[0, 0])])
