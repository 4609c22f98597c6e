"""The load a grasp holds with friction in reserve: ``margin_load_scale``.

With a friction safety factor s ∈ (0, 1] (``forces.friction_margin``, 1 when
not given) and the per-contact bound fn_i ≤ F (``forces.max_normal_force``),

.. math::  t^* = \\max t \\;\\text{s.t.}\\; G x = -t\\,w_{ext},\\; x_i \\in FC_i(s\\mu_i),\\; fn_i \\le F

is the largest uniform scale of the external load (gravity and task wrench
together) that the contacts can balance while every contact keeps friction
use ≤ s. t* ≥ 1 means the spec's load is held at that margin; t* = 0 means no
multiple of it is. The normal-force bound makes the set of admissible forces
compact, so t* is finite; without it the feasible scales form a cone ({0} or
[0, ∞)) and the metric is undefined. One exact-cone program (clarabel);
its forces are re-checked in closed form before t* is reported.
"""
from __future__ import annotations

import numpy as np

from graspcli.conic import ConicBuilder, solve_conic
from graspcli.contact.cones import add_primal_cone, cone_depth
from graspcli.tol import CONE_FEAS_TOL, FORCE_ABS_FLOOR, INTERNAL_FORCE_RTOL
from graspcli.wrench.system import WrenchSystem


def margin_load_scale(system: WrenchSystem, friction_margin: float | None, max_normal_force: float | None,
                      evidence: dict | None = None) -> float | None:
    """The largest uniform load scale t* held with friction use ≤ forces.friction_margin and fn ≤ max_normal_force [-].

    None without a load or a normal-force bound, or when unsolved (see the module docstring).

    ``evidence`` (a dict, optional) receives the margin, the bound, the
    program's status and the check of its forces.
    """
    ev = {} if evidence is None else evidence
    s = 1.0 if friction_margin is None else float(friction_margin)
    ev.update(friction_margin=s, max_normal_force=max_normal_force)
    w = system.external_wrench
    if not np.any(w != 0.0):
        ev["status"] = "no external wrench"
        return None
    if max_normal_force is None or not np.isfinite(max_normal_force):
        ev["status"] = "unbounded without forces.max_normal_force"
        return None
    at = system if s == 1.0 else system.friction_scaled(s)
    m, k = at.m, at.k
    b = ConicBuilder()
    b.add_variables(m + 1)
    Gr = at.torque_scaled_grasp_map
    b.equal(np.hstack((Gr, (at.row_scale * w)[:, None])), np.zeros(at.p))
    rows = np.zeros((k, m + 1))
    rows[np.arange(k), at.normal_indices] = -1.0
    b.nonneg(rows, np.full(k, float(max_normal_force)))
    for c, o in zip(at.contacts, at.offsets):
        M = np.zeros((c.dim, m + 1))
        M[:, o : o + c.dim] = np.eye(c.dim)
        add_primal_cone(b, c, M)
    q = np.zeros(m + 1)
    q[m] = -1.0
    sol = solve_conic(b.build(q=q))
    ev["status"] = sol.raw_status
    if sol.status != "solved" or sol.z is None:
        return None
    x, t = sol.z[:m], max(float(sol.z[m]), 0.0)
    scale = max(float(max_normal_force), float(np.linalg.norm(at.row_scale * w)) * t)
    tol = max(FORCE_ABS_FLOOR, CONE_FEAS_TOL * scale)
    depth = min(cone_depth(c, xi) for c, xi in zip(at.contacts, at.blocks(x)))
    residual = float(np.linalg.norm(Gr @ x + t * at.row_scale * w))
    ev.update(min_cone_depth=depth, residual=residual)
    if depth < -tol or residual > max(INTERNAL_FORCE_RTOL * scale, tol):
        ev["status"] = "the solver's forces failed the check"
        return None
    return t
