"""How far a given contact normal is from the surface's inward normal.

A contact normal points **into** the object (contract §1). At a point of a
smooth surface the inward normal is unique; at an edge or a corner (a box's,
a cylinder's rim, a mesh's feature edge) every direction between the faces'
inward normals is one. :func:`inward_normal_deviation` measures each given
normal against the *candidate* inward normals at the surface point nearest
its contact: the inward normals of the faces within ``feature_tol`` of it and,
when there are several, their normalised mean (the bisector at an edge, the
diagonal at a box corner, the pseudo-normal of a mesh vertex). The deviation
is the smallest angle to a candidate; an outward normal on a face is π off.

Primitives are answered in closed form, meshes from the faces near the point
(trimesh's proximity queries). Arrays in, arrays out, all in the body frame.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from graspcli.geometry.mesh import MeshBody
from graspcli.geometry.primitives import Box, Cylinder, Ellipsoid, Sphere
from graspcli.tol import NORMAL_DECIMALS
from graspcli.typed import ArrayLike, FloatArray


def _unit(v: FloatArray) -> FloatArray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 0, n, 1.0)


def _closest_candidate(normal: FloatArray, candidates: list[FloatArray]) -> tuple[float, FloatArray]:
    """Smallest angle [rad] from the unit ``normal`` to the unit candidates and their mean, and that candidate."""
    C = np.unique(np.round(np.asarray(candidates, dtype=float), NORMAL_DECIMALS), axis=0)
    if C.shape[0] > 1:
        mean = C.sum(axis=0)
        if np.linalg.norm(mean) > 0:
            C = np.vstack((C, _unit(mean)))
    cos = C @ normal
    j = int(np.argmax(cos))
    c = C[j]
    sin = abs(c[0] * normal[1] - c[1] * normal[0]) if c.size == 2 else np.linalg.norm(np.cross(c, normal))
    return float(np.arctan2(sin, cos[j])), c  # atan2: exact near 0° and 180°, where arccos loses digits


def _box_candidates(box: Box, p: FloatArray, tol: float) -> list[FloatArray]:
    h = box.half
    active = np.flatnonzero(np.abs(np.abs(p) - h) <= tol)
    if active.size == 0:  # no face within tol: the nearest one
        _, out = box.closest_points(p[None])
        return [-out[0]]
    out = []
    for a in active:
        n = np.zeros(box.dim)
        n[a] = -1.0 if p[a] >= 0 else 1.0
        out.append(n)
    return out


def _box_candidate_list(box: Box, half: list[float], p: list[float], tol: float) -> list[list[float]]:
    """:func:`_box_candidates` in scalar arithmetic, as lists: the same tests on the same floats, the same candidates.

    ``half`` is ``box.half`` as floats.
    Each candidate is an exact ±1 axis; a point near no face takes the
    array path's nearest face.
    """
    out = []
    for a, (x, h) in enumerate(zip(p, half)):
        if abs(abs(x) - h) <= tol:
            n = [0.0] * len(p)
            n[a] = -1.0 if x >= 0 else 1.0
            out.append(n)
    if not out:
        out = [c.tolist() for c in _box_candidates(box, np.asarray(p, dtype=float), tol)]
    return out


def _cylinder_candidates(cyl: Cylinder, p: FloatArray, tol: float) -> list[FloatArray]:
    r, hz = cyl.radius, 0.5 * cyl.height
    rho = float(np.hypot(p[0], p[1]))
    out = []
    if abs(rho - r) <= tol and abs(p[2]) <= hz + tol and rho > 0:
        out.append(np.array([-p[0] / rho, -p[1] / rho, 0.0]))
    if rho <= r + tol:
        if abs(p[2] - hz) <= tol:
            out.append(np.array([0.0, 0.0, -1.0]))
        if abs(p[2] + hz) <= tol:
            out.append(np.array([0.0, 0.0, 1.0]))
    if not out:
        _, n = cyl.closest_points(p[None])
        out.append(-n[0])
    return out


def _mesh_candidates(body: MeshBody, points: FloatArray, tol: float) -> list[list[FloatArray]]:
    import trimesh

    m = body.mesh
    inward = body.inward_face_normals
    _, dist, face = trimesh.proximity.closest_point(m, points)
    near = trimesh.proximity.nearby_faces(m, points)
    tris = np.asarray(m.triangles, dtype=float)
    out = []
    for i, p in enumerate(points):
        cand = np.unique(np.append(np.asarray(near[i], dtype=np.int64), face[i]))
        q = trimesh.triangles.closest_point(tris[cand], np.repeat(p[None], cand.size, axis=0))
        d = np.linalg.norm(q - p, axis=1)
        keep = cand[d <= dist[i] + tol]
        out.append([inward[f] for f in keep if np.linalg.norm(inward[f]) > 0] or [inward[face[i]]])
    return out


def inward_normal_candidates(body: Any, points: ArrayLike, feature_tol: float) -> list[list[FloatArray]] | None:
    """Per point, the inward unit normals of the surface features within ``feature_tol`` [m] of it.

    None for a body this module does not know (no check is made then).
    """
    P = np.atleast_2d(np.asarray(points, dtype=float))
    if isinstance(body, MeshBody):
        return _mesh_candidates(body, P, feature_tol)
    if isinstance(body, Box):
        return [_box_candidates(body, p, feature_tol) for p in P]
    if isinstance(body, Cylinder):
        return [_cylinder_candidates(body, p, feature_tol) for p in P]
    if isinstance(body, (Sphere, Ellipsoid)):
        _, out = body.closest_points(P)
        return [[-n] for n in out]
    return None


def inward_normal_candidate_lists(body: Any, points: list[list[float]], feature_tol: float) -> list[list[list[float]]] | None:
    """:func:`inward_normal_candidates` as lists of floats (the same numbers), a box's in scalar arithmetic.

    For a screen that works in scalars (:func:`graspcli.spec.meshes._within`):
    a box, the common primitive, then costs no array per point.
    """
    if isinstance(body, Box):
        half = body.half.tolist()
        return [_box_candidate_list(body, half, p, feature_tol) for p in points]
    found = inward_normal_candidates(body, points, feature_tol)
    return None if found is None else [[np.asarray(c, dtype=float).tolist() for c in cs] for cs in found]


def inward_normal_deviation(body: Any, points: ArrayLike, normals: ArrayLike, feature_tol: float) -> tuple[FloatArray, FloatArray] | None:
    """Angle [rad] between each contact normal and the surface's inward normal near its point.

    Parameters
    ----------
    points : (n, d) float
        Contact positions, on (or within ``feature_tol`` of) the surface [m].
    normals : (n, d) float
        Contact normals (normalised here) [-].
    feature_tol : float
        Faces this close to a point count as meeting there [m] (the spec's
        surface tolerance): a point on an edge has both faces' normals.

    Returns
    -------
    (angles (n,) [rad], nearest (n, d) inward normals), or None for an unknown body.
    ``nearest`` is the candidate closest to each given normal (for messages).
    """
    cands = inward_normal_candidates(body, points, feature_tol)
    if cands is None:
        return None
    N = _unit(np.atleast_2d(np.asarray(normals, dtype=float)))
    angles = np.empty(len(cands))
    nearest = np.empty_like(N)
    for i, (n, c) in enumerate(zip(N, cands)):
        angles[i], nearest[i] = _closest_candidate(n, c)
    return angles, nearest
