"""Support polygons and the static stability margin of a stance.

Static stability margin (McGhee & Frank, "On the stability properties of
quadruped creeping gaits", Math. Biosci. 1968): project the feet and the
centre of mass along gravity onto a plane perpendicular to it; the support
polygon is the convex hull of the projected feet; the margin is the distance
from the projected COM to the polygon's boundary, positive inside, negative
outside [m]. With the feet on a line (or one foot) the polygon has no
interior and the margin is minus the distance to that segment (≤ 0). Planar
stances project onto the ground line and the polygon is an interval.

The margin is purely geometric: it ignores friction, the task wrench and
bounds. Whether the robot can actually stand is the force program's verdict.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from graspcli.contact.frames import contact_frame, planar_contact_frame, unit
from graspcli.tol import COLLINEAR_RTOL, ZERO_NORMAL
from graspcli.typed import ArrayLike, FloatArray, frozen


@dataclass(frozen=True)
class SupportPolygon:
    """The support polygon of a stance and the COM's margin to it.

    Attributes
    ----------
    vertices : tuple of int
        Feet on the hull, counter-clockwise seen against gravity (planar: the
        two ends of the interval), starting from the lowest index.
    margin : float
        Static stability margin [m]: > 0 inside, < 0 outside.
    basis : (d, d-1) float
        Orthonormal basis of the plane perpendicular to gravity [-].
    com_projection : (d-1,) float
        Projected COM in that basis [m].
    projected_feet : (k, d-1) float
        Projected feet in that basis [m].
    """

    vertices: tuple[int, ...]
    margin: float
    basis: FloatArray
    com_projection: FloatArray
    projected_feet: FloatArray

    @property
    def has_interior(self) -> bool:
        return len(self.vertices) >= (3 if self.basis.shape[1] == 2 else 2)


def has_gravity(gravity: ArrayLike) -> bool:
    """Whether ``gravity`` gives a direction (the rule of :func:`ground_basis`): not zero to ZERO_NORMAL, finite.

    A stance without one has no support polygon and no static stability margin; the analysis and
    its picture both ask this, so they never disagree on a tiny gravity.
    """
    x = np.asarray(gravity, dtype=float).ravel()
    n = math.sqrt(x.dot(x))
    return math.isfinite(n) and n > ZERO_NORMAL


def ground_basis(gravity: ArrayLike) -> FloatArray:
    """(d, d−1) orthonormal basis of the plane perpendicular to gravity (the contract's frame rule)."""
    g = np.asarray(gravity, dtype=float)
    up = -unit(g)
    if g.size == 2:
        return planar_contact_frame(up)[:, :1]
    return contact_frame(up)[:, :2]


def _cross(o: FloatArray, a: FloatArray, b: FloatArray) -> float:
    return float((a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]))


def convex_hull_2d(points: ArrayLike, tol: float = 0.0) -> list[int]:
    """Indices of the convex hull of (n, 2) points, counter-clockwise (Andrew's monotone chain).

    Points within ``tol`` [m²] of a turn (collinear, duplicates) are dropped,
    so a segment gives its two ends and a single point its index.
    """
    P = np.asarray(points, dtype=float)
    order = sorted(range(len(P)), key=lambda i: (P[i, 0], P[i, 1], i))
    uniq: list[int] = []
    for i in order:
        if not uniq or np.linalg.norm(P[i] - P[uniq[-1]]) > np.sqrt(tol):
            uniq.append(i)
    if len(uniq) <= 2:
        return uniq

    def chain(idx: list[int]) -> list[int]:
        out: list[int] = []
        for i in idx:
            while len(out) >= 2 and _cross(P[out[-2]], P[out[-1]], P[i]) <= tol:
                out.pop()
            out.append(i)
        return out

    lower, upper = chain(uniq), chain(uniq[::-1])
    hull = lower[:-1] + upper[:-1]
    return hull if len(hull) >= 2 else uniq[:1] + uniq[-1:]


def _segment_distance(q: FloatArray, a: FloatArray, b: FloatArray) -> float:
    ab = b - a
    L2 = float(ab @ ab)
    s = 0.0 if L2 == 0.0 else min(max(float((q - a) @ ab) / L2, 0.0), 1.0)
    return float(np.linalg.norm(q - (a + s * ab)))


def polygon_margin(q: ArrayLike, polygon: ArrayLike) -> float:
    """Signed distance of q (2,) to a convex counter-clockwise polygon (v, 2): > 0 inside [m].

    Two vertices make a segment and one a point; both give −distance (≤ 0).
    """
    q = np.asarray(q, dtype=float)
    V = np.asarray(polygon, dtype=float)
    if len(V) == 1:
        return -float(np.linalg.norm(q - V[0]))
    if len(V) == 2:
        return -_segment_distance(q, V[0], V[1])
    edges = [(V[i], V[(i + 1) % len(V)]) for i in range(len(V))]
    inward = [_cross(a, b, q) / float(np.linalg.norm(b - a)) for a, b in edges]
    if min(inward) >= 0.0:
        return float(min(inward))
    return -min(_segment_distance(q, a, b) for a, b in edges)


def support_polygon(feet: ArrayLike, com: ArrayLike, gravity: ArrayLike) -> SupportPolygon:
    """The support polygon of feet (k, d) and the static stability margin of ``com`` (d,).

    Raises
    ------
    ValueError
        Zero gravity (no direction to project along).
    """
    F = np.atleast_2d(np.asarray(feet, dtype=float))
    c = np.asarray(com, dtype=float)
    B = ground_basis(gravity)
    Pf = F @ B
    pc = c @ B
    if B.shape[1] == 1:
        s = Pf[:, 0]
        lo, hi = int(np.argmin(s)), int(np.argmax(s))
        verts = (lo,) if s[hi] - s[lo] <= 0.0 else (lo, hi)
        margin = float(min(pc[0] - s[lo], s[hi] - pc[0]))
    else:
        extent = float(np.linalg.norm(np.ptp(Pf, axis=0))) if len(Pf) > 1 else 0.0
        hull = convex_hull_2d(Pf, COLLINEAR_RTOL * extent**2)
        start = hull.index(min(hull))
        hull = hull[start:] + hull[:start]
        verts = tuple(int(i) for i in hull)
        margin = polygon_margin(pc, Pf[hull])
    return SupportPolygon(verts, margin, frozen(B), frozen(pc), frozen(Pf))
