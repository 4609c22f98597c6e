"""Structure matrices of a cable robot at many poses, stacked: (N, p, k).

Column i at pose j is the wrench per newton of cable i on the platform, in the
platform frame about the reference point (the COM):

.. math::  A^T_{:,i} = \\begin{bmatrix} R^T u_i \\\\ a_i \\times R^T u_i \\end{bmatrix},
           \\qquad u_i = \\frac{A_i - (r + R a_i)}{\\lVert A_i - (r + R a_i) \\rVert}

(planar: the torque row is the z-component of the cross product), the same
columns as the grasp map of :func:`graspcli.wrench.cables.cable_system`, here
for a whole scan in one numpy expression (Pott 2018, §3.4).
"""
from __future__ import annotations

import numpy as np

from graspcli.tol import ZERO_NORMAL
from graspcli.typed import ArrayLike, BoolArray, FloatArray


def cable_vectors_at(anchors: ArrayLike, attachments: ArrayLike, positions: ArrayLike, rotations: ArrayLike) -> FloatArray:
    """(N, k, d) vectors from each attachment to its anchor at each pose, world frame [m].

    Parameters
    ----------
    anchors : (k, d) float — world frame [m]
    attachments : (k, d) float — platform frame [m]
    positions : (N, d) float — platform origins [m]
    rotations : (N, d, d) float — platform → world [-]
    """
    A = np.asarray(anchors, dtype=float)
    a = np.asarray(attachments, dtype=float)
    r = np.asarray(positions, dtype=float)
    R = np.asarray(rotations, dtype=float)
    return A[None, :, :] - (r[:, None, :] + np.einsum("nij,kj->nki", R, a))


def structure_matrices(
    anchors: ArrayLike,
    attachments: ArrayLike,
    positions: ArrayLike,
    rotations: ArrayLike,
    reference_point: ArrayLike,
) -> tuple[FloatArray, BoolArray]:
    """Stacked structure matrices and which poses have a cable of zero length.

    Returns
    -------
    A : (N, p, k) float
        Per-newton cable wrenches [N/N; N·m/N], platform frame, about
        ``reference_point`` (p = 6 spatial, 3 planar). Columns of a zero-length
        cable are 0 (no direction to pull along).
    slack : (N,) bool
        Some cable has zero length at that pose (its structure matrix is not
        defined; callers treat the pose as degenerate).
    """
    a = np.asarray(attachments, dtype=float)
    R = np.asarray(rotations, dtype=float)
    vec = cable_vectors_at(anchors, a, positions, R)
    length = np.linalg.norm(vec, axis=2)
    zero = length <= ZERO_NORMAL
    u = vec / np.where(zero, 1.0, length)[:, :, None]
    body = np.einsum("nki,nij->nkj", u, R)  # rows Rᵀu_i
    body[zero] = 0.0
    arm = a - np.asarray(reference_point, dtype=float)[None, :]
    if a.shape[1] == 2:
        torque = arm[None, :, 0] * body[:, :, 1] - arm[None, :, 1] * body[:, :, 0]
        cols = np.concatenate((body, torque[:, :, None]), axis=2)
    else:
        cols = np.concatenate((body, np.cross(arm[None, :, :], body)), axis=2)
    return np.ascontiguousarray(np.swapaxes(cols, 1, 2)), np.any(zero, axis=1)
