"""A two-finger hand's bodies along the approach, checked against the object with python-fcl.

For a candidate pair that passed the fingertip check
(:mod:`graspcli.sampling.collision`), finger 0 on contact 0 and finger 1 on
contact 1:

1. **Reach.** The jaw joints that put each fingertip sphere's centre at
   ``p_i − r n_i`` are solved by :func:`graspcli.hands.placement.place`
   (damped least squares within the joint limits) with the palm placed by
   :meth:`graspcli.hands.gripper.Gripper.palm_pose`; they do not depend on the
   approach angle. A finger that cannot reach rejects the pair.
2. **Approach.** For the angles φ_k = 2πk/K, k = 0, 1, …, K − 1 in this order,
   the gripper at φ_k is free when no body of the hand meets the object

   * at the grasp pose with the fingers closed on the contacts, and
   * with the fingers open (their pre-grasp opening) at the grasp pose and
     backed off by s_j = D·j/J, j = 1…J, along the approach (the palm moved by
     −s_j·u(φ_k)); the open fingertip spheres are checked there too.

   The first free angle is the grasp's; a pair with none is rejected.

Bodies are boxes, capsules and spheres (:mod:`graspcli.hands.bodies`) tested
against the object's own fcl geometry (its BVH, box, sphere, ellipsoid or
cylinder); touching counts as meeting. Against a mesh, fcl tests bodies
against its triangles, so a body wholly inside the material meets none; a
gripper whose bodies connect its fingertips to its palm (every real
gripper's do) cannot get there without crossing the surface, since its
fingertips touch the object from outside. A body spaced more than its own
length along the approach from its neighbouring pose (D/J larger than the
body) may pass a thin feature between two checked poses: choose J so that
D/J is below the thinnest body's extent along the approach.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from graspcli.contact.models import Contact
from graspcli.hands.bodies import CollisionBody, hand_bodies
from graspcli.hands.gripper import Gripper
from graspcli.hands.placement import Placement, place
from graspcli.hands.se3 import inverse
from graspcli.tol import FINGER_CLEARANCE_RTOL
from graspcli.typed import FloatArray, frozen

FREE, UNREACHED, BLOCKED = "free", "unreached", "blocked"


@dataclass(frozen=True)
class ApproachResult:
    """The verdict on one contact pair.

    Attributes
    ----------
    status : str
        ``free`` (an approach angle is collision-free), ``unreached`` (a
        finger cannot put its tip on its contact within its limits) or
        ``blocked`` (reached, but every angle collides).
    angle_index : int or None
        The first free angle k (φ = 2πk/K), when free.
    placements : tuple of Placement
        The two fingers on their contacts.
    """

    status: str
    angle_index: int | None
    placements: tuple[Placement, ...]


@dataclass(frozen=True)
class Blocked:
    """Why one approach angle was refused: the first body found meeting the object."""

    angle_index: int
    body: str
    fingers: str  # closed | open
    offset: float  # how far backed off along the approach [m]


@dataclass(frozen=True)
class GraspPose:
    """The gripper pose chosen for a pair, with its evidence.

    Attributes
    ----------
    angle_index : int
    angle : float
        φ [rad].
    direction : (3,) float
        u(φ), object frame: the direction in which the palm moves to the grasp.
    closing : (3,) float
        d, object frame: the closing axis's direction at the grasp (finger 0 → finger 1).
    palm_pose : (4, 4) float
        g_op, the palm frame in the object frame [m].
    object_pose : (4, 4) float
        g_po = g_op⁻¹, the object frame in the palm frame [m].
    clearance : float
        The smallest distance between any body (and open fingertip, at its
        full radius) and the object over every checked pose of this angle [m],
        by fcl's distance query.
    clearance_body : str
        The body where it occurs, ``clearance_at`` its pose (``closed`` or ``open``)
        and ``clearance_offset`` its back-off [m].
    placements : tuple of Placement
        The two fingers on their contacts (the joints the check used).
    blocked : tuple of Blocked
        The angles tried before this one, each with the body that blocked it.
    """

    angle_index: int
    angle: float
    direction: FloatArray
    closing: FloatArray
    palm_pose: FloatArray
    object_pose: FloatArray
    clearance: float
    clearance_body: str
    clearance_at: str
    clearance_offset: float
    placements: tuple[Placement, ...] = ()
    blocked: tuple[Blocked, ...] = field(default=())


def fcl_geometry(body: CollisionBody) -> Any:
    """The python-fcl shape of a body, centred on its frame (capsule along z)."""
    import fcl

    if body.shape == "box":
        return fcl.Box(*body.size)
    if body.shape == "capsule":
        return fcl.Capsule(body.size[0], body.size[1])
    return fcl.Sphere(body.size[0])


class ApproachChecker:
    """Reusable fcl objects for one gripper and one object.

    Parameters
    ----------
    gripper : Gripper
    geometry : fcl.CollisionGeometry
        The object in its own frame (``SamplingSurface.collision_geometry``).
    approaches : int
        K, approach angles tried about the contact line.
    distance : float
        D, how far the open gripper is backed off along the approach [m].
    steps : int
        J, backed-off poses between the grasp pose and D.
    """

    def __init__(self, gripper: Gripper, geometry: Any, approaches: int = 8, distance: float = 0.05, steps: int = 5) -> None:
        import fcl

        if approaches < 1 or steps < 1 or not distance >= 0:
            raise ValueError("approach check needs approaches >= 1, steps >= 1 and distance >= 0")
        self.gripper = gripper
        self.angles = 2.0 * np.pi * np.arange(int(approaches)) / int(approaches)
        self.offsets = np.linspace(0.0, float(distance), int(steps) + 1)
        self._fcl = fcl
        self._object = fcl.CollisionObject(geometry, fcl.Transform())
        self._request = fcl.CollisionRequest()
        hand = gripper.hand
        opening = {f.name: q for f, q in zip(hand.fingers, gripper.open_joints)}
        self._bodies = {b.name: fcl.CollisionObject(fcl_geometry(b), fcl.Transform()) for b, _ in hand_bodies(hand, opening)}
        # open fingertips: spheres shrunk as in the fingertip check, so that tangency passes
        tips = []
        self._shrink: dict[str, float] = {}  # how much smaller than the real body its fcl shape is [m]
        for f, p in zip(hand.fingers, gripper.open_tips):
            if f.radius > 0:
                obj = fcl.CollisionObject(fcl.Sphere(f.radius * (1.0 - FINGER_CLEARANCE_RTOL)), fcl.Transform())
                tips.append((f"{f.name}.fingertip", obj, _translation(p)))
                self._shrink[f"{f.name}.fingertip"] = f.radius * FINGER_CLEARANCE_RTOL
        self._open = self._posed(opening) + tips

    def _posed(self, thetas: dict) -> list[tuple[str, Any, FloatArray]]:
        """(name, fcl object, palm-frame pose) of every body at joint values ``thetas``."""
        return [(b.name, self._bodies[b.name], g) for b, g in hand_bodies(self.gripper.hand, thetas)]

    def _collides(self, obj: Any, g: FloatArray) -> bool:
        fcl = self._fcl
        obj.setTransform(fcl.Transform(g[:3, :3], g[:3, 3]))
        return fcl.collide(obj, self._object, self._request, fcl.CollisionResult()) > 0

    def _schedule(self, palm: FloatArray, u: FloatArray, closed: list):
        """(fingers, offset, palm pose, posed bodies) of every pose one angle is checked at, in order."""
        yield "closed", 0.0, palm, closed
        for s in self.offsets:
            g = palm.copy()
            g[:3, 3] -= s * u
            yield "open", float(s), g, self._open

    def _first_hit(self, palm: FloatArray, u: FloatArray, closed: list) -> tuple[str, str, float] | None:
        """(body, fingers, offset) of the first body found meeting the object at one angle, else None."""
        for fingers, off, g, posed in self._schedule(palm, u, closed):
            for name, obj, gb in posed:
                if self._collides(obj, g @ gb):
                    return name, fingers, off
        return None

    def targets(self, contacts: Sequence[Contact]) -> tuple[FloatArray, FloatArray]:
        """The fingertip sphere centres s₁, s₂ (object frame) the pair needs [m]."""
        f0, f1 = self.gripper.fingers
        return (contacts[0].position - f0.radius * contacts[0].normal,
                contacts[1].position - f1.radius * contacts[1].normal)

    def palms(self, contacts: Sequence[Contact]) -> tuple[FloatArray, FloatArray]:
        """g_op (K, 4, 4) and u (K, 3) of every approach angle of a pair (object frame)."""
        return self.gripper.palm_poses(*self.targets(contacts), self.angles)

    def reach(self, contacts: Sequence[Contact], palm: FloatArray | None = None) -> tuple[Placement, ...]:
        """Both fingers on their contacts, the palm at ``palm`` (default: the first angle's pose).

        IK is seeded by the contact index, as for explicit contacts. A finger
        with one joint has a unique solution and takes one start (the
        mid-range); others take the usual seeded starts, so that the
        solution with the largest joint-limit margin is kept.
        """
        g_po = inverse(self.palms(contacts)[0][0] if palm is None else palm)
        return tuple(place(i, contacts[i], f, g_po, None, seed=i, starts=1 if f.chain.n == 1 else 8)
                     for i, f in enumerate(self.gripper.fingers))

    def check(self, contacts: Sequence[Contact]) -> ApproachResult:
        """Reach, then the first collision-free approach angle of a contact pair."""
        palms, us = self.palms(contacts)
        placements = self.reach(contacts, palms[0])
        if not all(pl.reached for pl in placements):
            return ApproachResult(UNREACHED, None, placements)
        closed = self._posed({pl.finger.name: pl.theta for pl in placements})
        for k in range(len(self.angles)):
            if self._first_hit(palms[k], us[k], closed) is None:
                return ApproachResult(FREE, k, placements)
        return ApproachResult(BLOCKED, None, placements)

    def colliding(self, contacts: Sequence[Contact], k: int) -> list[tuple[str, str, float]]:
        """Every (body, fingers, offset) that meets the object at angle k (for diagnosis and tests)."""
        palms, us = self.palms(contacts)
        closed = self._posed({pl.finger.name: pl.theta for pl in self.reach(contacts, palms[0])})
        return [(name, fingers, off) for fingers, off, g, posed in self._schedule(palms[k], us[k], closed)
                for name, obj, gb in posed if self._collides(obj, g @ gb)]

    def pose(self, contacts: Sequence[Contact], k: int) -> GraspPose:
        """The gripper pose of angle k for a pair, with its clearance and the angles refused before it."""
        palms, us = self.palms(contacts)
        placements = self.reach(contacts, palms[0])
        closed = self._posed({pl.finger.name: pl.theta for pl in placements})
        blocked = []
        for j in range(k):
            hit = self._first_hit(palms[j], us[j], closed)
            if hit is not None:
                blocked.append(Blocked(j, *hit))
        fcl = self._fcl
        best = (np.inf, "", "", 0.0)
        for fingers, off, g, posed in self._schedule(palms[k], us[k], closed):
            for name, obj, gb in posed:
                h = g @ gb
                obj.setTransform(fcl.Transform(h[:3, :3], h[:3, 3]))
                dist = float(fcl.distance(obj, self._object, fcl.DistanceRequest(), fcl.DistanceResult()))
                dist -= self._shrink.get(name, 0.0)
                if dist < best[0]:
                    best = (dist, name, fingers, off)
        palm = palms[k]
        return GraspPose(
            angle_index=k, angle=float(self.angles[k]), direction=frozen(us[k]), closing=frozen(palm[:3, :3] @ self.gripper.closing),
            palm_pose=frozen(palm), object_pose=frozen(inverse(palm)), placements=placements,
            clearance=best[0], clearance_body=best[1], clearance_at=best[2], clearance_offset=best[3],
            blocked=tuple(blocked),
        )


def _translation(p: FloatArray) -> FloatArray:
    g = np.eye(4)
    g[:3, 3] = p
    return g
