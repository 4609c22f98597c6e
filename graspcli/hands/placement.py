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
from graspcli.hands.ik import limit_margin, reach, reach_coupled
from graspcli.hands.model import Finger, Hand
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


def place_coupled(hand: Hand, contacts, fingers, object_pose: FloatArray, joints=None, *, seed: int = 0,
                  starts: int = 8, free_axis: ArrayLike | None = None) -> tuple[tuple[Placement, ...], float]:
    """Put several fingers of a hand with coupled (mimic) joints on their contacts at once.

    Contact i is made by ``fingers[i]``; ``joints[i]`` are its given joint
    values or None (inverse kinematics). Given fingers fix the actuated joints
    they hold (a given coupled joint fixes its master through the map when its
    multiplier is non-zero); the fingers without joints are solved together
    by :func:`graspcli.hands.ik.reach_coupled` over the remaining actuated
    joints, so a jaw that mimics another is placed with it. With
    ``free_axis`` z (palm frame) the palm may slide by t along it; the
    placements are then those of the moved palm (targets at p* − t z).

    Returns the placements in contact order and t [m].
    """
    joints = list(joints) if joints is not None else [None] * len(fingers)
    targets = [sphere_target(c, f.radius, object_pose) for c, f in zip(contacts, fingers)]
    fixed: dict[str, float] = {}
    for f, q in zip(fingers, joints):
        if q is None:
            continue
        for name, v in zip(f.joint_names, np.asarray(q, dtype=float)):
            c = hand.coupling(name)
            if c is None:
                fixed.setdefault(name, float(v))
            elif c.multiplier != 0.0:
                fixed.setdefault(c.master, (float(v) - c.offset) / c.multiplier)
    solve = [i for i, q in enumerate(joints) if q is None]
    t = 0.0
    sol = None
    if solve:
        sol = reach_coupled(hand, [fingers[i] for i in solve], [targets[i] for i in solve], free_axis=free_axis,
                            fixed=fixed, seed=seed, starts=starts)
        t = sol.offset
    shift = 0.0 if free_axis is None else t * np.asarray(free_axis, dtype=float)
    out = []
    for i, (c, f, q) in enumerate(zip(contacts, fingers, joints)):
        target = targets[i] - shift
        if q is not None:
            th = np.asarray(q, dtype=float)
            res = float(np.linalg.norm(f.chain.forward(th)[:3, 3] - target))
            out.append(Placement(i, f, frozen(th), frozen(target), res, "given"))
        else:
            th = sol.thetas[f.name]
            res = float(np.linalg.norm(f.chain.forward(th)[:3, 3] - target))
            out.append(Placement(i, f, frozen(np.array(th)), frozen(target), res, "ik", sol.iterations))
    return tuple(out), float(t)
