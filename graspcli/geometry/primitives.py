"""Primitive bodies centred at the origin of their frame, in closed form: the one home of each shape.

``box`` takes full extents, ``sphere`` a radius, ``cylinder`` [r, h] about z,
``ellipsoid`` semi-axes [a, b, c]. Planar bodies (d = 2) are the rectangle,
disk and ellipse; a cylinder has no planar form.

Each spatial primitive carries everything the rest of the package asks of a
shape: distances and closest points (closure, placement), its chart
(:mod:`graspcli.geometry.surface`, for synthesis and rolling), uniform surface
samples and ray exits with exact inward normals (contact sampling), and its
surface as polygons (pictures). :func:`from_description` reads the report's
description (``describe()``) back.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from graspcli.geometry.surface import CylinderChart, EllipsoidChart, ParametricSurface, SphereChart
from graspcli.tol import ELLIPSOID_BISECTION_RTOL, ELLIPSOID_FAR_FATOL, ELLIPSOID_FAR_XATOL, ELLIPSOID_POLE_NUDGE
from graspcli.typed import ArrayLike, FloatArray


def _unit_rows(v: FloatArray) -> FloatArray:
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def _grid_quads(x: FloatArray, y: FloatArray, z: FloatArray) -> FloatArray:
    """Quads ``(k, 4, 3)`` of a parametric grid of points (each (nu, nv))."""
    p = np.stack((x, y, z), axis=-1)
    q = np.stack((p[:-1, :-1], p[1:, :-1], p[1:, 1:], p[:-1, 1:]), axis=2)
    return q.reshape(-1, 4, 3)


def box_faces(extents: ArrayLike) -> FloatArray:
    """The six faces ``(6, 4, 3)`` of an axis-aligned box of full ``extents`` (3,) [m]."""
    h = 0.5 * np.asarray(extents, dtype=float)
    faces = []
    for axis in range(3):
        a, b = [i for i in range(3) if i != axis]
        for side in (-1.0, 1.0):
            quad = np.zeros((4, 3))
            quad[:, axis] = side * h[axis]
            quad[:, a] = [-h[a], h[a], h[a], -h[a]]
            quad[:, b] = [-h[b], -h[b], h[b], h[b]]
            faces.append(quad)
    return np.array(faces)


def ellipsoid_quads(axes: ArrayLike, n_u: int = 36, n_v: int = 18) -> FloatArray:
    """Quads of the ellipsoid ``Σ x_i²/a_i² = 1`` with semi-axes ``axes`` (3,) [m].

    Vertices lie on the surface exactly: x = (a cos u sin v, b sin u sin v, c cos v).
    """
    a, b, c = np.asarray(axes, dtype=float)
    u = np.linspace(0.0, 2.0 * np.pi, n_u + 1)
    v = np.linspace(0.0, np.pi, n_v + 1)
    uu, vv = np.meshgrid(u, v, indexing="ij")
    return _grid_quads(a * np.cos(uu) * np.sin(vv), b * np.sin(uu) * np.sin(vv), c * np.cos(vv))


def sphere_quads(center: ArrayLike, radius: float, n_u: int = 24, n_v: int = 12) -> FloatArray:
    """Quads of the sphere of ``radius`` [m] about ``center`` (3,) [m]."""
    return ellipsoid_quads((radius, radius, radius), n_u, n_v) + np.asarray(center, dtype=float)


def cylinder_quads(radius: float, height: float, n: int = 48) -> FloatArray:
    """Side quads and cap sectors (as degenerate quads) of a cylinder about z, centred at 0 [m]."""
    t = np.linspace(0.0, 2.0 * np.pi, n + 1)
    z = np.array([-0.5 * height, 0.5 * height])
    tt, zz = np.meshgrid(t, z, indexing="ij")
    side = _grid_quads(radius * np.cos(tt), radius * np.sin(tt), zz)
    caps = []
    for zc in z:
        ring = np.column_stack((radius * np.cos(t), radius * np.sin(t), np.full_like(t, zc)))
        centre = np.array([0.0, 0.0, zc])
        for k in range(n):  # a sector as a quad with a repeated centre keeps one array shape
            caps.append([centre, ring[k], ring[k + 1], centre])
    return np.concatenate((side, np.array(caps)))


def _points(points: ArrayLike, d: int) -> FloatArray:
    p = np.atleast_2d(np.asarray(points, dtype=float))
    if p.shape[1] != d:
        raise ValueError(f"expected points of dimension {d}, got shape {p.shape}")
    return p


#: at most this many points are measured in scalar arithmetic (a spec's contacts); more go through arrays
_SCALAR_ROWS = 8


def _box_distance(p: list[float], half: list[float]) -> float:
    """:meth:`Box.surface_distance` of one finite point, operation for operation as the array form.

    ``np.linalg.norm(..., axis=1)`` of a row sums the squares left to right,
    as the loop here does; the other steps are elementwise.
    """
    q = [abs(x) - h for x, h in zip(p, half)]
    s = 0.0
    for v in q:
        m = v if v > 0.0 else 0.0
        s += m * m
    return abs(math.sqrt(s) + min(max(q), 0.0))


@dataclass(frozen=True)
class Box:
    """Axis-aligned box with full ``extents`` (d,) [m]."""

    extents: tuple[float, ...]

    @property
    def dim(self) -> int:
        return len(self.extents)

    @property
    def kind(self) -> str:
        return "box"

    @property
    def half(self) -> FloatArray:
        return 0.5 * np.asarray(self.extents, dtype=float)

    @property
    def centroid(self) -> FloatArray:
        return np.zeros(self.dim)

    @property
    def diagonal(self) -> float:
        return float(np.linalg.norm(self.extents))

    @property
    def volume(self) -> float:
        return float(np.prod(self.extents))

    def surface_distance(self, points: ArrayLike) -> FloatArray:
        p = _points(points, self.dim)
        if len(p) <= _SCALAR_ROWS:  # a spec's few contacts: the same arithmetic on floats (no array per step)
            rows = p.tolist()
            if all(math.isfinite(x) for row in rows for x in row):
                half = self.half.tolist()
                return np.array([_box_distance(row, half) for row in rows], dtype=float)
        q = np.abs(p) - self.half
        outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
        inside = np.minimum(np.max(q, axis=1), 0.0)
        return np.abs(outside + inside)

    def max_distance(self, point: ArrayLike) -> float:
        c = np.asarray(point, dtype=float)
        return float(np.linalg.norm(np.abs(c) + self.half))  # farthest corner

    def closest_points(self, points: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Nearest surface points (n, d) [m] and outward unit normals there (n, d).

        Outside: the clamp onto the box (normal along the offset, so edges and
        corners get the bisecting direction). Inside: the nearest face.
        """
        p = _points(points, self.dim)
        h = self.half
        q = np.clip(p, -h, h)
        off = p - q
        dist = np.linalg.norm(off, axis=1)
        normals = np.zeros_like(p)
        out = dist > 0
        normals[out] = off[out] / dist[out, None]
        inside = ~out
        if np.any(inside):
            gap = h - np.abs(p[inside])  # distance to the face on each axis
            axis = np.argmin(gap, axis=1)
            rows = np.flatnonzero(inside)
            sign = np.where(p[rows, axis] >= 0, 1.0, -1.0)
            q[rows, axis] = sign * h[axis]
            normals[rows, axis] = sign
        return q, normals

    def describe(self) -> dict:
        return {"box": list(self.extents)}

    @property
    def half_extents(self) -> FloatArray:
        """Half extents (d,) of the axis-aligned bounding box [m]."""
        return self.half

    @property
    def bounding_diagonal(self) -> float:
        """Diagonal of the axis-aligned bounding box [m] (the length scale of ray offsets)."""
        return float(2.0 * np.linalg.norm(self.half))

    def chart(self) -> tuple[str, ParametricSurface] | None:
        """None: a box has no smooth chart (its faces do: :func:`~graspcli.geometry.surface.box_face_chart`)."""
        return None

    def polygons(self) -> FloatArray:
        """The six faces ``(6, 4, 3)`` [m], for drawing."""
        return box_faces(self.extents)

    def sample_surface(self, rng: np.random.Generator, n: int) -> tuple[FloatArray, FloatArray]:
        """``n`` points (n, 3) [m] uniform by area and their inward unit normals (n, 3)."""
        h = self.half
        area = np.array([h[1] * h[2], h[0] * h[2], h[0] * h[1]])  # of the faces normal to x, y, z
        cdf = np.cumsum(np.repeat(area, 2))
        face = np.minimum(np.searchsorted(cdf, rng.random(n) * cdf[-1], side="right"), 5)
        axis, sign = face // 2, np.where(face % 2 == 0, 1.0, -1.0)
        pts = (2.0 * rng.random((n, 3)) - 1.0) * h
        rows = np.arange(n)
        pts[rows, axis] = sign * h[axis]
        normals = np.zeros((n, 3))
        normals[rows, axis] = -sign
        return pts, normals

    def ray_exits(self, origins: FloatArray, directions: FloatArray) -> tuple[np.ndarray, FloatArray, FloatArray]:
        """Where rays from inside (n, 3) leave the box: hit (n,) bool, points and inward normals (n, 3), NaN if missed."""
        h = self.half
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
        return hit, pts, normals


@dataclass(frozen=True)
class Sphere:
    """Sphere (or disk, d = 2) of ``radius`` [m]."""

    radius: float
    dim: int = 3

    @property
    def kind(self) -> str:
        return "sphere"

    @property
    def centroid(self) -> FloatArray:
        return np.zeros(self.dim)

    @property
    def diagonal(self) -> float:
        return 2.0 * self.radius * np.sqrt(self.dim)

    @property
    def volume(self) -> float:
        return float(4.0 / 3.0 * np.pi * self.radius**3) if self.dim == 3 else float(np.pi * self.radius**2)

    def surface_distance(self, points: ArrayLike) -> FloatArray:
        p = _points(points, self.dim)
        return np.abs(np.linalg.norm(p, axis=1) - self.radius)

    def max_distance(self, point: ArrayLike) -> float:
        return float(self.radius + np.linalg.norm(point))

    def closest_points(self, points: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Nearest surface points (n, d) [m] and outward unit normals (n, d); the centre maps to +x."""
        p = _points(points, self.dim)
        r = np.linalg.norm(p, axis=1)
        normals = np.zeros_like(p)
        normals[:, 0] = 1.0
        ok = r > 0
        normals[ok] = p[ok] / r[ok, None]
        return self.radius * normals, normals

    def describe(self) -> dict:
        return {"sphere": self.radius}

    @property
    def _as_ellipsoid(self) -> "Ellipsoid":
        r = float(self.radius)
        return Ellipsoid((r, r, r))

    @property
    def half_extents(self) -> FloatArray:
        """Half extents (d,) of the axis-aligned bounding box [m]."""
        return np.full(self.dim, float(self.radius))

    @property
    def bounding_diagonal(self) -> float:
        """Diagonal of the axis-aligned bounding box [m] (the length scale of ray offsets)."""
        return self._as_ellipsoid.bounding_diagonal

    def chart(self) -> tuple[str, ParametricSurface] | None:
        """``("sphere", chart)``: MLS's ``(r cos u cos v, r cos u sin v, r sin u)``."""
        return "sphere", SphereChart(float(self.radius))

    def polygons(self) -> FloatArray:
        """Surface quads [m], for drawing."""
        return sphere_quads(np.zeros(3), float(self.radius))

    def sample_surface(self, rng: np.random.Generator, n: int) -> tuple[FloatArray, FloatArray]:
        """``n`` points (n, 3) [m] uniform by area and their inward unit normals (n, 3)."""
        return self._as_ellipsoid.sample_surface(rng, n)

    def ray_exits(self, origins: FloatArray, directions: FloatArray) -> tuple[np.ndarray, FloatArray, FloatArray]:
        """Where rays from inside (n, 3) leave the sphere: hit (n,), points and inward normals (n, 3)."""
        return self._as_ellipsoid.ray_exits(origins, directions)


@dataclass(frozen=True)
class Cylinder:
    """Solid cylinder of ``radius`` and ``height`` about z, centred at the origin [m]."""

    radius: float
    height: float
    dim: int = 3

    @property
    def kind(self) -> str:
        return "cylinder"

    @property
    def centroid(self) -> FloatArray:
        return np.zeros(3)

    @property
    def diagonal(self) -> float:
        return float(np.sqrt(8.0 * self.radius**2 + self.height**2))

    @property
    def volume(self) -> float:
        return float(np.pi * self.radius**2 * self.height)

    def surface_distance(self, points: ArrayLike) -> FloatArray:
        p = _points(points, 3)
        dr = np.linalg.norm(p[:, :2], axis=1) - self.radius
        dz = np.abs(p[:, 2]) - 0.5 * self.height
        q = np.stack((dr, dz), axis=1)
        outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
        inside = np.minimum(np.max(q, axis=1), 0.0)
        return np.abs(outside + inside)

    def max_distance(self, point: ArrayLike) -> float:
        c = np.asarray(point, dtype=float)
        rho = self.radius + float(np.linalg.norm(c[:2]))  # across the rim
        return float(max(np.hypot(rho, 0.5 * self.height + c[2]), np.hypot(rho, 0.5 * self.height - c[2])))

    def closest_points(self, points: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Nearest surface points (n, 3) [m] and outward unit normals (n, 3).

        The nearest of the side (radial projection, z clamped) and the two
        caps (radius clamped); points on the axis take the +x side direction.
        """
        p = _points(points, 3)
        hz = 0.5 * self.height
        rho = np.linalg.norm(p[:, :2], axis=1)
        radial = np.zeros((p.shape[0], 2))
        radial[:, 0] = 1.0
        ok = rho > 0
        radial[ok] = p[ok, :2] / rho[ok, None]
        side = np.column_stack((self.radius * radial, np.clip(p[:, 2], -hz, hz)))
        capxy = radial * np.minimum(rho, self.radius)[:, None]
        top = np.column_stack((capxy, np.full(p.shape[0], hz)))
        bottom = np.column_stack((capxy, np.full(p.shape[0], -hz)))
        cands = np.stack((side, top, bottom))  # (3, n, 3)
        which = np.argmin(np.linalg.norm(cands - p[None], axis=2), axis=0)
        q = cands[which, np.arange(p.shape[0])]
        normals = np.zeros_like(p)
        normals[which == 0, :2] = radial[which == 0]
        normals[which == 1, 2] = 1.0
        normals[which == 2, 2] = -1.0
        return q, normals

    def describe(self) -> dict:
        return {"cylinder": [self.radius, self.height]}

    @property
    def half_extents(self) -> FloatArray:
        """Half extents (3,) of the axis-aligned bounding box [m]."""
        return np.array([self.radius, self.radius, 0.5 * self.height], dtype=float)

    @property
    def bounding_diagonal(self) -> float:
        """Diagonal of the axis-aligned bounding box [m], √(8r² + h²)."""
        return float(np.sqrt(8.0 * self.radius**2 + self.height**2))

    def chart(self) -> tuple[str, ParametricSurface] | None:
        """``("cylinder side", chart)``: ``(r cos u, r sin u, v)`` (the caps are flat)."""
        return "cylinder side", CylinderChart(float(self.radius), float(self.height))

    def polygons(self) -> FloatArray:
        """Side quads and cap sectors [m], for drawing."""
        return cylinder_quads(float(self.radius), float(self.height))

    def sample_surface(self, rng: np.random.Generator, n: int) -> tuple[FloatArray, FloatArray]:
        """``n`` points (n, 3) [m] uniform by area (side and caps) and their inward unit normals (n, 3)."""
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
        return pts, normals

    def ray_exits(self, origins: FloatArray, directions: FloatArray) -> tuple[np.ndarray, FloatArray, FloatArray]:
        """Where rays from inside (n, 3) leave the cylinder: hit (n,), points and inward normals (n, 3)."""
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
        return hit, pts, normals


@dataclass(frozen=True)
class Ellipsoid:
    """Ellipsoid (or ellipse, d = 2) with semi-axes ``axes`` (d,) [m]."""

    axes: tuple[float, ...]

    @property
    def dim(self) -> int:
        return len(self.axes)

    @property
    def kind(self) -> str:
        return "ellipsoid"

    @property
    def centroid(self) -> FloatArray:
        return np.zeros(self.dim)

    @property
    def diagonal(self) -> float:
        return float(2.0 * np.linalg.norm(self.axes))

    @property
    def volume(self) -> float:
        a = np.asarray(self.axes)
        return float(4.0 / 3.0 * np.pi * np.prod(a)) if self.dim == 3 else float(np.pi * np.prod(a))

    def closest_point(self, point: ArrayLike) -> FloatArray:
        """Nearest surface point to ``point`` (d,), by bisection on the Lagrange
        multiplier of ``min ‖x − y‖² s.t. Σ x_i²/a_i² = 1`` (Eberly, 2013)."""
        a = np.asarray(self.axes, dtype=float)
        y = np.asarray(point, dtype=float)
        s = np.sign(y)
        s[s == 0] = 1.0
        # Zero coordinates make the multiplier's pole ambiguous (interior points on
        # an axis); nudging them by ELLIPSOID_POLE_NUDGE·a_max keeps the smallest-axis pole and
        # moves the answer by O(1e-10) only.
        ya = np.maximum(np.abs(y), ELLIPSOID_POLE_NUDGE * float(np.max(a)))
        # x_i = a_i² y_i/(a_i² + t); F(t) = Σ (a_i y_i/(a_i² + t))² − 1 decreases on t > −min a_i²
        F = lambda t: float(np.sum((a * ya / (a**2 + t)) ** 2) - 1.0)
        lo = -float(np.min(a**2))
        hi = float(np.max(a) * np.linalg.norm(ya))
        for _ in range(300):
            mid = 0.5 * (lo + hi)
            if F(mid) > 0:
                lo = mid
            else:
                hi = mid
            if hi - lo <= ELLIPSOID_BISECTION_RTOL * max(1.0, abs(hi)):
                break
        t = 0.5 * (lo + hi)
        x = a**2 * ya / (a**2 + t)
        x = x / np.sqrt(np.sum((x / a) ** 2))  # back onto the surface exactly
        return x * s

    def surface_distance(self, points: ArrayLike) -> FloatArray:
        p = _points(points, self.dim)
        return np.array([float(np.linalg.norm(self.closest_point(q) - q)) for q in p])

    def closest_points(self, points: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Nearest surface points (n, d) [m] and outward unit normals ∝ x/a² there (n, d)."""
        p = _points(points, self.dim)
        a2 = np.asarray(self.axes, dtype=float) ** 2
        q = np.array([self.closest_point(y) for y in p]).reshape(p.shape)
        g = q / a2
        return q, g / np.linalg.norm(g, axis=1)[:, None]

    def max_distance(self, point: ArrayLike) -> float:
        """Farthest surface point: dense parametric scan, then local refinement."""
        c = np.asarray(point, dtype=float)
        a = np.asarray(self.axes, dtype=float)
        if not np.any(c):
            return float(np.max(a))
        from scipy.optimize import minimize

        if self.dim == 2:
            th = np.linspace(-np.pi, np.pi, 2049)
            pts = np.stack((a[0] * np.cos(th), a[1] * np.sin(th)), axis=1)
            f = lambda u: -float(np.linalg.norm(np.array([a[0] * np.cos(u[0]), a[1] * np.sin(u[0])]) - c))
            x0 = [th[int(np.argmax(np.linalg.norm(pts - c, axis=1)))]]
        else:
            u, v = np.meshgrid(np.linspace(-np.pi / 2, np.pi / 2, 181), np.linspace(-np.pi, np.pi, 361), indexing="ij")
            pts = np.stack((a[0] * np.cos(u) * np.cos(v), a[1] * np.cos(u) * np.sin(v), a[2] * np.sin(u)), axis=-1)
            d = np.linalg.norm(pts - c, axis=-1)
            i, j = np.unravel_index(int(np.argmax(d)), d.shape)
            x0 = [u[i, j], v[i, j]]
            f = lambda w: -float(
                np.linalg.norm(np.array([a[0] * np.cos(w[0]) * np.cos(w[1]), a[1] * np.cos(w[0]) * np.sin(w[1]), a[2] * np.sin(w[0])]) - c)
            )
        res = minimize(f, x0, method="Nelder-Mead", options={"xatol": ELLIPSOID_FAR_XATOL, "fatol": ELLIPSOID_FAR_FATOL})
        return float(max(-res.fun, -f(x0)))

    def describe(self) -> dict:
        return {"ellipsoid": list(self.axes)}

    @property
    def half_extents(self) -> FloatArray:
        """Half extents (d,) of the axis-aligned bounding box [m]."""
        return np.asarray(self.axes, dtype=float)

    @property
    def bounding_diagonal(self) -> float:
        """Diagonal of the axis-aligned bounding box [m] (the length scale of ray offsets)."""
        return float(2.0 * np.linalg.norm(np.asarray(self.axes, dtype=float)))

    def chart(self) -> tuple[str, ParametricSurface] | None:
        """``("ellipsoid", chart)``: MLS's ``(a cos u cos v, b cos u sin v, c sin u)``."""
        return "ellipsoid", EllipsoidChart(*(float(a) for a in self.axes))

    def polygons(self) -> FloatArray:
        """Surface quads [m], for drawing."""
        return ellipsoid_quads(self.axes)

    def inward_normals(self, points: FloatArray) -> FloatArray:
        """Unit inward normals (n, 3) at surface points (n, 3) [m]: −∇(Σ x_i²/a_i²) normalised."""
        a = np.asarray(self.axes, dtype=float)
        return -_unit_rows(points / a**2)

    def on_surface(self, points: FloatArray) -> FloatArray:
        """Radial projection onto Σ (x_i/a_i)² = 1 (a rounding-level correction here)."""
        a = np.asarray(self.axes, dtype=float)
        return points / np.linalg.norm(points / a, axis=1, keepdims=True)

    def sample_surface(self, rng: np.random.Generator, n: int) -> tuple[FloatArray, FloatArray]:
        """``n`` points (n, 3) [m] uniform by area and their inward unit normals (n, 3)."""
        # x = a ⊙ s with s uniform on the unit sphere has area density ∝ ‖s / a‖
        # (abc‖s/a‖ is the Jacobian of the map); rejection against its maximum.
        a = np.asarray(self.axes, dtype=float)
        bound = 1.0 / float(np.min(a))
        out: list[FloatArray] = []
        have = 0
        while have < n:
            m = max(2 * (n - have), 64)
            s = _unit_rows(rng.normal(size=(m, 3)))
            keep = rng.random(m) * bound < np.linalg.norm(s / a, axis=1)
            out.append(s[keep])
            have += int(keep.sum())
        pts = self.on_surface(np.vstack(out)[:n] * a)
        return pts, self.inward_normals(pts)

    def ray_exits(self, origins: FloatArray, directions: FloatArray) -> tuple[np.ndarray, FloatArray, FloatArray]:
        """Where rays from inside (n, 3) leave the ellipsoid: hit (n,), points and inward normals (n, 3)."""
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
        return hit, pts, normals


Primitive = Box | Sphere | Cylinder | Ellipsoid


def from_description(shape: dict, dim: int = 3) -> Primitive:
    """The primitive of a report's description (:meth:`describe`): ``{"box": [a, b, c]}``,
    ``{"sphere": r}``, ``{"cylinder": [r, h]}`` or ``{"ellipsoid": [a, b, c]}`` [m].

    Raises
    ------
    ValueError
        For any other description.
    """
    if "box" in shape:
        return Box(tuple(shape["box"]))
    if "sphere" in shape:
        return Sphere(float(shape["sphere"]), dim)
    if "cylinder" in shape:
        r, h = shape["cylinder"]
        return Cylinder(float(r), float(h))
    if "ellipsoid" in shape:
        return Ellipsoid(tuple(shape["ellipsoid"]))
    raise ValueError(f"expected a box, sphere, cylinder or ellipsoid, got {sorted(shape)}")
