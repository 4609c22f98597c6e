"""Cable-driven parallel robots as wrench systems: cables are frictionless contacts.

A cable i runs from its attachment point ``a_i`` on the platform (platform
frame) to its anchor ``A_i`` on the frame (world frame). With the platform at
position r and rotation R, it pulls with tension t_i ≥ 0 along

.. math::  u_i = \\frac{A_i - (r + R a_i)}{\\lVert A_i - (r + R a_i) \\rVert}

so in the platform frame it is a frictionless contact at a_i with inward
normal Rᵀu_i and normal force t_i. The grasp map of these contacts is the
structure matrix Aᵀ of the cable-robot literature, expressed in the platform
frame (Verhoeven 2004; Pott 2018, *Cable-Driven Parallel Robots*, §3.4):
columns [Rᵀu_i ; a_i × Rᵀu_i] about the platform's reference point.
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from graspcli.contact.models import Contact, ContactModel
from graspcli.tol import RANK_RTOL, ZERO_NORMAL
from graspcli.typed import ArrayLike, FloatArray
from graspcli.wrench.system import WrenchSystem


def cable_vectors(anchors: ArrayLike, attachments: ArrayLike, position: ArrayLike, rotation: ArrayLike) -> FloatArray:
    """(k, d) vectors A_i − (r + R a_i) from each attachment to its anchor, world frame [m]."""
    A = np.atleast_2d(np.asarray(anchors, dtype=float))
    a = np.atleast_2d(np.asarray(attachments, dtype=float))
    R = np.asarray(rotation, dtype=float)
    return A - (np.asarray(position, dtype=float)[None, :] + a @ R.T)


def slack_cables(anchors: ArrayLike, attachments: ArrayLike, position: ArrayLike, rotation: ArrayLike) -> list[int]:
    """Cables of (near-)zero length at this pose: they have no direction to pull along."""
    L = np.linalg.norm(cable_vectors(anchors, attachments, position, rotation), axis=1)
    return [int(i) for i in np.flatnonzero(L <= ZERO_NORMAL)]


def cable_system(
    anchors: ArrayLike,
    attachments: ArrayLike,
    position: ArrayLike,
    rotation: ArrayLike,
    external_wrench: ArrayLike,
    reference_point: ArrayLike,
    torque_length: float = 1.0,
    names: Sequence[str | None] | None = None,
) -> WrenchSystem:
    """The wrench system of a cable robot at one pose, in the platform frame.

    Parameters
    ----------
    anchors : (k, d) float
        Anchor points on the frame, world frame [m].
    attachments : (k, d) float
        Attachment points, platform frame [m].
    position : (d,) float
        Platform origin in the world [m].
    rotation : (d, d) float
        Platform orientation (platform → world) [-].
    external_wrench : (p,) float
        w_ext on the platform about ``reference_point``, platform frame [N, N·m].
    reference_point : (d,) float
        Torque reference point (the platform's COM), platform frame [m].

    Raises
    ------
    ValueError
        A cable of zero length at this pose (see :func:`slack_cables`).
    """
    R = np.asarray(rotation, dtype=float)
    att = np.atleast_2d(np.asarray(attachments, dtype=float))
    vec = cable_vectors(anchors, att, position, R)
    bad = slack_cables(anchors, att, position, R)
    if bad:
        raise ValueError(f"cable {bad[0]}: zero length at this pose (its anchor is its attachment point)")
    body_dirs = vec @ R  # rows Rᵀ v_i
    names = list(names) if names is not None else [None] * len(att)
    contacts = tuple(
        Contact(att[i], body_dirs[i], ContactModel.FRICTIONLESS, name=names[i]) for i in range(len(att))
    )
    return WrenchSystem(contacts, np.asarray(external_wrench, dtype=float), np.asarray(reference_point, dtype=float), torque_length)


def platform_dof(attachments: ArrayLike) -> tuple[int, int]:
    """(translational, rotational) degrees of freedom the cables act on.

    Cables meeting in one point (a point-mass platform) act on translations
    only; cables attached along one line cannot turn the platform about that
    line (spatial: 2 rotations); otherwise every rotation is actuated
    (spatial 3, planar 1). Attachment offsets are ranked with RANK_RTOL
    relative to the platform's size.
    """
    a = np.atleast_2d(np.asarray(attachments, dtype=float))
    d = a.shape[1]
    off = a - a[0]
    scale = float(np.max(np.linalg.norm(off, axis=1), initial=0.0))
    rank = 0 if scale <= ZERO_NORMAL else int(np.linalg.matrix_rank(off / scale, tol=RANK_RTOL))
    if d == 2:
        return 2, (0 if rank == 0 else 1)
    return 3, {0: 0, 1: 2}.get(rank, 3)
