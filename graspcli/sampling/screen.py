"""A fast, exact-where-it-decides force-closure screen for many candidate grasps.

``closure_screen(system)`` answers ``False`` when the λ-scaled grasp map is
rank deficient (no internal force can resist every wrench: MLS Property 3),
``True`` when two friction contacts with torsion (soft or soft-linear) have the
line between them strictly inside both cones by :data:`~graspcli.tol.SCREEN_MARGIN`
and G has full rank (MLS Theorem 5.7: the internal force along that line is
then strictly inside FC), and ``None`` otherwise, in which case the caller runs
:func:`graspcli.closure.force_closure`. A ``True`` or ``False`` here is one
that the conic test also reaches; kept grasps are re-decided by it anyway,
with certificates.
"""
from __future__ import annotations

import numpy as np

from graspcli.tol import RANK_RTOL, SCREEN_MARGIN
from graspcli.wrench.system import WrenchSystem


def line_internal_force_depth(system: WrenchSystem) -> float:
    """Cone depth of the internal force along the line p1 → p2 of a two-contact grasp.

    With f_1 = s d, f_2 = −s d (d the unit line direction) and Σ fn = 2, the
    value is min_i fn_i (1 − tan θ_i/μ_i), θ_i the angle between the line and
    the i-th normal; negative when the line leaves a cone.
    """
    c1, c2 = system.contacts
    d = c2.position - c1.position
    length = float(np.linalg.norm(d))
    if length == 0.0:
        return -np.inf
    d = d / length
    cos1, cos2 = float(c1.normal @ d), float(-c2.normal @ d)
    if cos1 <= 0.0 or cos2 <= 0.0:
        return -np.inf
    fn = 2.0 * np.array([cos1, cos2]) / (cos1 + cos2)
    tan = np.sqrt(np.maximum(1.0 - np.array([cos1, cos2]) ** 2, 0.0)) / np.array([cos1, cos2])
    mu = np.array([c1.mu, c2.mu])
    return float(np.min(fn * (1.0 - tan / mu)))


def closure_screen(system: WrenchSystem) -> bool | None:
    """True / False where decided without a conic program, else None."""
    sv = np.linalg.svd(system.scaled_grasp_map, compute_uv=False)
    full = np.zeros(system.p)
    full[: sv.size] = sv
    if full[0] <= 0 or np.sum(full > RANK_RTOL * full[0]) < system.p:
        return False
    if system.k == 2 and not system.planar and all(c.model.has_torsion for c in system.contacts):
        if line_internal_force_depth(system) > SCREEN_MARGIN:
            return True
    return None
