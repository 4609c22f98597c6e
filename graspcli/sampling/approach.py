"""A two-finger hand's bodies along the approach, checked against the object with python-fcl.

For a candidate pair that passed the fingertip check
(:mod:`graspcli.sampling.collision`), finger 0 on contact 0 and finger 1 on
contact 1:

1. **Reach.** The jaw joints that put each fingertip sphere's centre at
   ``p_i − r n_i`` are solved by :func:`graspcli.hands.placement.place`
   (damped least squares within the joint limits) with the palm placed by
   :meth:`graspcli.hands.gripper.Gripper.palm_pose`; they do not depend on the
   approach angle. When that misses (a revolute finger's pad moves along the
   approach as it closes), or when the hand has coupled (mimic) joints, both
   fingers are solved together over the hand's actuated joints with the palm
   free to slide by t along its approach axis
   (:func:`graspcli.hands.placement.place_coupled`); every pose of the pair
   is then moved by t·u(φ). A pair no solution reaches is rejected.
2. **Approach.** For the angles φ_k = 2πk/K, k = 0, 1, …, K − 1 in this order,
   the gripper at φ_k is free when no body of the hand meets the object

   * at the grasp pose with the fingers closed on the contacts (except the
     ``pad`` bodies, which carry the fingertips and touch the object there
     by design), and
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
from graspcli.hands.placement import Placement, place, place_coupled
from graspcli.geometry.se3 import inverse
from graspcli.tol import CLEARANCE_TIE_TOL, FINGER_CLEARANCE_RTOL, PALM_OFFSET_TOL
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
    palm_offset : float
        t, how far the palm was moved along the approach from the grasp
        centre's nominal place so that the fingertips reach [m] (0 unless
        the fingers needed it).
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
    palm_offset: float = 0.0


def fcl_geometry(body: CollisionBody) -> Any:
    """The python-fcl shape of a body, centred on its frame (capsule and cylinder along z).

    A mesh body becomes a BVH of its triangles (like a mesh object, tested
    surface against surface).
    """
    import fcl

    if body.shape == "box":
        return fcl.Box(*body.size)
    if body.shape == "capsule":
        return fcl.Capsule(body.size[0], body.size[1])
    if body.shape == "cylinder":
        return fcl.Cylinder(body.size[0], body.size[1])
    if body.shape == "mesh":
        m = fcl.BVHModel()
        m.beginModel(len(body.vertices), len(body.faces))
        m.addSubModel(np.asarray(body.vertices, dtype=float), np.asarray(body.faces, dtype=np.int32))
        m.endModel()
        return m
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
    palm_free : bool
        Let the palm slide along the approach axis when the fingers cannot
        reach with it at the nominal place (default); False pins it there.
    """

    def __init__(self, gripper: Gripper, geometry: Any, approaches: int = 8, distance: float = 0.05, steps: int = 5,
                 palm_free: bool = True) -> None:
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
        self._pads = {b.name for b, _ in hand_bodies(hand, opening) if b.pad}
        self.palm_free = bool(palm_free)
        self._last: tuple | None = None  # (key, solution) of the last pair solved

    def _posed(self, thetas: dict) -> list[tuple[str, Any, FloatArray]]:
        """(name, fcl object, palm-frame pose) of every body at joint values ``thetas``."""
        return [(b.name, self._bodies[b.name], g) for b, g in hand_bodies(self.gripper.hand, thetas)]

    def _collides(self, obj: Any, g: FloatArray) -> bool:
        fcl = self._fcl
        obj.setTransform(fcl.Transform(g[:3, :3], g[:3, 3]))
        return fcl.collide(obj, self._object, self._request, fcl.CollisionResult()) > 0

    def _schedule(self, palm: FloatArray, u: FloatArray, closed: list):
        """(fingers, offset, palm pose, posed bodies) of every pose one angle is checked at, in order."""
        yield "closed", 0.0, palm, [b for b in closed if b[0] not in self._pads]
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
        """g_op (K, 4, 4) and u (K, 3) of every approach angle of a pair (object frame).

        The palm poses are moved along u by the pair's palm offset t
        (:meth:`solve`; 0 for a gripper that reaches with the palm at its
        nominal place).
        """
        return self.solve(contacts)[:2]

    def _nominal(self, contacts: Sequence[Contact]) -> tuple[FloatArray, FloatArray]:
        return self.gripper.palm_poses(*self.targets(contacts), self.angles)

    def solve(self, contacts: Sequence[Contact]) -> tuple[FloatArray, FloatArray, tuple[Placement, ...], float]:
        """(g_op (K, 4, 4), u (K, 3), the two placements, palm offset t [m]) of a pair.

        First the fingers one by one with the palm at its nominal place (a
        hand without couplings; IK seeded by the contact index, as for
        explicit contacts, one start for a one-joint finger, whose solution
        is unique); if a finger misses, or the hand has coupled joints, both
        fingers together over the actuated joints with the palm free along
        its approach axis (:func:`place_coupled`; pinned when ``palm_free``
        is False). The last pair's answer is kept, so the check and the
        chosen pose's record use the same joints.
        """
        key = tuple(np.concatenate([np.r_[c.position, c.normal] for c in contacts]).tolist())
        if self._last is not None and self._last[0] == key:
            return self._last[1]
        palms, us = self._nominal(contacts)
        g_po = inverse(palms[0])
        hand = self.gripper.hand
        placements: tuple[Placement, ...] = ()
        t = 0.0
        if not hand.couplings:
            placements = tuple(place(i, contacts[i], f, g_po, None, seed=i, starts=1 if f.chain.n == 1 else 8)
                               for i, f in enumerate(self.gripper.fingers))
        if not placements or (not all(pl.reached for pl in placements) and self.palm_free):
            axis = self.gripper.approach if self.palm_free else None
            joint, t = place_coupled(hand, contacts[:2], self.gripper.fingers, g_po, None, seed=0,
                                     starts=1 if hand.dof == 1 else 8, free_axis=axis)
            if placements and not all(pl.reached for pl in joint):
                t = 0.0  # neither reaches: report the fingers one by one, as without the palm search
            else:
                placements = joint
        if abs(t) <= PALM_OFFSET_TOL:
            t = 0.0  # rounding of a solve that did not need the palm to move
        if t != 0.0:
            palms = palms.copy()
            palms[:, :3, 3] += t * us
        out = (palms, us, placements, float(t))
        self._last = (key, out)
        return out

    def reach(self, contacts: Sequence[Contact], palm: FloatArray | None = None) -> tuple[Placement, ...]:
        """Both fingers on their contacts: :meth:`solve`'s, or with the palm fixed at ``palm``.

        IK is seeded by the contact index, as for explicit contacts. A finger
        with one joint has a unique solution and takes one start (the
        mid-range); others take the usual seeded starts, so that the
        solution with the largest joint-limit margin is kept.
        """
        if palm is None:
            return self.solve(contacts)[2]
        g_po = inverse(palm)
        hand = self.gripper.hand
        if hand.couplings:
            return place_coupled(hand, contacts[:2], self.gripper.fingers, g_po, None, seed=0,
                                 starts=1 if hand.dof == 1 else 8)[0]
        return tuple(place(i, contacts[i], f, g_po, None, seed=i, starts=1 if f.chain.n == 1 else 8)
                     for i, f in enumerate(self.gripper.fingers))

    def check(self, contacts: Sequence[Contact]) -> ApproachResult:
        """Reach, then the first collision-free approach angle of a contact pair."""
        palms, us, placements, _ = self.solve(contacts)
        if not all(pl.reached for pl in placements):
            return ApproachResult(UNREACHED, None, placements)
        closed = self._posed({pl.finger.name: pl.theta for pl in placements})
        for k in range(len(self.angles)):
            if self._first_hit(palms[k], us[k], closed) is None:
                return ApproachResult(FREE, k, placements)
        return ApproachResult(BLOCKED, None, placements)

    def colliding(self, contacts: Sequence[Contact], k: int) -> list[tuple[str, str, float]]:
        """Every (body, fingers, offset) that meets the object at angle k (for diagnosis and tests)."""
        palms, us, placements, _ = self.solve(contacts)
        closed = self._posed({pl.finger.name: pl.theta for pl in placements})
        return [(name, fingers, off) for fingers, off, g, posed in self._schedule(palms[k], us[k], closed)
                for name, obj, gb in posed if self._collides(obj, g @ gb)]

    def pose(self, contacts: Sequence[Contact], k: int) -> GraspPose:
        """The gripper pose of angle k for a pair, with its clearance and the angles refused before it."""
        palms, us, placements, t = self.solve(contacts)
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
                if dist < best[0] - CLEARANCE_TIE_TOL:  # a tie keeps the first, not the one rounding favours
                    best = (dist, name, fingers, off)
        palm = palms[k]
        return GraspPose(
            angle_index=k, angle=float(self.angles[k]), direction=frozen(us[k]), closing=frozen(palm[:3, :3] @ self.gripper.closing),
            palm_pose=frozen(palm), object_pose=frozen(inverse(palm)), placements=placements,
            clearance=best[0], clearance_body=best[1], clearance_at=best[2], clearance_offset=best[3],
            blocked=tuple(blocked), palm_offset=t,
        )


def _translation(p: FloatArray) -> FloatArray:
    g = np.eye(4)
    g[:3, 3] = p
    return g
