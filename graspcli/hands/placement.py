"""Fingertips on contacts: where each finger's sphere must be, and the joints that put it there.

A contact at p with inward normal n (object frame) is touched by a fingertip
sphere of radius r whose centre sits at ``p − r n``: outside the object,
along the normal. With the object's pose g_po in the palm frame that target
is ``g_po (p − r n)``; given joint values are checked against it, and a
finger without them gets them from :func:`graspcli.hands.ik.reach`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspcli.contact.models import Contact
from graspcli.hands.ik import limit_margin, reach
from graspcli.hands.model import Finger
from graspcli.tol import PLACEMENT_TOL
from graspcli.typed import ArrayLike, FloatArray, frozen


@dataclass(frozen=True)
class Placement:
    """One finger on one contact.

    Attributes
    ----------
    contact : int
        Index of the contact in the grasp.
    finger : Finger
    theta : (n,) float
        Joint values [rad or m].
    target : (3,) float
        Where the fingertip sphere's centre must be, palm frame [m].
    residual : float
        ‖tip centre − target‖ [m].
    source : str
        ``given`` (joints from the spec) or ``ik``.
    iterations : int
        Inverse-kinematics steps (0 when given).
    """

    contact: int
    finger: Finger
    theta: FloatArray
    target: FloatArray
    residual: float
    source: str
    iterations: int = 0

    @property
    def reached(self) -> bool:
        """The fingertip touches its contact (within PLACEMENT_TOL)."""
        return self.residual <= PLACEMENT_TOL

    @property
    def position_margin(self) -> FloatArray:
        """(n,) distance of each joint to its nearer position limit [rad or m]; < 0 outside."""
        return limit_margin(self.finger.chain, self.theta)

    @property
    def within_limits(self) -> bool:
        return bool(np.all(self.position_margin >= 0.0))


def sphere_target(contact: Contact, radius: float, object_pose: FloatArray) -> FloatArray:
    """Palm-frame centre (3,) [m] of a fingertip sphere of ``radius`` touching ``contact``."""
    c = contact.position - radius * contact.normal
    return object_pose[:3, :3] @ c + object_pose[:3, 3]


def place(index: int, contact: Contact, finger: Finger, object_pose: FloatArray,
          joints: ArrayLike | None = None, *, seed: int = 0, starts: int = 8) -> Placement:
    """Put ``finger``'s tip on ``contact``: check given ``joints``, or solve for them.

    ``starts`` is the number of inverse-kinematics starts (see :func:`reach`).
    """
    target = sphere_target(contact, finger.radius, object_pose)
    if joints is not None:
        th = np.asarray(joints, dtype=float)
        res = float(np.linalg.norm(finger.chain.forward(th)[:3, 3] - target))
        return Placement(index, finger, frozen(th), frozen(target), res, "given")
    sol = reach(finger.chain, target, seed=seed, starts=starts)
    return Placement(index, finger, sol.theta, frozen(target), sol.residual, "ik", sol.iterations)
