"""A two-finger hand as a gripper: closing axis, grasp centre, approach axis, and the palm
pose that puts its fingertips on a pair of contacts at a given approach angle.

This is the grasp parameterisation of Dex-Net and ACRONYM for parallel-jaw
grippers: a grasp is a contact pair plus the angle of the approach about the
line between the contacts. In the palm frame, with both fingers at their
pre-grasp opening (:meth:`graspcli.hands.model.Finger.pregrasp`):

The pre-grasp opening of a finger is its ``open`` joint values when the hand
file gives them; otherwise it is found from the limits and kinematics
(:func:`widest_opening`): the joint values within the limits (coupled joints
through their map) that put the two fingertip centres farthest apart, the
lower limits when no other configuration is wider. So a Panda-style jaw,
closed at its lower limit, opens at its upper one, and a revolute finger
opens where its tip swings widest.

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
from graspcli.tol import GRIPPER_DEGENERATE, OPENING_RTOL, OPENING_SEARCH_DRAWS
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
    opens = widest_opening(hand)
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


def _opening_width(hand: Hand, expand, x: FloatArray) -> float:
    th0, th1 = expand(x)
    f0, f1 = hand.fingers
    return float(np.linalg.norm(f1.chain.forward(th1)[:3, 3] - f0.chain.forward(th0)[:3, 3]))


def widest_opening(hand: Hand) -> tuple[FloatArray, FloatArray]:
    """Each finger's pre-grasp joint values: given (``open``), else the widest opening.

    The free variables are the actuated joints the fingers without ``open``
    move (every joint of those fingers for a hand without couplings), within
    :meth:`Hand.actuated_limits`; a given ``open`` fixes the actuated joints
    of its finger. The width w = ‖p₁ − p₀‖ of the fingertip centres is
    evaluated at the lower limits, at every corner of the limit box (up to
    2⁸ of them), on a grid (one or two variables) or at seeded draws, and the
    best point is refined by golden-section search along each variable in
    turn. The lower limits are kept unless a configuration is wider by more
    than OPENING_RTOL of the width, so a parallel jaw that is open at its
    lower limits keeps them exactly.

    Raises
    ------
    ValueError
        For a finger without ``open`` with a joint lacking a lower limit (as
        :meth:`Finger.pregrasp`).
    GripperError
        For a free joint without an upper limit.
    """
    fingers = hand.fingers
    names = hand.actuated_names
    maps = [hand.coupling_map(f) for f in fingers]
    fixed: dict[str, float] = {}
    for f, (E, o) in zip(fingers, maps):
        if f.open_joints is not None:
            for name, v in zip(f.joint_names, f.open_joints):
                c = hand.coupling(name)
                if c is None:
                    fixed.setdefault(name, float(v))
                elif c.multiplier != 0.0:
                    fixed.setdefault(c.master, (float(v) - c.offset) / c.multiplier)
    for f in fingers:
        if f.open_joints is None:
            f.pregrasp()  # raises for a joint without a lower limit
    if all(f.open_joints is not None for f in fingers):
        return tuple(frozen(f.pregrasp()) for f in fingers)  # type: ignore[return-value]
    used = np.zeros(len(names), dtype=bool)
    for f, (E, _) in zip(fingers, maps):
        if f.open_joints is None:
            used |= np.any(E != 0.0, axis=0)
    free = used & np.array([n not in fixed for n in names])
    lim = hand.actuated_limits()
    lo, hi = lim[free, 0], lim[free, 1]
    if not np.all(np.isfinite(hi)):
        bad = [str(n) for n, v in zip(np.array(names)[free], hi) if not np.isfinite(v)]
        raise GripperError(f"joints {bad} have no upper limit, so the widest opening of hand {hand.name!r} is undefined; "
                           "give the fingers' open: [joint values]", "fingers")
    base = np.where(np.isfinite(lim[:, 0]), lim[:, 0], 0.0)
    for n, v in fixed.items():
        base[names.index(n)] = v

    def expand(x: FloatArray) -> tuple[FloatArray, FloatArray]:
        q = base.copy()
        q[free] = x
        out = []
        for f, (E, o) in zip(fingers, maps):
            out.append(np.array(f.open_joints) if f.open_joints is not None else E @ q + o)
        return out[0], out[1]

    def width(x: FloatArray) -> float:
        return _opening_width(hand, expand, x)

    n = int(lo.size)
    if n == 0:
        return tuple(frozen(t) for t in expand(np.zeros(0)))  # type: ignore[return-value]
    start = lo.copy()
    w0 = width(start)
    points = [start]
    if n <= 8:
        corners = np.array(np.meshgrid(*[[a, b] for a, b in zip(lo, hi)], indexing="ij")).reshape(n, -1).T
        points.extend(corners)
    if n <= 2:
        axes = [np.linspace(a, b, 33) for a, b in zip(lo, hi)]
        points.extend(np.array(np.meshgrid(*axes, indexing="ij")).reshape(n, -1).T)
    else:
        rng = np.random.default_rng(0)
        points.extend(rng.uniform(lo, hi, size=(OPENING_SEARCH_DRAWS, n)))
    widths = [width(p) for p in points]
    best = int(np.argmax(widths))
    x, w = np.array(points[best], dtype=float), widths[best]
    for _ in range(3):  # golden-section sweeps, one variable at a time
        for j in range(n):
            x, w = _golden(width, x, w, j, lo[j], hi[j])
    if not w > w0 * (1.0 + OPENING_RTOL):
        x = start
    return tuple(frozen(t) for t in expand(x))  # type: ignore[return-value]


def _golden(width, x: FloatArray, w: float, j: int, a: float, b: float, iterations: int = 40) -> tuple[FloatArray, float]:
    """Maximise ``width`` along variable j on [a, b] by golden-section search; keep x if nothing is wider."""
    if not b > a:
        return x, w
    r = (np.sqrt(5.0) - 1.0) / 2.0

    def at(v: float) -> tuple[FloatArray, float]:
        y = x.copy()
        y[j] = v
        return y, width(y)

    c, d = b - r * (b - a), a + r * (b - a)
    (yc, wc), (yd, wd) = at(c), at(d)
    for _ in range(iterations):
        if wc >= wd:
            b, d, yd, wd = d, c, yc, wc
            c = b - r * (b - a)
            yc, wc = at(c)
        else:
            a, c, yc, wc = c, d, yd, wd
            d = a + r * (b - a)
            yd, wd = at(d)
    y, wy = (yc, wc) if wc >= wd else (yd, wd)
    return (y, wy) if wy > w else (x, w)
