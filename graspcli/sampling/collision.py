"""Fingertip collision: spheres touching the surface at each contact, checked with python-fcl.

A fingertip of radius r at contact p with inward normal n is the sphere
centred at ``p − r n``: it touches the object at p and lies outside it there.
It is in collision when it penetrates the object (fcl: the sphere shrunk by
``FINGER_CLEARANCE_RTOL·r`` still meets the object) or another fingertip
(two spheres overlap when their centres are closer than 2r; that test is
exact in closed form and vectorised, so it is done with numpy).

Against a triangle mesh, fcl tests the sphere against the triangles: a
sphere wholly inside the material meets none. On a closed surface a fingertip
touching its contact from outside cannot get there, but on a mesh whose
pieces overlap it can (a contact on a buried face), so the centres of
fingertips that meet no triangle are also tested against the solid itself
(``inside``: the mesh's containment test, or the winding number of its
pieces); a centre inside the solid is a collision.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from graspcli.tol import FINGER_CLEARANCE_RTOL
from graspcli.typed import FloatArray


def fingertip_centres(points: FloatArray, normals: FloatArray, radius: float) -> FloatArray:
    """Centres ``p − r n`` of the fingertip spheres, same shape as ``points`` [m]."""
    return np.asarray(points, dtype=float) - radius * np.asarray(normals, dtype=float)


@dataclass
class FingertipChecker:
    """Reusable fcl objects for one body and one fingertip radius.

    Parameters
    ----------
    geometry : fcl.CollisionGeometry
        The object, in its own frame (from ``SamplingSurface.collision_geometry``).
    radius : float
        Fingertip radius r [m]; 0 means point fingers (nothing to collide).
    inside : callable or None
        ``inside(points (n, 3)) -> (n,) bool or None``: the points lie inside
        the solid (meshes: ``SamplingSurface.solid_contains``); None when the
        fcl geometry is itself a solid (primitives).
    """

    geometry: Any
    radius: float
    inside: Callable[[FloatArray], Any] | None = None

    def __post_init__(self) -> None:
        import fcl

        self._fcl = fcl
        self._object = fcl.CollisionObject(self.geometry, fcl.Transform())
        shrunk = self.radius * (1.0 - FINGER_CLEARANCE_RTOL)
        self._tip = fcl.CollisionObject(fcl.Sphere(shrunk), fcl.Transform()) if self.radius > 0 else None
        self._request = fcl.CollisionRequest()

    def hits_object(self, centres: FloatArray) -> np.ndarray:
        """(n,) bool: each fingertip sphere (centres (n, 3)) penetrates the object."""
        c = np.atleast_2d(np.asarray(centres, dtype=float))
        out = np.zeros(c.shape[0], dtype=bool)
        if self._tip is None:
            return out
        fcl = self._fcl
        for i, ci in enumerate(c):
            self._tip.setTranslation(ci)
            out[i] = fcl.collide(self._tip, self._object, self._request, fcl.CollisionResult()) > 0
        if self.inside is not None and not out.all():
            rest = np.flatnonzero(~out)  # met no triangle: wholly outside, or wholly inside the solid
            within = self.inside(c[rest])
            if within is not None:
                out[rest[np.asarray(within, dtype=bool)]] = True
        return out

    def collision_free(self, points: FloatArray, normals: FloatArray) -> np.ndarray:
        """(n,) bool for grasps (n, k, 3): no fingertip penetrates the object or another fingertip."""
        P = np.asarray(points, dtype=float)
        n, k, _ = P.shape
        if self.radius <= 0 or n == 0:
            return np.ones(n, dtype=bool)
        C = fingertip_centres(P, normals, self.radius)
        free = np.ones(n, dtype=bool)
        limit = 2.0 * self.radius * (1.0 - FINGER_CLEARANCE_RTOL)
        for i in range(k):
            for j in range(i + 1, k):
                free &= np.linalg.norm(C[:, i] - C[:, j], axis=1) >= limit
        # only grasps still free need the (costlier) object query
        idx = np.flatnonzero(free)
        if idx.size:
            hit = self.hits_object(C[idx].reshape(-1, 3)).reshape(idx.size, k)
            free[idx[hit.any(axis=1)]] = False
        return free
