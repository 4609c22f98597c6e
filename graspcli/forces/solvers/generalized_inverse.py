"""``generalized_inverse``: the internal-force scaling of the parallel hybrid hand paper (seed 004).

The general solution of G x = F is x = G⁺F + λ x_N with x_N in ker G. Taking
x_N the internal force that the force-closure test certifies (strictly inside
every cone, mean normal force 1), the method returns the smallest λ for which
x meets every friction constraint (and every bound and linear limit). Each
contact i admits the interval λ ≥ λ_i (the cone is convex and contains the
ray's direction x_N,i in its interior), found by bisection on the cone depth
of :func:`graspcli.contact.cones.cone_depth`; each linear row a·x ≤ b bounds
λ from one side. The objective value is λ [N], the mean normal force added
to G⁺F.

Limits: this is optimal only along the one line G⁺F + λ x_N, so it is not the
min_normal_sum or min_norm optimum; it needs an interior internal force
(force closure) unless G⁺F itself is admissible (then λ may be negative:
the least squeeze that still holds); its answer depends on x_N.
"""
from __future__ import annotations

import numpy as np

from graspcli.closure import force_closure
from graspcli.contact.cones import cone_depth
from graspcli.forces.certificates import infeasible_solution
from graspcli.forces.program import ForceProgram
from graspcli.forces.solution import ForceSolution
from graspcli.tol import BALANCE_RTOL_GI

METHOD = "generalized_inverse"

#: Bisection steps: halving a bracket 200 times reaches the spacing of doubles.
_BISECTIONS = 200


def contact_threshold(contact, x0: np.ndarray, xn: np.ndarray) -> float:
    """Smallest λ with x0 + λ xn ∈ FC_i (xn strictly inside FC_i); −inf when every λ ≥ some λ works from −∞."""
    def depth(lam: float) -> float:
        return cone_depth(contact, x0 + lam * xn)

    hi = 1.0
    while depth(hi) < 0.0:
        hi *= 2.0
    lo = -1.0
    while depth(lo) >= 0.0:
        lo *= 2.0
        if lo < -1e300:
            return -np.inf
    for _ in range(_BISECTIONS):
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        if depth(mid) >= 0.0:
            hi = mid
        else:
            lo = mid
    return hi


def solve(program: ForceProgram) -> ForceSolution:
    """x = G⁺(−w_ext) + λ x_N with the smallest admissible λ."""
    sysm = program.system
    x0 = program.particular_solution()
    if sysm.residual(x0) > BALANCE_RTOL_GI * max(1.0, float(np.linalg.norm(sysm.external_wrench))):
        return infeasible_solution(program, METHOD, why="G x = −w_ext has no solution")
    fc = force_closure(sysm)
    if fc.internal_force is None:
        return ForceSolution(program.objective, METHOD, "failed",
                             message="internal_scaling needs an internal force strictly inside every cone (a force-closure grasp)")
    xn = fc.internal_force / float(np.mean(fc.internal_force[sysm.normal_indices]))
    lams = [contact_threshold(c, a, b) for c, a, b in zip(sysm.contacts, sysm.blocks(x0), sysm.blocks(xn))]
    lo, binding = max(zip(lams, range(sysm.k)))
    hi = np.inf
    binding_name = f"contact{binding} friction"
    rows = []
    idx = sysm.normal_indices
    for i in range(sysm.k):
        if np.isfinite(program.fn_max[i]):
            rows.append((np.eye(sysm.m)[idx[i]], program.fn_max[i], f"contact{i}.fn <= {program.fn_max[i]:g}"))
        if program.fn_min[i] > 0:
            rows.append((-np.eye(sysm.m)[idx[i]], -program.fn_min[i], f"contact{i}.fn >= {program.fn_min[i]:g}"))
    if program.ineq_A is not None:
        labels = program.ineq_labels or tuple(f"limit{j}" for j in range(program.ineq_A.shape[0]))
        rows.extend(zip(program.ineq_A, program.ineq_b, labels))
    for a, b, label in rows:
        slope, room = float(a @ xn), float(b - a @ x0)
        if slope > 0:
            hi = min(hi, room / slope)
        elif slope < 0 and room / slope > lo:
            lo, binding_name = room / slope, label
        elif slope == 0 and room < 0:
            hi = -np.inf
    if not lo <= hi:
        sol = infeasible_solution(program, METHOD, why="no multiple of the internal force meets every bound and limit")
        if sol.status == "infeasible":
            return sol
        return ForceSolution(program.objective, METHOD, "failed", message=sol.message)
    x = x0 + lo * xn
    extra = {"lambda": float(lo), "internal_force": xn.tolist(), "particular_solution": x0.tolist(), "binding": binding_name}
    return ForceSolution(program.objective, METHOD, "optimal", value=program.value(x), x=x,
                         residual=sysm.residual(x), extra=extra)
