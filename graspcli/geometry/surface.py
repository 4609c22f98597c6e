"""Surface geometry (M, K, T) of parametric surfaces and estimated on meshes.

A chart ``c : U ⊂ R² → R³`` of a surface gives, at every ``α = (u, v)``, the
*normalised Gauss frame* and the geometric parameters of MLS §5.3 (Murray, Li,
Sastry, *A Mathematical Introduction to Robotic Manipulation*, eqs. 5.37–5.39):

* frame ``x = c_u/‖c_u‖``, ``y`` the unit part of ``c_v`` orthogonal to ``x``,
  ``N`` the **outward** unit normal (MLS's ``z``);
* metric ``M`` (2, 2) with ``[x y]ᵀ [c_u c_v] = M`` (so ``MᵀM`` is the first
  fundamental form); for an orthogonal chart ``M = diag(‖c_u‖, ‖c_v‖)``;
* curvature ``K = [x y]ᵀ [N_u N_v] M⁻¹`` (symmetric; ``1/ρ·I`` on a sphere of
  radius ρ with the outward normal);
* torsion ``T = yᵀ [x_u x_v] M⁻¹`` (1 × 2, stored as (2,)).

These reduce to MLS's formulas on orthogonal charts (``c_u · c_v = 0``) and
keep the kinematic identities ``ṗ = [x y] M α̇``, ``Ṅ = [x y] K M α̇`` and
``yᵀẋ = T M α̇`` on any regular chart. A chart declares whether ``c_u × c_v``
points out of the body (``orientation = +1``) or into it (``-1``): MLS's sphere
chart ``(ρ cos u cos v, ρ cos u sin v, ρ sin u)`` has ``orientation = -1``, so
its frame ``(x, y, N)`` is left-handed, exactly as in the book.

On a triangle mesh the natural chart at a point is the tangent plane in
arclength coordinates: ``M = I``, ``T = 0`` at the point, and ``K`` the shape
operator in the local frame, estimated per vertex from the change of the
vertex normals along each face (Rusinkiewicz, "Estimating curvatures and
their derivatives on triangle meshes", 3DPVT 2004) and interpolated inside
faces with barycentric weights.

Everything here is pure numpy: arrays in, arrays or frozen records out.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspcli.contact.frames import contact_tangents
from graspcli.typed import ArrayLike, FloatArray, frozen
from graspcli.tol import CHART_SINGULAR_RTOL, ROTATION_ATOL


__all__ = [
    "SurfaceGeometry",
    "ParametricSurface",
    "EllipsoidChart",
    "SphereChart",
    "CylinderChart",
    "TorusChart",
    "PlaneChart",
    "MirroredChart",
    "PlacedChart",
    "right_handed",
    "box_face_chart",
    "body_chart",
    "surface_geometry",
    "vertex_shape_operators",
    "MeshSurfaceGeometry",
    "mesh_surface_geometry",
    "principal_curvatures",
]


def _unit_rows(v: FloatArray) -> tuple[FloatArray, FloatArray]:
    n = np.linalg.norm(v, axis=-1)
    return v / np.where(n > 0, n, 1.0)[..., None], n


def _dot(a: FloatArray, b: FloatArray) -> FloatArray:
    return np.einsum("...i,...i->...", a, b)


def _cross(a: FloatArray, b: FloatArray) -> FloatArray:
    """Row-wise a × b for (n, 3) arrays (np.cross's axis handling costs more than the product here)."""
    out = np.empty_like(a)
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


class _FramedPoints:
    """Accessors shared by records that carry ``frame`` (n, 3, 3): columns x, y, N."""

    frame: FloatArray

    @property
    def normal(self) -> FloatArray:
        """Outward unit normals N (n, 3)."""
        return self.frame[:, :, 2]

    @property
    def inward_normal(self) -> FloatArray:
        """Unit normals into the body (n, 3): the contact normals of fingers."""
        return -self.frame[:, :, 2]

    @property
    def tangents(self) -> FloatArray:
        """(n, 3, 2) columns x, y."""
        return self.frame[:, :, :2]


@dataclass(frozen=True)
class SurfaceGeometry(_FramedPoints):
    """Geometric parameters at n surface points (MLS §5.3).

    Attributes
    ----------
    point : (n, 3) float
        c(α) [m].
    frame : (n, 3, 3) float
        Columns x, y, N (outward unit normal) [-].
    metric : (n, 2, 2) float
        M [m]; upper triangular, diagonal for orthogonal charts.
    curvature : (n, 2, 2) float
        K [1/m], symmetric.
    torsion : (n, 2) float
        T [1/m], MLS's 1 × 2 row.
    """

    point: FloatArray
    frame: FloatArray
    metric: FloatArray
    curvature: FloatArray
    torsion: FloatArray

    def point_jacobian(self) -> FloatArray:
        """∂c/∂α = [x y] M (n, 3, 2) [m]."""
        return self.tangents @ self.metric

    def normal_jacobian(self) -> FloatArray:
        """∂N/∂α = [x y] K M (n, 3, 2) [-] (outward normal)."""
        return self.tangents @ (self.curvature @ self.metric)


class ParametricSurface:
    """A chart c(u, v) of a surface with its first and second derivatives.

    Subclasses implement :meth:`derivatives` and set ``orientation``, the
    parameter box ``lower``/``upper`` [rad or m] and which coordinates are
    ``periodic``. Methods accept (2,) or (n, 2) parameters and always return
    arrays with a leading n axis.
    """

    orientation: float = 1.0
    lower: tuple[float, float] = (-np.inf, -np.inf)
    upper: tuple[float, float] = (np.inf, np.inf)
    periodic: tuple[bool, bool] = (False, False)

    @property
    def size(self) -> float:
        """A length of the surface's order [m], for relative tolerances."""
        return 1.0

    def derivatives(self, uv: FloatArray) -> tuple[FloatArray, ...]:
        """(c, c_u, c_v, c_uu, c_uv, c_vv), each (n, 3), at (n, 2) parameters."""
        raise NotImplementedError

    @staticmethod
    def _uv(uv: ArrayLike) -> FloatArray:
        a = np.atleast_2d(np.asarray(uv, dtype=float))
        if a.shape[-1] != 2:
            raise ValueError(f"expected surface coordinates (u, v), got shape {a.shape}")
        return a

    def point(self, uv: ArrayLike) -> FloatArray:
        """c(α) (n, 3) [m]."""
        return self.derivatives(self._uv(uv))[0]

    def outward_normal(self, uv: ArrayLike) -> FloatArray:
        """Outward unit normal N(α) (n, 3)."""
        _, cu, cv, *_ = self.derivatives(self._uv(uv))
        n, _ = _unit_rows(np.cross(cu, cv))
        return self.orientation * n

    def area_element(self, uv: ArrayLike) -> FloatArray:
        """‖c_u × c_v‖ (n,) [m²/unit²]: the density of area in the chart."""
        _, cu, cv, *_ = self.derivatives(self._uv(uv))
        return np.linalg.norm(np.cross(cu, cv), axis=1)

    def project(self, uv: ArrayLike) -> FloatArray:
        """α wrapped on periodic coordinates and clipped into the chart's box."""
        a = self._uv(uv).copy()
        for j in range(2):
            lo, hi = self.lower[j], self.upper[j]
            if self.periodic[j]:
                a[:, j] = lo + np.mod(a[:, j] - lo, hi - lo)
            else:
                a[:, j] = np.clip(a[:, j], lo, hi)
        return a

    def geometry(self, uv: ArrayLike) -> SurfaceGeometry:
        """(M, K, T) and the Gauss frame at α; see :func:`surface_geometry`."""
        return surface_geometry(self, uv)

    def coordinates(self, points: ArrayLike) -> FloatArray:
        """Chart coordinates α (n, 2) of points (n, 3) [m] on (or projected onto) the surface.

        The inverse of :meth:`point` on the chart's box; a point off the
        surface is first projected onto it (how is said by each chart).
        """
        raise NotImplementedError

    def inside(self, uv: ArrayLike) -> FloatArray:
        """(n,) bool: α lies in the chart's box on its non-periodic coordinates."""
        a = self._uv(uv)
        ok = np.ones(a.shape[0], dtype=bool)
        for j in range(2):
            if not self.periodic[j]:
                ok &= (a[:, j] >= self.lower[j]) & (a[:, j] <= self.upper[j])
        return ok


def surface_geometry(chart: ParametricSurface, uv: ArrayLike) -> SurfaceGeometry:
    """MLS §5.3 geometric parameters of ``chart`` at (n, 2) parameters α.

    .. math:: M = [x\\,y]^T[c_u\\,c_v],\\quad K = M^{-T} I\\!I\\, M^{-1},\\quad
              T = y^T[x_u\\,x_v]M^{-1},\\quad I\\!I_{ij} = -c_{ij}\\cdot N

    Raises
    ------
    ValueError
        At a singular point of the chart (c_u = 0 or c_u ∥ c_v).
    """
    a = chart._uv(uv)
    c, cu, cv, cuu, cuv, cvv = chart.derivatives(a)
    x, lu = _unit_rows(cu)
    w = cv - _dot(x, cv)[:, None] * x
    y, lw = _unit_rows(w)
    tol = CHART_SINGULAR_RTOL * chart.size
    if np.any(lu <= tol) or np.any(lw <= tol):
        bad = a[(lu <= tol) | (lw <= tol)][0].tolist()
        raise ValueError(f"the chart is singular at (u, v) = {bad}: M is not invertible there")
    N = chart.orientation * _unit_rows(_cross(cu, cv))[0]
    n = a.shape[0]
    m01, m11 = _dot(x, cv), _dot(y, cv)
    M = np.zeros((n, 2, 2))
    M[:, 0, 0], M[:, 0, 1], M[:, 1, 1] = lu, m01, m11
    # M is upper triangular: M⁻¹ = [[p, q], [0, r]] in closed form, and
    # K = M⁻ᵀ II M⁻¹ with II = [[e, f], [f, g]] is exactly symmetric written out
    p, r = 1.0 / lu, 1.0 / m11
    q = -m01 * p * r
    e, f, g = -_dot(cuu, N), -_dot(cuv, N), -_dot(cvv, N)
    K = np.empty((n, 2, 2))
    K[:, 0, 0] = p * p * e
    K[:, 0, 1] = K[:, 1, 0] = p * (q * e + r * f)
    K[:, 1, 1] = q * q * e + 2.0 * q * r * f + r * r * g
    # x_α = (c_uα − x (x·c_uα))/‖c_u‖, the derivative of the unit vector c_u/‖c_u‖;
    # y·x = 0, so y·x_α = y·c_uα / ‖c_u‖
    t0, t1 = _dot(y, cuu) * p, _dot(y, cuv) * p
    T = np.stack((t0 * p, t0 * q + t1 * r), axis=1)
    frame = np.stack((x, y, N), axis=2)
    return SurfaceGeometry(frozen(c), frozen(frame), frozen(M), frozen(K), frozen(T))


# -- charts --------------------------------------------------------------------------

@dataclass(frozen=True)
class EllipsoidChart(ParametricSurface):
    """``c(u, v) = (a cos u cos v, b cos u sin v, c sin u)``, u ∈ [−π/2, π/2], v periodic.

    The chart of the MLS §5.5 synthesis example; singular at the poles u = ±π/2.
    Semi-axes ``a, b, c`` [m].
    """

    a: float
    b: float
    c: float
    orientation: float = -1.0
    lower: tuple[float, float] = (-0.5 * np.pi, -np.pi)
    upper: tuple[float, float] = (0.5 * np.pi, np.pi)
    periodic: tuple[bool, bool] = (False, True)

    @property
    def size(self) -> float:
        return float(max(self.a, self.b, self.c))

    def derivatives(self, uv: FloatArray) -> tuple[FloatArray, ...]:
        u, v = uv[:, 0], uv[:, 1]
        cu_, su, cv_, sv = np.cos(u), np.sin(u), np.cos(v), np.sin(v)
        a, b, c = self.a, self.b, self.c
        z = np.zeros_like(u)
        p = np.stack((a * cu_ * cv_, b * cu_ * sv, c * su), axis=1)
        pu = np.stack((-a * su * cv_, -b * su * sv, c * cu_), axis=1)
        pv = np.stack((-a * cu_ * sv, b * cu_ * cv_, z), axis=1)
        puu = np.stack((-a * cu_ * cv_, -b * cu_ * sv, -c * su), axis=1)
        puv = np.stack((a * su * sv, -b * su * cv_, z), axis=1)
        pvv = np.stack((-a * cu_ * cv_, -b * cu_ * sv, z), axis=1)
        return p, pu, pv, puu, puv, pvv

    def coordinates(self, points: ArrayLike) -> FloatArray:
        """α of points projected radially (in the coordinates scaled by the semi-axes)."""
        s = np.atleast_2d(np.asarray(points, dtype=float)) / np.array([self.a, self.b, self.c])
        s, _ = _unit_rows(s)
        return np.stack((np.arcsin(np.clip(s[:, 2], -1.0, 1.0)), np.arctan2(s[:, 1], s[:, 0])), axis=1)


class SphereChart(EllipsoidChart):
    """MLS's sphere chart of ``radius`` ρ [m]: M = diag(ρ, ρ cos u), K = I/ρ, T = [0, −tan u/ρ]."""

    def __init__(self, radius: float) -> None:
        super().__init__(radius, radius, radius)


@dataclass(frozen=True)
class CylinderChart(ParametricSurface):
    """Side of a cylinder about z: ``c(u, v) = (r cos u, r sin u, v)``, u periodic.

    ``height`` [m] bounds v to [−h/2, h/2] (infinite when None).
    """

    radius: float
    height: float | None = None
    orientation: float = 1.0
    periodic: tuple[bool, bool] = (True, False)

    @property
    def lower(self) -> tuple[float, float]:  # type: ignore[override]
        return (-np.pi, -np.inf if self.height is None else -0.5 * self.height)

    @property
    def upper(self) -> tuple[float, float]:  # type: ignore[override]
        return (np.pi, np.inf if self.height is None else 0.5 * self.height)

    @property
    def size(self) -> float:
        return float(self.radius)

    def derivatives(self, uv: FloatArray) -> tuple[FloatArray, ...]:
        u, v = uv[:, 0], uv[:, 1]
        r, cu_, su = self.radius, np.cos(uv[:, 0]), np.sin(uv[:, 0])
        z, o = np.zeros_like(u), np.ones_like(u)
        p = np.stack((r * cu_, r * su, v), axis=1)
        pu = np.stack((-r * su, r * cu_, z), axis=1)
        pv = np.stack((z, z, o), axis=1)
        puu = np.stack((-r * cu_, -r * su, z), axis=1)
        zero = np.zeros_like(p)
        return p, pu, pv, puu, zero, zero

    def coordinates(self, points: ArrayLike) -> FloatArray:
        """α of points projected radially onto the side (along the outward normal)."""
        q = np.atleast_2d(np.asarray(points, dtype=float))
        return np.stack((np.arctan2(q[:, 1], q[:, 0]), q[:, 2]), axis=1)


@dataclass(frozen=True)
class TorusChart(ParametricSurface):
    """``c(u, v) = ((R + r cos u) cos v, (R + r cos u) sin v, r sin u)``, both periodic.

    ``major`` R and ``minor`` r radii [m], R > r for a regular (ring) torus.
    """

    major: float
    minor: float
    orientation: float = -1.0
    lower: tuple[float, float] = (-np.pi, -np.pi)
    upper: tuple[float, float] = (np.pi, np.pi)
    periodic: tuple[bool, bool] = (True, True)

    @property
    def size(self) -> float:
        return float(self.major + self.minor)

    def derivatives(self, uv: FloatArray) -> tuple[FloatArray, ...]:
        u, v = uv[:, 0], uv[:, 1]
        R, r = self.major, self.minor
        cu_, su, cv_, sv = np.cos(u), np.sin(u), np.cos(v), np.sin(v)
        rho = R + r * cu_
        z = np.zeros_like(u)
        p = np.stack((rho * cv_, rho * sv, r * su), axis=1)
        pu = np.stack((-r * su * cv_, -r * su * sv, r * cu_), axis=1)
        pv = np.stack((-rho * sv, rho * cv_, z), axis=1)
        puu = np.stack((-r * cu_ * cv_, -r * cu_ * sv, -r * su), axis=1)
        puv = np.stack((r * su * sv, -r * su * cv_, z), axis=1)
        pvv = np.stack((-rho * cv_, -rho * sv, z), axis=1)
        return p, pu, pv, puu, puv, pvv

    def coordinates(self, points: ArrayLike) -> FloatArray:
        """α of points projected onto the tube along its normal (towards the core circle)."""
        q = np.atleast_2d(np.asarray(points, dtype=float))
        v = np.arctan2(q[:, 1], q[:, 0])
        return np.stack((np.arctan2(q[:, 2], np.hypot(q[:, 0], q[:, 1]) - self.major), v), axis=1)


@dataclass(frozen=True)
class PlaneChart(ParametricSurface):
    """``c(u, v) = o + u e1 + v e2``; outward normal along e1 × e2. M = [[|e1|, ·], [0, ·]], K = T = 0."""

    origin: tuple[float, float, float] = (0.0, 0.0, 0.0)
    e1: tuple[float, float, float] = (1.0, 0.0, 0.0)
    e2: tuple[float, float, float] = (0.0, 1.0, 0.0)
    lower: tuple[float, float] = (-np.inf, -np.inf)
    upper: tuple[float, float] = (np.inf, np.inf)

    @property
    def size(self) -> float:
        return float(max(np.linalg.norm(self.e1), np.linalg.norm(self.e2)))

    def coordinates(self, points: ArrayLike) -> FloatArray:
        """α of points projected orthogonally onto the plane."""
        q = np.atleast_2d(np.asarray(points, dtype=float)) - np.asarray(self.origin, dtype=float)
        E = np.column_stack((self.e1, self.e2)).astype(float)
        return np.linalg.lstsq(E, q.T, rcond=None)[0].T

    def derivatives(self, uv: FloatArray) -> tuple[FloatArray, ...]:
        o, e1, e2 = (np.asarray(t, dtype=float) for t in (self.origin, self.e1, self.e2))
        n = uv.shape[0]
        p = o + uv[:, :1] * e1 + uv[:, 1:] * e2
        zero = np.zeros((n, 3))
        return p, np.tile(e1, (n, 1)), np.tile(e2, (n, 1)), zero, zero, zero


class _DerivedChart(ParametricSurface):
    """A chart made from another (``base``): its box, orientation and size unless overridden."""

    base: ParametricSurface

    @property
    def orientation(self) -> float:  # type: ignore[override]
        return self.base.orientation

    @property
    def lower(self) -> tuple[float, float]:  # type: ignore[override]
        return self.base.lower

    @property
    def upper(self) -> tuple[float, float]:  # type: ignore[override]
        return self.base.upper

    @property
    def periodic(self) -> tuple[bool, bool]:  # type: ignore[override]
        return self.base.periodic

    @property
    def size(self) -> float:
        return self.base.size


@dataclass(frozen=True)
class MirroredChart(_DerivedChart):
    """``c'(u, v) = c(u, −v)``: the same surface with the opposite orientation of its chart.

    The Gauss frame (x, y, N) changes hand (y' = −y) and, with
    S = diag(1, −1), ``M' = S M S``, ``K' = S K S``, ``T' = −T S`` at
    corresponding points: unchanged on the orthogonal sphere and torus
    charts. MLS's sphere chart, whose frame is left-handed, becomes
    ``ρ(cos u cos v, −cos u sin v, sin u)`` with a right-handed frame and the
    same M, K, T: the chart in which MLS's rolling equations (5.39) hold as
    printed.
    """

    base: ParametricSurface

    @property
    def orientation(self) -> float:  # type: ignore[override]
        return -self.base.orientation

    @property
    def lower(self) -> tuple[float, float]:  # type: ignore[override]
        return (self.base.lower[0], -self.base.upper[1])

    @property
    def upper(self) -> tuple[float, float]:  # type: ignore[override]
        return (self.base.upper[0], -self.base.lower[1])

    def derivatives(self, uv: FloatArray) -> tuple[FloatArray, ...]:
        c, cu, cv, cuu, cuv, cvv = self.base.derivatives(uv * np.array([1.0, -1.0]))
        return c, cu, -cv, cuu, -cuv, cvv

    def coordinates(self, points: ArrayLike) -> FloatArray:
        return self.base.coordinates(points) * np.array([1.0, -1.0])


@dataclass(frozen=True, eq=False)
class PlacedChart(_DerivedChart):
    """A chart moved rigidly: ``c'(α) = R c(α) + t`` (R a proper rotation).

    M, K, T and the chart's orientation are unchanged; points and frames are
    rotated. Used to put a chart's regular region where a contact is (a
    fingertip sphere's chart turned so that the contact is at α = 0, far
    from the poles).
    """

    base: ParametricSurface
    rotation: FloatArray
    translation: tuple[float, float, float] | FloatArray = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        R = np.asarray(self.rotation, dtype=float)
        if R.shape != (3, 3) or not np.allclose(R.T @ R, np.eye(3), atol=ROTATION_ATOL) or np.linalg.det(R) < 0:
            raise ValueError("PlacedChart: expected a proper (3, 3) rotation")
        object.__setattr__(self, "rotation", frozen(R))
        object.__setattr__(self, "translation", frozen(np.asarray(self.translation, dtype=float).reshape(3)))

    def derivatives(self, uv: FloatArray) -> tuple[FloatArray, ...]:
        out = [d @ self.rotation.T for d in self.base.derivatives(uv)]
        out[0] = out[0] + self.translation
        return tuple(out)

    def coordinates(self, points: ArrayLike) -> FloatArray:
        q = np.atleast_2d(np.asarray(points, dtype=float))
        return self.base.coordinates((q - self.translation) @ self.rotation)


def right_handed(chart: ParametricSurface) -> ParametricSurface:
    """``chart`` itself when its Gauss frame (x, y, N) is right-handed, else its mirror ``c(u, −v)``."""
    return chart if chart.orientation > 0 else MirroredChart(chart)


def box_face_chart(extents: ArrayLike, point: ArrayLike) -> PlaneChart:
    """The plane chart of the face of a centred box (full ``extents`` [m]) that ``point`` is on.

    The face is the one the point is nearest to, relative to the half
    extents; its chart is in arclength (M = I), centred on the face, with
    ``e1 × e2`` the outward normal, bounded by the face's edges.
    """
    half = 0.5 * np.asarray(extents, dtype=float)
    q = np.asarray(point, dtype=float).reshape(3)
    axis = int(np.argmax(np.abs(q) / half))
    sign = 1.0 if q[axis] >= 0 else -1.0
    i, j = (axis + 1) % 3, (axis + 2) % 3  # e_i × e_j = e_axis
    e1, e2 = np.zeros(3), np.zeros(3)
    e1[i], e2[j] = 1.0, sign
    origin = np.zeros(3)
    origin[axis] = sign * half[axis]
    return PlaneChart(tuple(origin), tuple(e1), tuple(e2), (-half[i], -half[j]), (half[i], half[j]))


def body_chart(body) -> tuple[str, ParametricSurface] | None:
    """The chart of a smooth primitive body, or None (boxes, meshes).

    Sphere and ellipsoid: MLS's ``(a cos u cos v, b cos u sin v, c sin u)``;
    cylinder: its side, ``(r cos u, r sin u, v)``.
    """
    chart = getattr(body, "chart", None)  # each primitive knows its chart (geometry.primitives)
    return chart() if chart is not None else None


# -- meshes --------------------------------------------------------------------------

def vertex_shape_operators(
    vertices: ArrayLike, faces: ArrayLike, vertex_normals: ArrayLike, face_normals: ArrayLike | None = None
) -> FloatArray:
    """Per-vertex shape operators S_v (n_v, 3, 3) [1/m] of a triangle mesh.

    ``S_v`` is symmetric and tangent at the vertex (``S_v N_v = 0``) with
    ``dN ≈ S_v dp`` for a small tangent step dp, N the outward normal: a convex
    surface has positive principal curvatures (``S = I/ρ`` on a sphere).

    Per face, the second fundamental form in a face frame (u, v) is the least-
    squares solution of ``II [e·u, e·v]ᵀ = [Δn·u, Δn·v]ᵀ`` over the three edges
    e and the differences Δn of their end vertices' normals (Rusinkiewicz 2004);
    each vertex averages the tensors of its faces, weighted by face area, and
    projects the mean onto its own tangent plane.

    Parameters
    ----------
    vertices : (n_v, 3) float [m]
    faces : (n_f, 3) int, wound so that face normals point outward
    vertex_normals : (n_v, 3) float, outward unit normals
    face_normals : (n_f, 3) float, optional (computed from the winding)
    """
    V = np.asarray(vertices, dtype=float)
    F = np.asarray(faces, dtype=np.int64)
    Nv = np.asarray(vertex_normals, dtype=float)
    tri = V[F]  # (f, 3, 3)
    nrm = Nv[F]
    e = np.stack((tri[:, 2] - tri[:, 1], tri[:, 0] - tri[:, 2], tri[:, 1] - tri[:, 0]), axis=1)
    dn = np.stack((nrm[:, 2] - nrm[:, 1], nrm[:, 0] - nrm[:, 2], nrm[:, 1] - nrm[:, 0]), axis=1)
    cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    area2 = np.linalg.norm(cross, axis=1)
    nf = cross / np.where(area2 > 0, area2, 1.0)[:, None] if face_normals is None else np.asarray(face_normals, dtype=float)
    u, _ = _unit_rows(e[:, 0])
    v = np.cross(nf, u)
    eu, ev = _dot(e, u[:, None, :]), _dot(e, v[:, None, :])  # (f, 3)
    du, dv = _dot(dn, u[:, None, :]), _dot(dn, v[:, None, :])
    # unknowns (a, b, c) of II = [[a, b], [b, c]]; rows: a eu + b ev = du, b eu + c ev = dv
    nF = F.shape[0]
    A = np.zeros((nF, 6, 3))
    A[:, 0::2, 0], A[:, 0::2, 1] = eu, ev
    A[:, 1::2, 1], A[:, 1::2, 2] = eu, ev
    rhs = np.empty((nF, 6))
    rhs[:, 0::2], rhs[:, 1::2] = du, dv
    AtA = np.swapaxes(A, 1, 2) @ A
    Atb = np.einsum("fji,fj->fi", A, rhs)
    good = area2 > CHART_SINGULAR_RTOL * max(float(np.max(area2, initial=0.0)), 1e-300)
    sol = np.zeros((nF, 3))
    sol[good] = np.linalg.solve(AtA[good], Atb[good][..., None])[..., 0]
    II = np.stack((np.stack((sol[:, 0], sol[:, 1]), 1), np.stack((sol[:, 1], sol[:, 2]), 1)), 1)
    B = np.stack((u, v), axis=2)  # (f, 3, 2)
    Sf = B @ II @ np.swapaxes(B, 1, 2)
    w = np.where(good, 0.5 * area2, 0.0)
    S = np.zeros((V.shape[0], 3, 3))
    W = np.zeros(V.shape[0])
    for j in range(3):
        np.add.at(S, F[:, j], w[:, None, None] * Sf)
        np.add.at(W, F[:, j], w)
    S /= np.where(W > 0, W, 1.0)[:, None, None]
    P = np.eye(3) - Nv[:, :, None] * Nv[:, None, :]
    S = P @ S @ P
    return 0.5 * (S + np.swapaxes(S, 1, 2))


@dataclass(frozen=True)
class MeshSurfaceGeometry(_FramedPoints):
    """Geometric parameters at n points of a mesh in its local tangent chart.

    Attributes
    ----------
    point : (n, 3) float [m]
    frame : (n, 3, 3) float
        Columns x, y, N (outward, barycentric interpolation of vertex normals);
        right-handed.
    shape : (n, 3, 3) float
        Shape operator S (tangent, symmetric) [1/m].
    curvature : (n, 2, 2) float
        K = [x y]ᵀ S [x y] [1/m]; M = I and T = 0 in this chart.
    """

    point: FloatArray
    frame: FloatArray
    shape: FloatArray
    curvature: FloatArray

    @property
    def metric(self) -> FloatArray:
        return np.broadcast_to(np.eye(2), (self.point.shape[0], 2, 2))

    @property
    def torsion(self) -> FloatArray:
        return np.zeros((self.point.shape[0], 2))


def mesh_surface_geometry(
    vertices: ArrayLike,
    faces: ArrayLike,
    vertex_normals: ArrayLike,
    shape_operators: ArrayLike,
    face_index: ArrayLike,
    points: ArrayLike,
) -> MeshSurfaceGeometry:
    """Interpolated normal and shape operator at ``points`` (n, 3) on faces ``face_index`` (n,)."""
    V = np.asarray(vertices, dtype=float)
    F = np.asarray(faces, dtype=np.int64)[np.asarray(face_index, dtype=np.int64)]
    p = np.atleast_2d(np.asarray(points, dtype=float))
    bary = barycentric(V[F], p)
    Nv = np.asarray(vertex_normals, dtype=float)[F]
    N, _ = _unit_rows(np.einsum("nj,nji->ni", bary, Nv))
    S = np.einsum("nj,njab->nab", bary, np.asarray(shape_operators, dtype=float)[F])
    P = np.eye(3) - N[:, :, None] * N[:, None, :]
    S = P @ S @ P
    S = 0.5 * (S + np.swapaxes(S, 1, 2))
    x, y = contact_tangents(N)  # the contract's tangent rule, so the Gauss frame is the contact frame
    frame = np.stack((x, y, N), axis=2)
    X = frame[:, :, :2]
    K = np.swapaxes(X, 1, 2) @ S @ X
    return MeshSurfaceGeometry(frozen(p), frozen(frame), frozen(S), frozen(K))


def barycentric(triangles: FloatArray, points: FloatArray) -> FloatArray:
    """Barycentric coordinates (n, 3) of points (n, 3) in triangles (n, 3, 3), clipped into the face."""
    a, b, c = triangles[:, 0], triangles[:, 1], triangles[:, 2]
    v0, v1, v2 = b - a, c - a, points - a
    d00, d01, d11 = _dot(v0, v0), _dot(v0, v1), _dot(v1, v1)
    d20, d21 = _dot(v2, v0), _dot(v2, v1)
    den = d00 * d11 - d01 * d01
    den = np.where(np.abs(den) > 0, den, 1.0)
    w1 = (d11 * d20 - d01 * d21) / den
    w2 = (d00 * d21 - d01 * d20) / den
    out = np.clip(np.stack((1.0 - w1 - w2, w1, w2), axis=1), 0.0, 1.0)
    return out / out.sum(axis=1, keepdims=True)


def principal_curvatures(curvature: ArrayLike) -> FloatArray:
    """Eigenvalues (n, 2) of K (n, 2, 2) or of shape operators (n, 3, 3) restricted
    to the tangent plane, ascending [1/m]."""
    K = np.asarray(curvature, dtype=float)
    ev = np.linalg.eigvalsh(K)
    if K.shape[-1] == 3:  # a tangent shape operator has the normal's 0 eigenvalue as well
        idx = np.argsort(np.abs(ev), axis=-1)[..., 1:]
        ev = np.sort(np.take_along_axis(ev, idx, axis=-1), axis=-1)
    return ev
