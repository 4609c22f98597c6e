"""Wrench-space measures on linearised cones (Ferrari & Canny 1992).

The L1 grasp wrench space is the convex hull of the primitive wrenches: for
every contact, the wrench of each unit-normal cone edge (tips on the true
cone boundary) plus, for soft contacts, the pure-torsion primitives
(contract §4). Torques are divided by λ, so every wrench is in N per N.
"""
from __future__ import annotations

import numpy as np

from graspcli.contact.cones import primitive_forces
from graspcli.typed import FloatArray
from graspcli.wrench.system import WrenchSystem, contact_grasp_map

#: An origin closer than this to a hull facet (N per N) is on the boundary:
#: qhull's facet offsets are accurate to ~1e-13 for unit-scale points.
HULL_INTERIOR_TOL = 1e-12


def primitive_wrenches(system: WrenchSystem, edges: int) -> FloatArray:
    """(N, p) λ-scaled primitive wrenches of all contacts, contact by contact."""
    out = []
    for c in system.contacts:
        Gi = system.row_scale[:, None] * contact_grasp_map(c, system.reference_point)
        out.append(primitive_forces(c, edges) @ Gi.T)
    return np.vstack(out)


def _hull(points: FloatArray):
    """qhull's convex hull, or None when the points do not span the space."""
    from scipy.spatial import ConvexHull, QhullError

    if points.shape[0] <= points.shape[1]:
        return None
    centred = points - points.mean(axis=0)
    if np.linalg.matrix_rank(centred, tol=1e-10 * max(1.0, np.abs(centred).max())) < points.shape[1]:
        return None
    try:
        return ConvexHull(points)
    except QhullError:
        return None


def epsilon_l1(system: WrenchSystem, edges: int = 8) -> float:
    """Ferrari–Canny ε over the L1 wrench space [N per N].

    .. math:: \\varepsilon = \\min_{\\text{facets } f} d(0, f) \\text{ if } 0 \\in
              \\operatorname{int} \\operatorname{conv}(W), \\text{ else } 0

    The largest ball around the origin inside the hull: the smallest wrench
    (λ-scaled) that can break the grasp per unit total normal force.
    """
    hull = _hull(primitive_wrenches(system, edges))
    if hull is None:
        return 0.0
    dist = -hull.equations[:, -1]  # unit facet normals: offset = −distance
    d = float(dist.min())
    return d if d > HULL_INTERIOR_TOL else 0.0


def volume_l1(system: WrenchSystem, edges: int = 8) -> float:
    """Volume of the L1 grasp wrench space [(N per N)^p]; 0 when it is flat."""
    hull = _hull(primitive_wrenches(system, edges))
    return 0.0 if hull is None else float(hull.volume)
