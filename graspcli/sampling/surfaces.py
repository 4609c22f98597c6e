"""The object's surface as contact sampling sees it: samples, rays, normals, collision shape.

:func:`sampling_surface` wraps any body of :mod:`graspcli.geometry` in one
interface. Primitives are handled in closed form, so their samples and ray
hits lie on the exact surface with its exact inward normal; meshes go through
:class:`~graspcli.geometry.mesh.MeshBody` (embree ray casting, face or
smoothed normals).

Every method takes and returns arrays in the body frame [m]; normals are unit
vectors pointing **into** the body (the contract's finger normal). Besides the
contact normals, samples and hits carry *tip normals*: the normal of the
surface as it is modelled (a mesh's face), along which a fingertip sphere is
placed so that it is tangent to that surface. They differ from the contact
normals only for meshes with smoothed normals.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from graspcli.geometry.mesh import MeshBody
from graspcli.geometry.primitives import Box, Cylinder, Ellipsoid, Sphere
from graspcli.typed import FloatArray


class SamplingSurface(Protocol):
    """What the samplers and the collision check need of an object."""

    @property
    def diagonal(self) -> float:
        """Bounding-box diagonal [m] (the object's size for tolerances)."""

    def sample(self, rng: np.random.Generator, n: int) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``n`` points uniform by area, their inward normals and tip normals, each (n, 3)."""

    def exit_hits(self, origins: FloatArray, directions: FloatArray) -> tuple[np.ndarray, FloatArray, FloatArray, FloatArray]:
        """Where rays from just inside the surface leave the body.

        Returns (hit (n,) bool, points (n, 3), inward normals (n, 3), tip
        normals (n, 3)); rows without a hit are NaN.
        """

    def collision_geometry(self) -> Any:
        """The body as a python-fcl collision geometry."""

    # A surface may also offer ``solid_contains(points) -> (n,) bool or None`` (meshes: the
    # solid behind the triangles, which fcl's mesh geometry does not see).


def _nan_rows(n: int) -> FloatArray:
    return np.full((n, 3), np.nan)


# -- meshes ---------------------------------------------------------------------------

@dataclass(frozen=True)
class MeshSurface:
    """A triangle mesh; ``smooth_normals`` interpolates vertex normals, ``ray_engine`` picks the intersector."""

    body: MeshBody
    smooth_normals: bool = False
    ray_engine: str = "auto"

    @property
    def diagonal(self) -> float:
        return self.body.diagonal

    def sample(self, rng: np.random.Generator, n: int) -> tuple[FloatArray, FloatArray, FloatArray]:
        pts, face = self.body.sample_surface(rng, n)
        tips = self.body.inward_face_normals[face]
        return pts, self.body.inward_normals(face, pts, smooth=True) if self.smooth_normals else tips, tips

    def exit_hits(self, origins: FloatArray, directions: FloatArray) -> tuple[np.ndarray, FloatArray, FloatArray, FloatArray]:
        hit, pts, face = self.body.first_hits(origins, directions, engine=self.ray_engine)
        normals, tips = _nan_rows(len(hit)), _nan_rows(len(hit))
        if np.any(hit):
            # leaving the body means crossing a face whose inward normal faces back along the ray
            inward = self.body.inward_face_normals[face[hit]]
            leaving = np.einsum("ij,ij->i", inward, directions[hit]) < 0
            idx = np.flatnonzero(hit)
            hit[idx[~leaving]] = False
            ok = idx[leaving]
            if ok.size:
                normals[ok] = self.body.inward_normals(face[ok], pts[ok], smooth=self.smooth_normals)
                tips[ok] = self.body.inward_face_normals[face[ok]]
        pts[~hit] = np.nan
        return hit, pts, normals, tips

    def solid_contains(self, points: FloatArray) -> np.ndarray | None:
        """(n,) bool: the points lie inside the solid (None when the mesh bounds none)."""
        return self.body.solid_contains(points)

    def collision_geometry(self) -> Any:
        import fcl

        m = self.body.mesh
        bvh = fcl.BVHModel()
        bvh.beginModel(len(m.vertices), len(m.faces))
        bvh.addSubModel(np.asarray(m.vertices, dtype=float), np.asarray(m.faces, dtype=np.int32))
        bvh.endModel()
        return bvh


# -- primitives (closed form, from graspcli.geometry.primitives) ------------------------

@dataclass(frozen=True)
class PrimitiveSurface:
    """A box, sphere, ellipsoid or cylinder of :mod:`graspcli.geometry.primitives`, centred at the origin.

    Samples and ray exits are the primitive's own (exact surface points and
    inward normals; the tip normals are the contact normals).
    """

    body: Box | Sphere | Ellipsoid | Cylinder

    @property
    def diagonal(self) -> float:
        return self.body.bounding_diagonal

    def sample(self, rng: np.random.Generator, n: int) -> tuple[FloatArray, FloatArray, FloatArray]:
        pts, normals = self.body.sample_surface(rng, n)
        return pts, normals, normals

    def exit_hits(self, origins: FloatArray, directions: FloatArray) -> tuple[np.ndarray, FloatArray, FloatArray, FloatArray]:
        hit, pts, normals = self.body.ray_exits(origins, directions)
        return hit, pts, normals, normals

    def collision_geometry(self) -> Any:
        import fcl

        b = self.body
        if isinstance(b, Box):
            return fcl.Box(*(2.0 * b.half))
        if isinstance(b, Cylinder):
            return fcl.Cylinder(float(b.radius), float(b.height))
        a = [float(b.radius)] * 3 if isinstance(b, Sphere) else [float(x) for x in b.axes]
        return fcl.Sphere(a[0]) if a[0] == a[1] == a[2] else fcl.Ellipsoid(*a)


def sampling_surface(body: Any, *, smooth_normals: bool = False, ray_engine: str = "auto") -> SamplingSurface:
    """The :class:`SamplingSurface` of a spatial body (mesh, box, sphere, ellipsoid, cylinder).

    Raises
    ------
    ValueError
        For planar bodies (the samplers are spatial) or an unknown body type.
    """
    if getattr(body, "dim", 3) != 3:
        raise ValueError("contact sampling needs a spatial object; planar grasps take explicit contacts")
    if isinstance(body, MeshBody):
        return MeshSurface(body, smooth_normals=smooth_normals, ray_engine=ray_engine)
    if isinstance(body, (Box, Sphere, Ellipsoid, Cylinder)):
        return PrimitiveSurface(body)
    raise ValueError(f"no sampling surface for a body of kind {getattr(body, 'kind', type(body).__name__)!r}")
