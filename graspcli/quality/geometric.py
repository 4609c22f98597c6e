"""Geometric measures on the contact positions and normals (Roa & Suárez 2015, §3.2).

Cheap and force-model free: meant for ranking many sampled grasps before
the wrench-space measures are computed on the best ones. Lengths in [m],
areas in [m²], angles in [rad]; all are invariant under rigid motions of
the whole grasp.
"""
from __future__ import annotations

import numpy as np

from graspcli.typed import FloatArray
from graspcli.wrench.system import WrenchSystem


def _positions(system: WrenchSystem) -> FloatArray:
    return np.array([c.position for c in system.contacts])


def _polygon_area_2d(q: FloatArray) -> float:
    """Area of the convex hull of (n, 2) points (0 when fewer than 3 or collinear)."""
    if q.shape[0] < 3:
        return 0.0
    from scipy.spatial import ConvexHull, QhullError

    try:
        return float(ConvexHull(q).volume)  # a 2-D hull's "volume" is its area
    except QhullError:
        return 0.0


def contact_area(system: WrenchSystem) -> float:
    """Area of the contact polygon [m²] (Roa & Suárez 2015; larger is better).

    Three contacts: the triangle's area ½‖(p2 − p1) × (p3 − p1)‖. More: the
    area of the convex hull of the contacts projected onto their best-fit
    plane (the two leading principal directions). Planar grasps: the hull
    of the contact points in the plane. Fewer than three contacts: 0.
    """
    P = _positions(system)
    k = P.shape[0]
    if k < 3:
        return 0.0
    if system.planar:
        return _polygon_area_2d(P)
    if k == 3:
        return float(0.5 * np.linalg.norm(np.cross(P[1] - P[0], P[2] - P[0])))
    C = P - P.mean(axis=0)
    _, _, Vt = np.linalg.svd(C, full_matrices=False)
    return _polygon_area_2d(C @ Vt[:2].T)


def centroid_distance(system: WrenchSystem) -> float:
    """Distance from the contacts' centroid to the torque reference point (the COM) [m].

    Roa & Suárez 2015: a grasp centred on the mass suffers less from gravity
    and inertial torques (smaller is better).
    """
    return float(np.linalg.norm(_positions(system).mean(axis=0) - system.reference_point))


def max_normal_angle(system: WrenchSystem) -> float:
    """Largest angle between a contact's inward normal and the line to the contacts' centroid [rad].

    0 when every finger pushes straight at the centroid of the grasp (the
    antipodal ideal); π/2 or more for a finger that pushes past it. A
    contact at the centroid itself contributes 0 (it has no line to it).
    Smaller is better.
    """
    P = _positions(system)
    c = P.mean(axis=0)
    worst = 0.0
    for contact, p in zip(system.contacts, P):
        d = c - p
        nd = float(np.linalg.norm(d))
        if nd == 0.0:
            continue
        cosang = float(np.clip(contact.normal @ d / nd, -1.0, 1.0))
        worst = max(worst, float(np.arccos(cosang)))
    return worst
