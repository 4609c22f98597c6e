"""The critical friction coefficient μ*: the least uniform μ at which a grasp is force closure.

Every frictional contact's μ is replaced by one value μ (a soft contact keeps
its ratio r_i = μt_i/μ_i, so μt_i = r_i μ); frictionless contacts stay as they
are. Force closure is monotone in μ (the cones grow with it), so

.. math::  \\mu^* = \\inf\\{\\mu \\ge 0 : (G, FC(\\mu)) \\text{ is force closure}\\}

is well defined, and the grasp is force closure at every μ > μ* and at none
below (GraspNet-1Billion labels grasps with μ* on a 0.1 grid).

Method (certified bracketing). G does not depend on μ, so a rank-deficient G
has no μ* (null, with the rank as the reason). Otherwise each step proves a
bound in closed form from a solver's point, never from the solver's verdict:

- an internal force x (G x = 0 after projecting the solver's point onto the
  null space of G, every fn > 0) is strictly inside FC(μ) for every
  μ > max_i μ_i(x), with μ_i(x) the contact's critical friction
  (:func:`graspcli.contact.cones.critical_friction`): an upper bound μ* ≤ max_i μ_i(x);
- a separating wrench v (G_iᵀv ∈ FC_i(μ)* for all i) refutes closure at every
  μ ≤ min_i μ_i*(v), the contacts' dual critical friction
  (:func:`graspcli.contact.cones.dual_critical_friction`): a lower bound.

The first upper bound comes from the internal force of the limit μ → ∞ (the
cones become the half-spaces fn ≥ 0: a linear program; when it has no
internal force with every fn > 0, no μ suffices). Then the bracket [lo, hi]
is queried at its midpoint with the exact-cone margin program of
:mod:`graspcli.closure.force_closure` (or its dual, the separation program)
until hi − lo ≤ :data:`~graspcli.tol.MIN_FRICTION_TOL`; the bounds a query
proves are usually much tighter than the query itself, so few steps are
needed. The metric reports hi (the grasp is certified force closure at every
μ > hi), with the bracket and both certificates as evidence.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from graspcli.closure.force_closure import margin_program, separation_program
from graspcli.conic import ConicBuilder, solve_conic
from graspcli.contact.cones import critical_friction, dual_critical_friction
from graspcli.tol import MIN_FRICTION_MAX_STEPS, MIN_FRICTION_TOL, RANK_RTOL
from graspcli.typed import FloatArray
from graspcli.wrench.system import WrenchSystem


@dataclass(frozen=True)
class FrictionBracket:
    """μ* of a grasp with its proof.

    Attributes
    ----------
    value : float or None
        The reported μ* (= ``upper``, or 0 when ``upper`` is within the tolerance
        of 0) [-]; None when no μ makes the grasp force closure.
    lower, upper : float or None
        Certified bracket lower ≤ μ* ≤ upper [-] (None when undefined).
    converged : bool
        ``upper − lower ≤ MIN_FRICTION_TOL``.
    steps : int
        Exact-cone programs solved after the μ → ∞ program.
    reason : str
        Why ``value`` is None, or why the bracket did not close.
    internal_force : (m,) float or None
        Proves ``upper``: G x = 0 and x strictly inside FC(μ) for every μ > upper.
    separating_wrench : (p,) float or None
        Proves ``lower``: v·G_i x_i ≥ 0 for every x_i in FC_i(lower).
    """

    value: float | None
    lower: float | None
    upper: float | None
    converged: bool
    steps: int
    reason: str = ""
    internal_force: FloatArray | None = None
    separating_wrench: FloatArray | None = None

    def evidence(self) -> dict:
        """The report's ``quality_details.min_friction`` block."""
        out: dict = {"lower": self.lower, "upper": self.upper, "converged": self.converged,
                     "tolerance": MIN_FRICTION_TOL, "steps": self.steps}
        if self.reason:
            out["reason"] = self.reason
        return out


def system_at_friction(system: WrenchSystem, mu: float) -> WrenchSystem:
    """``system`` with every frictional contact's μ replaced by ``mu`` (soft contacts keep μt/μ)."""
    return system.with_contacts(tuple(c.with_friction(mu) for c in system.contacts))


def _null_projected(system: WrenchSystem, x: FloatArray) -> FloatArray:
    """x minus its least-squares component outside the null space of G: G x = 0 to rounding."""
    Gr = system.torque_scaled_grasp_map
    dx, *_ = np.linalg.lstsq(Gr, Gr @ x, rcond=None)
    return x - dx


def _upper_bound(system: WrenchSystem, x: FloatArray) -> float:
    """max_i μ_i(x) of a null-space point x: closure holds at every larger μ (inf if some fn ≤ 0)."""
    o = system.offsets
    worst = 0.0
    for i, c in enumerate(system.contacts):
        xi = x[o[i] : o[i + 1]]
        if xi[c.normal_index] <= 0.0:
            return math.inf
        worst = max(worst, critical_friction(c, xi))
    return worst


def _lower_bound(system: WrenchSystem, v: FloatArray) -> float:
    """min_i μ_i*(G_iᵀ v): v separates at every μ up to this (-inf when v separates at none)."""
    G = system.grasp_map
    o = system.offsets
    return min(dual_critical_friction(c, G[:, o[i] : o[i + 1]].T @ v) for i, c in enumerate(system.contacts))


def _unbounded_friction_force(system: WrenchSystem) -> tuple[float, FloatArray | None]:
    """max t s.t. G x = 0, Σ fn = k, fn_i ≥ t (the μ → ∞ cones): (t*, x) or (0, None) when infeasible."""
    m, k = system.m, system.k
    b = ConicBuilder()
    b.add_variables(m + 1)
    Gr = system.torque_scaled_grasp_map
    b.equal(np.hstack((Gr, np.zeros((system.p, 1)))), np.zeros(system.p))
    b.equal(np.concatenate((system.axis, [0.0]))[None, :], np.array([float(k)]))
    rows = np.zeros((k, m + 1))
    rows[np.arange(k), system.normal_indices] = 1.0
    rows[:, m] = -1.0
    b.nonneg(rows, np.zeros(k))
    q = np.zeros(m + 1)
    q[m] = -1.0
    sol = solve_conic(b.build(q=q))
    if sol.status != "solved" or sol.z is None:
        return 0.0, None
    return float(sol.z[m]), sol.z[:m].copy()


def _margin_point(system: WrenchSystem) -> FloatArray | None:
    """The exact-cone margin program's internal force (:func:`graspcli.closure.force_closure.margin_program`), if t > 0."""
    m = system.m
    sol = solve_conic(margin_program(system))
    if sol.status == "solved" and sol.z is not None and sol.z[m] > 0.0:
        return sol.z[:m].copy()
    return None


def _separating_wrench(system: WrenchSystem) -> FloatArray | None:
    """The separation program's wrench (:func:`graspcli.closure.force_closure.separation_program`), unit norm."""
    p = system.p
    sol = solve_conic(separation_program(system))
    if sol.status != "solved" or sol.z is None:
        return None
    v = system.row_scale * sol.z[:p]
    n = float(np.linalg.norm(v))
    return v / n if n > 0 else None


def critical_friction_bracket(system: WrenchSystem) -> FrictionBracket:
    """μ* of ``system``'s contacts (the external wrench plays no part), certified.

    Never raises on a degenerate grasp: no μ* is a ``value`` of None with its reason.
    """
    sv = np.linalg.svd(system.scaled_grasp_map, compute_uv=False)
    smax = float(sv[0]) if sv.size and sv[0] > 0 else 1.0
    rank = int(np.sum(sv > RANK_RTOL * smax))
    if rank < system.p:
        return FrictionBracket(None, None, None, False, 0,
                               f"rank G = {rank} < {system.p}: no friction coefficient makes the grasp force closure")
    if not any(c.model.has_friction for c in system.contacts):
        x = _margin_point(system)
        if x is None:
            return FrictionBracket(None, None, None, False, 1, "frictionless contacts that are not force closure")
        return FrictionBracket(0.0, 0.0, 0.0, True, 1, internal_force=x)
    t_inf, x_inf = _unbounded_friction_force(system)
    if x_inf is None or not t_inf > 0.0:
        return FrictionBracket(None, None, None, False, 0,
                               "no internal force presses on every contact: no friction coefficient makes the grasp "
                               "force closure")
    x_best = _null_projected(system, x_inf)
    hi = _upper_bound(system, x_best)
    if not math.isfinite(hi):  # the projection cannot lose a margin t* > 0 unless G is ill-conditioned
        return FrictionBracket(None, None, None, False, 0, "the internal force of the μ → ∞ cones did not survive "
                                                            "projection onto the null space of G")
    lo, v_best, steps = 0.0, None, 0
    while hi - lo > MIN_FRICTION_TOL and steps < MIN_FRICTION_MAX_STEPS:
        mu = 0.5 * (lo + hi)
        at = system_at_friction(system, mu)
        steps += 1
        x = _margin_point(at)
        progress = False
        if x is not None:
            x = _null_projected(system, x)
            ub = _upper_bound(system, x)
            if ub < hi:
                hi, x_best, progress = ub, x, True
        if not progress:
            v = _separating_wrench(at)
            if v is not None:
                lb = min(_lower_bound(system, v), hi)  # the bound depends on the ratios μt/μ only
                if lb > lo:
                    lo, v_best, progress = lb, v, True
        if not progress:
            break
    converged = hi - lo <= MIN_FRICTION_TOL
    reason = "" if converged else (f"the bracket stopped at width {hi - lo:.3g} (no further certificate at "
                                   f"μ = {0.5 * (lo + hi):.12g})")
    # an upper end within the tolerance of 0 is rounding of an internal force that needs no friction: μ* = 0
    value = float(hi) if hi > MIN_FRICTION_TOL else 0.0
    return FrictionBracket(value, float(lo), float(hi), converged, steps, reason, x_best, v_best)


def min_friction(ctx) -> float | None:
    """The critical friction coefficient μ*, the least uniform μ at which the grasp is force closure [-]; lower is better.

    None, with the reason in the evidence, when no μ suffices."""
    br = critical_friction_bracket(ctx.system)
    ctx.evidence()["min_friction"] = br.evidence()
    return br.value
