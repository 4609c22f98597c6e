"""Primitive bodies centred at the origin of their frame, in closed form.

``box`` takes full extents, ``sphere`` a radius, ``cylinder`` [r, h] about z,
``ellipsoid`` semi-axes [a, b, c]. Planar bodies (d = 2) are the rectangle,
disk and ellipse; a cylinder has no planar form.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspcli.tol import ELLIPSOID_BISECTION_RTOL, ELLIPSOID_FAR_FATOL, ELLIPSOID_FAR_XATOL, ELLIPSOID_POLE_NUDGE
from graspcli.typed import ArrayLike, FloatArray


def _points(points: ArrayLike, d: int) -> FloatArray:
    p = np.atleast_2d(np.asarray(points, dtype=float))
    if p.shape[1] != d:
        raise ValueError(f"expected points of dimension {d}, got shape {p.shape}")
    return p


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
