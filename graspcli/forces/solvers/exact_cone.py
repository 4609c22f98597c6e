"""The exact-cone formulation of force programs (SOCP / QP / exponential cone), solved by the conic adapter.

Method ``clarabel``: the friction cones are kept exact (no linearisation)
and the program goes to :func:`graspcli.conic.solve_conic`.
``analytic_center`` is solved here too, independently of the LMI kernels:
log det P_i = 2 log r_i with ‖(s_i, r_i)‖ ≤ u_i (a second-order cone, since
det P_i = u_i² − ‖s_i‖²) and τ ≤ log r as an exponential cone.

Optimal points are polished onto ``G x = −w_ext``
(:func:`graspcli.forces.certificates.polish`); infeasible programs get a
verified Farkas certificate (:func:`graspcli.forces.certificates.infeasible_solution`).
"""
from __future__ import annotations

import numpy as np

from graspcli.conic import ConicBuilder, solve_conic
from graspcli.forces.certificates import admissible, force_bounds, infeasible_solution, min_depth, polish
from graspcli.forces.lmi.model import build_lmi_model
from graspcli.forces.program import ForceProgram
from graspcli.forces.solution import ForceSolution, zero_solution
from graspcli.tol import SOLVER_RETRY_TOLS
from graspcli.contact.cones import add_primal_cone

METHOD = "clarabel"

#: Objectives this formulation solves.
OBJECTIVES = ("min_normal_sum", "min_max_normal", "min_norm", "analytic_center")


def build_conic(program: ForceProgram):
    """The clarabel-form conic program of a force program; returns (program, m)."""
    sysm = program.system
    m, k = sysm.m, sysm.k
    b = ConicBuilder()
    b.add_variables(m)
    s_col = b.add_variables(1) if program.objective == "min_max_normal" else None
    Gr = sysm.torque_scaled_grasp_map
    b.equal(Gr, sysm.row_scale * program.target)
    for c, o in zip(sysm.contacts, sysm.offsets):
        M = np.zeros((c.dim, m))
        M[:, o : o + c.dim] = np.eye(c.dim)
        add_primal_cone(b, c, M)
    idx = sysm.normal_indices
    finite = np.isfinite(program.fn_max)
    if np.any(finite):
        E = np.zeros((int(finite.sum()), m))
        E[np.arange(E.shape[0]), idx[finite]] = 1.0
        b.less_equal(E, program.fn_max[finite])
    low = program.fn_min > 0
    if np.any(low):
        E = np.zeros((int(low.sum()), m))
        E[np.arange(E.shape[0]), idx[low]] = -1.0
        b.less_equal(E, -program.fn_min[low])
    if program.ineq_A is not None:
        b.less_equal(program.ineq_A, program.ineq_b)
    for i, F in force_bounds(program):  # ‖B_i x_i‖ ≤ F_i: (F_i, B_i x_i) ∈ SOC
        c, o = sysm.contacts[i], sysm.offsets[i]
        B = c.force_basis()
        M = np.zeros((1 + B.shape[0], m))
        M[1:, o : o + c.dim] = B
        b.in_soc(M, np.concatenate(([F], np.zeros(B.shape[0]))))
    q = P = None
    if program.objective == "min_normal_sum":
        q = sysm.axis
    elif program.objective == "min_max_normal":
        E = np.zeros((k, m + 1))
        E[np.arange(k), idx] = 1.0
        E[:, s_col] = -1.0
        b.less_equal(E, np.zeros(k))
        q = np.zeros(m + 1)
        q[s_col] = 1.0
    elif program.objective == "min_norm":
        P = 2.0 * np.eye(m)
    else:  # pragma: no cover - guarded by build_force_program
        raise ValueError(program.objective)
    return b.build(q=q, P=P)


def build_logdet_conic(program: ForceProgram):
    """min tr(C P) − log det P as a conic program over (x, r, τ_blocks, τ_rows).

    Raises
    ------
    ValueError
        For limit rows with a finite activation band (not conic-representable here).
    """
    sysm = program.system
    mdl = build_lmi_model(program)
    if np.any(np.isfinite(mdl.band)):
        raise ValueError("clarabel solves analytic_center without activation bands only")
    m, nl, nr = sysm.m, mdl.TL.shape[0], mdl.AR.shape[0]
    b = ConicBuilder()
    b.add_variables(m)
    ir = b.add_variables(nl)
    it = b.add_variables(nl + nr)
    n = b.n
    Gr = sysm.torque_scaled_grasp_map
    b.equal(np.hstack((Gr, np.zeros((sysm.p, n - m)))), sysm.row_scale * program.target)
    for j in range(nl):
        M = np.zeros((5, n))
        M[:4, :m] = mdl.TL[j]
        M[4, ir + j] = 1.0
        b.in_soc(M, np.zeros(5))  # ‖(s, r)‖ ≤ u
        E = np.zeros((3, n))
        E[0, it + j] = 1.0
        E[2, ir + j] = 1.0
        b.in_exp(E, np.array([0.0, 1.0, 0.0]))  # τ ≤ log r
    for j in range(nr):
        E = np.zeros((3, n))
        E[0, it + nl + j] = 1.0
        E[2, :m] = -mdl.AR[j]
        b.in_exp(E, np.array([0.0, 1.0, mdl.BR[j]]))  # τ ≤ log s
    q = np.zeros(n)
    q[:m] = np.einsum("ka,kam->m", mdl.WL, mdl.TL) - mdl.WR @ mdl.AR
    q[it : it + nl] = -2.0
    q[it + nl :] = -1.0
    return b.build(q=q)


def solve(program: ForceProgram) -> ForceSolution:
    """Solve a force program with clarabel; never raises on numerical trouble."""
    sysm = program.system
    if program.zero_is_optimal():  # no load: x = 0 is admissible and the objective's minimum, exactly
        return zero_solution(program, METHOD)
    try:
        conic = build_logdet_conic(program) if program.objective == "analytic_center" else build_conic(program)
    except ValueError as exc:  # a soft-linear contact or a banded limit in an LMI objective
        return ForceSolution(program.objective, METHOD, "failed", message=str(exc))
    sol = solve_conic(conic)
    for tol in SOLVER_RETRY_TOLS:  # an early stop at reduced accuracy is not an optimum: ask less, get it certified
        if sol.raw_status != "AlmostSolved":
            break
        again = solve_conic(conic, tol=tol)
        if again.raw_status == "Solved":
            sol = again
    if sol.status == "solved" and sol.z is not None:
        x = polish(program, sol.z[: sysm.m].copy())
        if not admissible(program, x):
            return ForceSolution(
                program.objective, METHOD, "failed", iterations=sol.iterations,
                message=f"clarabel returned a point outside the cones (depth {min_depth(program, x):.3g} N, "
                        f"tolerance {program.feasibility_tolerance(x):.3g} N)",
            )
        return ForceSolution(
            program.objective, METHOD, "optimal", value=program.value(x), x=x,
            residual=sysm.residual(x), iterations=sol.iterations,
        )
    if sol.status == "infeasible":
        return infeasible_solution(program, METHOD, sol.iterations,
                                   "clarabel reported infeasibility but no Farkas certificate could be verified")
    return ForceSolution(
        program.objective, METHOD, "failed", iterations=sol.iterations,
        message=sol.message or f"clarabel stopped with status {sol.raw_status}",
    )
