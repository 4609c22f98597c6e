"""A two-finger hand as a gripper: closing axis, grasp centre, approach axis, and the palm
pose that puts its fingertips on a pair of contacts at a given approach angle.

This is the grasp parameterisation of Dex-Net and ACRONYM for parallel-jaw
grippers: a grasp is a contact pair plus the angle of the approach about the
line between the contacts. In the palm frame, with both fingers at their
pre-grasp opening (:meth:`graspcli.hands.model.Finger.pregrasp`):

* the **closing axis** a is the unit vector from finger 0's fingertip centre
  to finger 1's;
* the **grasp centre** m is the midpoint of the two fingertip centres;
* the **approach axis** z is the direction in which the hand moves towards an
  object: the hand's ``approach`` if given, else the palm origin → m
  direction, either made orthogonal to a.

For a pair whose fingertip spheres must be centred at s₁, s₂ (object frame)
and approach angle φ, the palm is placed with a along d = (s₂ − s₁)/‖s₂ − s₁‖,
z along u(φ) = cos φ t₁ + sin φ t₂ ((t₁, t₂) the contract's tangent frame of d,
:func:`graspcli.contact.frames.contact_frame`) and m on the midpoint of s₁, s₂.
The fingertips' targets in the palm frame are then m ∓ ½‖s₂ − s₁‖ a whatever
φ is, so the jaw joints that reach them are solved once per pair.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspcli.contact.frames import contact_frame
from graspcli.hands.model import Finger, Hand
from graspcli.tol import GRIPPER_DEGENERATE
from graspcli.typed import ArrayLike, FloatArray, frozen


class GripperError(ValueError):
    """A two-finger hand without a gripper geometry; ``field`` names the hand-file key at fault."""

    def __init__(self, message: str, field: str) -> None:
        super().__init__(message)
        self.field = field


@dataclass(frozen=True)
class Gripper:
    """A two-finger hand's grasp geometry (palm frame, fingers open).

    Attributes
    ----------
    hand : Hand
    open_joints : tuple of (n_i,) float
        Each finger's pre-grasp joint values [rad or m].
    open_tips : (2, 3) float
        The fingertip sphere centres when open [m].
    closing : (3,) float
        Unit closing axis a (finger 0 → finger 1).
    approach : (3,) float
        Unit approach axis z, orthogonal to a.
    centre : (3,) float
        Grasp centre m [m].
    """

    hand: Hand
    open_joints: tuple[FloatArray, FloatArray]
    open_tips: FloatArray
    closing: FloatArray
    approach: FloatArray
    centre: FloatArray

    @property
    def fingers(self) -> tuple[Finger, Finger]:
        return self.hand.fingers  # type: ignore[return-value]

    @property
    def opening(self) -> float:
        """Distance between the open fingertip centres [m]."""
        return float(np.linalg.norm(self.open_tips[1] - self.open_tips[0]))

    def palm_poses(self, s1: ArrayLike, s2: ArrayLike, angles: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Palm poses for sphere centres s₁, s₂ [m] (object frame) at approach angles φ (K,) [rad].

        Returns g_op (K, 4, 4), the palm frame in the object frame, and the
        approach directions u(φ) (K, 3) (object frame).
        """
        s1, s2 = np.asarray(s1, dtype=float), np.asarray(s2, dtype=float)
        d = s2 - s1
        d = d / np.linalg.norm(d)
        u = approach_directions(d, angles)
        target = np.stack((np.broadcast_to(d, u.shape), u, np.cross(d, u)), axis=2)  # (K, 3, 3) columns d, u, d × u
        palm = np.column_stack((self.closing, self.approach, np.cross(self.closing, self.approach)))
        g = np.tile(np.eye(4), (len(u), 1, 1))
        g[:, :3, :3] = target @ palm.T
        g[:, :3, 3] = 0.5 * (s1 + s2) - g[:, :3, :3] @ self.centre
        return g, u

    def palm_pose(self, s1: ArrayLike, s2: ArrayLike, angle: float) -> FloatArray:
        """g_op (4, 4): the palm frame in the object frame for sphere centres s₁, s₂ [m] and angle φ [rad]."""
        return self.palm_poses(s1, s2, [angle])[0][0]


def approach_directions(line: ArrayLike, angles: ArrayLike) -> FloatArray:
    """u(φ) = cos φ t₁ + sin φ t₂ (K, 3): unit, orthogonal to the unit ``line`` d.

    (t₁, t₂) are the tangents of the contract's contact frame with normal d,
    so φ = 0 is reproducible across tools.
    """
    F = contact_frame(line)
    a = np.asarray(angles, dtype=float).reshape(-1, 1)
    return np.cos(a) * F[:, 0] + np.sin(a) * F[:, 1]


def gripper(hand: Hand) -> Gripper:
    """The grasp geometry of a two-finger hand.

    Raises
    ------
    GripperError
        For a hand with other than two fingers, open fingertips that
        coincide, or an approach along the closing axis.
    ValueError
        For a finger without a defined opening (:meth:`Finger.pregrasp`).
    """
    if len(hand.fingers) != 2:
        names = ", ".join(hand.finger_names)
        raise GripperError(f"a gripper has two fingers; hand {hand.name!r} has {len(hand.fingers)} ({names})", "fingers")
    opens = tuple(frozen(f.pregrasp()) for f in hand.fingers)
    tips = np.array([f.chain.forward(q)[:3, 3] for f, q in zip(hand.fingers, opens)])
    gap = tips[1] - tips[0]
    width = float(np.linalg.norm(gap))
    if width <= GRIPPER_DEGENERATE:
        raise GripperError(f"the open fingertips of hand {hand.name!r} coincide at {tips[0].tolist()}: no closing axis "
                           "(set the fingers' open joint values)", "fingers")
    a = gap / width
    m = 0.5 * (tips[0] + tips[1])
    given = hand.approach is not None
    z = np.asarray(hand.approach, dtype=float) if given else m
    z = z - float(z @ a) * a
    nz = float(np.linalg.norm(z))
    if nz <= GRIPPER_DEGENERATE:
        what = "the hand's approach is parallel to" if given else "the palm origin lies on"
        raise GripperError(f"{what} the closing axis {a.tolist()} of hand {hand.name!r}: no approach axis"
                           + ("" if given else " (set palm.approach)"), "palm.approach")
    return Gripper(hand, opens, frozen(tips), frozen(a), frozen(z / nz), frozen(m))
