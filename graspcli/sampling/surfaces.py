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


def _unit(v: FloatArray) -> FloatArray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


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


# -- primitives (closed form) ----------------------------------------------------------

@dataclass(frozen=True)
class BoxSurface:
    """Axis-aligned box with half extents ``half`` (3,) [m], centred at the origin."""

    half: tuple[float, float, float]

    @property
    def diagonal(self) -> float:
        return float(2.0 * np.linalg.norm(self.half))

    def sample(self, rng: np.random.Generator, n: int) -> tuple[FloatArray, FloatArray, FloatArray]:
        h = np.asarray(self.half, dtype=float)
        area = np.array([h[1] * h[2], h[0] * h[2], h[0] * h[1]])  # of the faces normal to x, y, z
        cdf = np.cumsum(np.repeat(area, 2))
        face = np.minimum(np.searchsorted(cdf, rng.random(n) * cdf[-1], side="right"), 5)
        axis, sign = face // 2, np.where(face % 2 == 0, 1.0, -1.0)
        pts = (2.0 * rng.random((n, 3)) - 1.0) * h
        rows = np.arange(n)
        pts[rows, axis] = sign * h[axis]
        normals = np.zeros((n, 3))
        normals[rows, axis] = -sign
        return pts, normals, normals

    def exit_hits(self, origins: FloatArray, directions: FloatArray) -> tuple[np.ndarray, FloatArray, FloatArray, FloatArray]:
        h = np.asarray(self.half, dtype=float)
        d = directions
        with np.errstate(divide="ignore", invalid="ignore"):
            t_axis = np.where(d > 0, (h - origins) / d, np.where(d < 0, (-h - origins) / d, np.inf))
        axis = np.argmin(t_axis, axis=1)
        rows = np.arange(len(d))
        t = t_axis[rows, axis]
        hit = np.isfinite(t) & (t > 0)
        pts = origins + t[:, None] * d
        sign = np.sign(d[rows, axis])
        pts[rows, axis] = sign * h[axis]  # exactly on the face
        normals = np.zeros_like(pts)
        normals[rows, axis] = -sign
        pts[~hit], normals[~hit] = np.nan, np.nan
        return hit, pts, normals, normals

    def collision_geometry(self) -> Any:
        import fcl

        return fcl.Box(*(2.0 * np.asarray(self.half, dtype=float)))


@dataclass(frozen=True)
class EllipsoidSurface:
    """Ellipsoid with semi-axes ``axes`` (3,) [m] (a sphere when they are equal)."""

    axes: tuple[float, float, float]

    @property
    def diagonal(self) -> float:
        return float(2.0 * np.linalg.norm(self.axes))

    def inward_normals(self, points: FloatArray) -> FloatArray:
        a = np.asarray(self.axes, dtype=float)
        return -_unit(points / a**2)

    def on_surface(self, points: FloatArray) -> FloatArray:
        """Radial projection onto Σ (x_i/a_i)² = 1 (a rounding-level correction here)."""
        a = np.asarray(self.axes, dtype=float)
        return points / np.linalg.norm(points / a, axis=1, keepdims=True)

    def sample(self, rng: np.random.Generator, n: int) -> tuple[FloatArray, FloatArray, FloatArray]:
        # x = a ⊙ s with s uniform on the unit sphere has area density ∝ ‖s / a‖
        # (abc‖s/a‖ is the Jacobian of the map); rejection against its maximum.
        a = np.asarray(self.axes, dtype=float)
        bound = 1.0 / float(np.min(a))
        out: list[FloatArray] = []
        have = 0
        while have < n:
            m = max(2 * (n - have), 64)
            s = _unit(rng.normal(size=(m, 3)))
            keep = rng.random(m) * bound < np.linalg.norm(s / a, axis=1)
            out.append(s[keep])
            have += int(keep.sum())
        pts = self.on_surface(np.vstack(out)[:n] * a)
        normals = self.inward_normals(pts)
        return pts, normals, normals

    def exit_hits(self, origins: FloatArray, directions: FloatArray) -> tuple[np.ndarray, FloatArray, FloatArray, FloatArray]:
        a = np.asarray(self.axes, dtype=float)
        o, d = origins / a, directions / a
        A = np.einsum("ij,ij->i", d, d)
        B = np.einsum("ij,ij->i", o, d)
        C = np.einsum("ij,ij->i", o, o) - 1.0
        disc = B * B - A * C
        hit = disc >= 0
        t = (-B + np.sqrt(np.maximum(disc, 0.0))) / A  # the far root: where the ray leaves
        hit &= t > 0
        pts = self.on_surface(origins + t[:, None] * directions)
        normals = self.inward_normals(pts)
        pts[~hit], normals[~hit] = np.nan, np.nan
        return hit, pts, normals, normals

    def collision_geometry(self) -> Any:
        import fcl

        a = [float(x) for x in self.axes]
        return fcl.Sphere(a[0]) if a[0] == a[1] == a[2] else fcl.Ellipsoid(*a)


@dataclass(frozen=True)
class CylinderSurface:
    """Solid cylinder of ``radius`` and ``height`` about z, centred at the origin [m]."""

    radius: float
    height: float

    @property
    def diagonal(self) -> float:
        return float(np.sqrt(8.0 * self.radius**2 + self.height**2))

    def sample(self, rng: np.random.Generator, n: int) -> tuple[FloatArray, FloatArray, FloatArray]:
        r, h = self.radius, self.height
        side, cap = 2.0 * np.pi * r * h, np.pi * r * r
        part = np.searchsorted(np.cumsum([side, cap, cap]), rng.random(n) * (side + 2 * cap), side="right")
        part = np.minimum(part, 2)
        th = 2.0 * np.pi * rng.random(n)
        rad = np.where(part == 0, r, r * np.sqrt(rng.random(n)))
        z = np.where(part == 0, (rng.random(n) - 0.5) * h, np.where(part == 1, 0.5 * h, -0.5 * h))
        pts = np.stack((rad * np.cos(th), rad * np.sin(th), z), axis=1)
        normals = np.zeros((n, 3))
        normals[part == 0, :2] = -pts[part == 0, :2] / r
        normals[part == 1, 2] = -1.0
        normals[part == 2, 2] = 1.0
        return pts, normals, normals

    def exit_hits(self, origins: FloatArray, directions: FloatArray) -> tuple[np.ndarray, FloatArray, FloatArray, FloatArray]:
        r, hh = self.radius, 0.5 * self.height
        o, d = origins, directions
        A = d[:, 0] ** 2 + d[:, 1] ** 2
        B = o[:, 0] * d[:, 0] + o[:, 1] * d[:, 1]
        C = o[:, 0] ** 2 + o[:, 1] ** 2 - r * r
        with np.errstate(divide="ignore", invalid="ignore"):
            t_side = np.where(A > 0, (-B + np.sqrt(np.maximum(B * B - A * C, 0.0))) / A, np.inf)
            t_cap = np.where(d[:, 2] > 0, (hh - o[:, 2]) / d[:, 2], np.where(d[:, 2] < 0, (-hh - o[:, 2]) / d[:, 2], np.inf))
        on_side = t_side <= t_cap
        t = np.where(on_side, t_side, t_cap)
        hit = np.isfinite(t) & (t > 0)
        pts = o + t[:, None] * d
        normals = np.zeros_like(pts)
        rho = np.linalg.norm(pts[:, :2], axis=1)
        s = on_side & hit
        pts[s, :2] *= (r / rho[s])[:, None]  # exactly on the side
        normals[s, :2] = -pts[s, :2] / r
        c = ~on_side & hit
        pts[c, 2] = np.sign(d[c, 2]) * hh  # exactly on the cap
        normals[c, 2] = -np.sign(d[c, 2])
        pts[~hit], normals[~hit] = np.nan, np.nan
        return hit, pts, normals, normals

    def collision_geometry(self) -> Any:
        import fcl

        return fcl.Cylinder(float(self.radius), float(self.height))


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
    if isinstance(body, Box):
        return BoxSurface(tuple(float(x) for x in body.half))  # type: ignore[arg-type]
    if isinstance(body, Sphere):
        r = float(body.radius)
        return EllipsoidSurface((r, r, r))
    if isinstance(body, Ellipsoid):
        return EllipsoidSurface(tuple(float(x) for x in body.axes))  # type: ignore[arg-type]
    if isinstance(body, Cylinder):
        return CylinderSurface(float(body.radius), float(body.height))
    raise ValueError(f"no sampling surface for a body of kind {getattr(body, 'kind', type(body).__name__)!r}")
