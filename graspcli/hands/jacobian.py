"""Contact Jacobians and the hand Jacobian J_h (MLS §5.4).

The fundamental grasp constraint ``J_h θ̇ = Gᵀ V_o`` says that each
contact's transmitted velocity components agree between finger and object.
Contact i's row block is

.. math:: J_{h,i} = W_i^T \\,\\mathrm{diag}(R_{po}^T, R_{po}^T)
          \\begin{bmatrix} I & -\\hat p_c \\\\ 0 & I \\end{bmatrix} J^s_i(\\theta_i)

with J^s_i the finger's spatial Jacobian (palm frame), p_c the contact point
in the palm frame and W_i the contact's wrench basis in the object frame
(force columns, and the normal moment for soft contacts): the same W_i the
grasp map is built from, so ``J_h`` uses the same contact frames as ``G`` and
``τ = J_hᵀ x`` for the stacked contact coordinates x. That product is
:func:`graspcli.forces.limits.torque_map`, the one formulation the
joint-torque limits of the force program also use.

With coupled (mimic) joints every finger's joints are θ_f = E_f q + o_f in
the hand's actuated joints q (:meth:`graspcli.hands.model.Hand.coupling_map`),
so ``J_h θ̇ = J_h E q̇``: :func:`fold_couplings` returns J_h E, each coupled
joint's column added to its master's times the multiplier.
"""
from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from graspcli.contact.models import Contact
from graspcli.forces.limits import torque_map
from graspcli.hands.placement import Placement
from graspcli.geometry.se3 import point_velocity_map
from graspcli.typed import FloatArray
from graspcli.wrench.system import WrenchSystem


def contact_jacobian(placement: Placement, contact: Contact, object_pose: FloatArray) -> FloatArray:
    """(6, n): [velocity of the finger's point at the contact; ω] per joint rate, object frame.

    This is the (p, n) tip-twist Jacobian that :mod:`graspcli.forces.limits`
    takes: τ = Jᵀ [f; m] for the contact force f and moment m (object frame).
    """
    R = object_pose[:3, :3]
    p_c = R @ contact.position + object_pose[:3, 3]
    Js = placement.finger.chain.spatial_jacobian(placement.theta)
    Jc = point_velocity_map(p_c) @ Js
    out = np.empty_like(Jc)
    out[:3] = R.T @ Jc[:3]
    out[3:] = R.T @ Jc[3:]
    return out


def hand_jacobian(system: WrenchSystem, jacobians: Mapping[int, FloatArray]) -> FloatArray:
    """J_h (m, n): block-diagonal, contacts in order, each finger's joints in chain order.

    Every contact must have a Jacobian (each contact is made by one finger).
    """
    if sorted(jacobians) != list(range(system.k)):
        raise ValueError("hand_jacobian: expected one Jacobian per contact")
    return np.vstack([torque_map(system, i, jacobians[i]) for i in range(system.k)]).T


def fold_couplings(hand, fingers, jacobian: FloatArray) -> tuple[FloatArray, tuple[str, ...]]:
    """(J E, actuated joint names): a Jacobian over the stacked joints of ``fingers`` folded onto the actuated joints.

    ``jacobian`` (r, Σ n_f) has the fingers' joints as columns, in order;
    the result keeps the actuated joints these fingers move, in the hand's
    actuated order. Without couplings it is ``jacobian`` and the fingers'
    joint names.
    """
    if not hand.couplings:
        return jacobian, tuple(n for f in fingers for n in f.joint_names)
    E = np.vstack([hand.coupling_map(f)[0] for f in fingers])
    moved = np.any(E != 0.0, axis=0)
    return jacobian @ E[:, moved], tuple(n for n, u in zip(hand.actuated_names, moved) if u)
