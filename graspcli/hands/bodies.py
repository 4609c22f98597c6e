"""Collision bodies of a hand: boxes, capsules, spheres, cylinders and meshes fixed to the palm or to a finger link.

A body is given by its pose in the palm frame at zero joint values and the
link it is fixed to: the palm (link 0) or the link after joint j of one
finger. At joint values θ it has moved with that link, by the product of
exponentials of the finger's first j joints (MLS eq. 3.3 without the tool
frame):

.. math:: g_b(θ) = e^{\\hat\\xi_1θ_1} \\cdots e^{\\hat\\xi_jθ_j}\\, g_b(0)

so a body on the distal link of a finger moves rigidly with its fingertip,
and a body on a proximal link ignores the joints beyond it.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from graspcli.tol import ROTATION_ATOL
from graspcli.typed import ArrayLike, FloatArray, frozen

#: Shapes a body may have, with the meaning of ``size``.
SHAPES = {
    "box": "full extents [x, y, z] along the body's axes [m]",
    "capsule": "[radius, length] of a capsule along the body's z axis; length between its end-cap centres [m]",
    "sphere": "[radius] [m]",
    "cylinder": "[radius, length] of a cylinder along the body's z axis [m]",
    "mesh": "extents [x, y, z] of the triangle mesh's bounding box in the body's frame [m]",
}
_SIZES = {"box": 3, "capsule": 2, "sphere": 1, "cylinder": 2, "mesh": 3}


@dataclass(frozen=True)
class CollisionBody:
    """One convex piece of a hand's collision geometry.

    Attributes
    ----------
    name : str
        For messages and reports (e.g. ``palm.bodies[0]``).
    shape : str
        ``box``, ``capsule``, ``sphere``, ``cylinder`` or ``mesh`` (the
        last two from URDF ``<collision>`` elements).
    size : tuple of float
        See :data:`SHAPES` [m].
    pose : (4, 4) float
        The body's frame in the palm frame at zero joint values (its centre
        and axes).
    link : int
        Joints of its finger it moves with (0: fixed to the palm).
    pad : bool
        The body carries the fingertip (it moves with the fingertip link):
        it touches the object at the contact by design, so the approach
        check skips it at the closed grasp pose and checks it open.
    vertices : (k, 3) float or None
        A mesh body's vertices in its frame [m] (scale applied).
    faces : (f, 3) int or None
        A mesh body's triangles.
    source : str
        ``hand`` (given in the hand file) or ``urdf`` (a ``<collision>`` element).
    """

    name: str
    shape: str
    size: tuple[float, ...]
    pose: FloatArray
    link: int = 0
    pad: bool = False
    vertices: FloatArray | None = None
    faces: np.ndarray | None = None
    source: str = "hand"

    def __post_init__(self) -> None:
        want = _SIZES.get(self.shape)
        if want is None:
            raise ValueError(f"body {self.name!r}: unknown shape {self.shape!r}; expected one of {', '.join(SHAPES)}")
        size = tuple(float(v) for v in self.size)
        flat_ok = self.shape == "mesh"  # a mesh's extents may be 0 (a flat piece); the others' sizes are positive
        if len(size) != want or not all(np.isfinite(v) and (v > 0 or (flat_ok and v == 0)) for v in size):
            raise ValueError(f"body {self.name!r}: a {self.shape} needs {SHAPES[self.shape]}, positive, got {list(size)}")
        g = np.asarray(self.pose, dtype=float)
        if g.shape != (4, 4) or not np.allclose(g[:3, :3].T @ g[:3, :3], np.eye(3), atol=ROTATION_ATOL):
            raise ValueError(f"body {self.name!r}: pose must be a (4, 4) rigid transform")
        if int(self.link) < 0:
            raise ValueError(f"body {self.name!r}: link must be >= 0, got {self.link}")
        object.__setattr__(self, "size", size)
        object.__setattr__(self, "pose", frozen(g))
        object.__setattr__(self, "link", int(self.link))
        if self.shape == "mesh":
            v = np.asarray(self.vertices, dtype=float) if self.vertices is not None else np.zeros((0, 3))
            f = np.asarray(self.faces, dtype=np.int64) if self.faces is not None else np.zeros((0, 3), dtype=np.int64)
            if v.ndim != 2 or v.shape[1] != 3 or len(v) < 3 or f.ndim != 2 or f.shape[1] != 3 or len(f) < 1:
                raise ValueError(f"body {self.name!r}: a mesh needs (k, 3) vertices and (f, 3) triangles")
            if f.min() < 0 or f.max() >= len(v):
                raise ValueError(f"body {self.name!r}: a mesh's triangles index vertices 0..{len(v) - 1}")
            object.__setattr__(self, "vertices", frozen(v))
            f.setflags(write=False)
            object.__setattr__(self, "faces", f)

    @property
    def bounding_radius(self) -> float:
        """Radius of the smallest sphere about the body's centre that holds it [m]."""
        if self.shape == "box":
            return 0.5 * float(np.linalg.norm(self.size))
        if self.shape == "capsule":
            return self.size[0] + 0.5 * self.size[1]
        if self.shape == "cylinder":
            return float(np.hypot(self.size[0], 0.5 * self.size[1]))
        if self.shape == "mesh":
            return float(np.max(np.linalg.norm(self.vertices, axis=1)))
        return self.size[0]


def body_pose(body: CollisionBody, chain, theta: ArrayLike | None) -> FloatArray:
    """The body's pose (4, 4) in the palm frame at the finger's joint values ``theta``.

    ``chain`` is the finger's :class:`~graspcli.hands.chain.Chain` (None for a palm body).
    """
    if body.link == 0:
        return np.array(body.pose)
    if chain is None or theta is None:
        raise ValueError(f"body {body.name!r} moves with joint {body.link} of a finger: give its chain and joint values")
    return chain.link_motion(theta, body.link) @ body.pose


def hand_bodies(hand, thetas: Mapping[str, ArrayLike]) -> list[tuple[CollisionBody, FloatArray]]:
    """Every body of ``hand`` with its palm-frame pose, fingers at ``thetas`` (finger name → θ).

    Palm bodies first, then each finger's in the hand's finger order.
    """
    out = [(b, np.array(b.pose)) for b in hand.bodies]
    for f in hand.fingers:
        for b in f.bodies:
            out.append((b, body_pose(b, f.chain, thetas.get(f.name))))
    return out
