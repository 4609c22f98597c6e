"""clarabel backend for force programs (SOCP / QP on the exact cones).

``analytic_center`` is solved here too, independently of the LMI kernels:
log det P_i = 2 log r_i with ‖(s_i, r_i)‖ ≤ u_i (a second-order cone, since
det P_i = u_i² − ‖s_i‖²) and τ ≤ log r as an exponential cone.

Optimal points are polished onto ``G x = −w_ext`` by a least-norm step when
that keeps every cone; infeasible programs get a Farkas certificate from a
second, bounded SOCP that maximises the certificate margin, verified by
:func:`graspcli.closure.certificates.verify_farkas_wrench` before it is
reported.
"""
from __future__ import annotations

import numpy as np

from graspcli.closure.certificates import verify_farkas_wrench
from graspcli.conic import ConicBuilder, solve_conic
from graspcli.contact.cones import cone_depth
from graspcli.forces.program import ForceProgram
from graspcli.forces.solution import ForceSolution, zero_solution
from graspcli.tol import SOLVER_RETRY_TOLS
from graspcli.contact.cones import add_dual_cone, add_primal_cone

METHOD = "clarabel"


def build_conic(program: ForceProgram):
    """The clarabel-form conic program of a force program; returns (program, m)."""
    sysm = program.system
    m, k = sysm.m, sysm.k
    b = ConicBuilder()
    b.add_variables(m)
    s_col = b.add_variables(1) if program.objective == "min_max_normal" else None
    Gr = sysm.row_scale[:, None] * sysm.grasp_map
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
    for i, F in _force_bounds(program):  # ‖B_i x_i‖ ≤ F_i: (F_i, B_i x_i) ∈ SOC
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


def _force_bounds(program: ForceProgram) -> list[tuple[int, float]]:
    """(contact, F_i) for every finite contact-force norm bound."""
    if program.force_max is None:
        return []
    return [(i, float(F)) for i, F in enumerate(program.force_max) if np.isfinite(F)]
def build_logdet_conic(program: ForceProgram):
    """min tr(C P) − log det P as a conic program over (x, r, τ_blocks, τ_rows).

    Raises
    ------
    ValueError
        For limit rows with a finite activation band (not conic-representable here).
    """
    from graspcli.forces.lmi import build_lmi_model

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
    Gr = sysm.row_scale[:, None] * sysm.grasp_map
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


def _min_depth(program: ForceProgram, x: np.ndarray) -> float:
    sysm = program.system
    return min(cone_depth(c, xi) for c, xi in zip(sysm.contacts, sysm.blocks(x)))


def _admissible(program: ForceProgram, x: np.ndarray) -> bool:
    """x within every cone, bound and limit up to rounding (``program.feasibility_tolerance(x)``)."""
    tol = program.feasibility_tolerance(x)
    fn = x[program.system.normal_indices]
    if _min_depth(program, x) < -tol or np.any(fn > program.fn_max + tol) or np.any(fn < program.fn_min - tol):
        return False
    if program.ineq_A is not None:
        viol = program.ineq_A @ x - program.ineq_b
        if np.any(viol > tol * np.maximum(1.0, np.abs(program.ineq_b))):
            return False
    bounds = _force_bounds(program)
    if bounds:
        norms = np.linalg.norm(program.system.contact_forces(x), axis=1)
        if any(norms[i] > F + tol * max(1.0, F) for i, F in bounds):
            return False
    return True


def polish(program: ForceProgram, x: np.ndarray) -> np.ndarray:
    """Least-norm correction onto G x = −w_ext, kept only if x stays admissible."""
    sysm = program.system
    Gr = sysm.row_scale[:, None] * sysm.grasp_map
    r = Gr @ x - sysm.row_scale * program.target
    dx, *_ = np.linalg.lstsq(Gr, r, rcond=None)
    x2 = x - dx
    if sysm.residual(x2) < sysm.residual(x) and _admissible(program, x2):
        return x2
    return x


def farkas_certificate(program: ForceProgram):
    """max (S w)·u − ν·b̂ + Σ c_i − Σ F_i s_i over ‖u‖∞ ≤ 1, 0 ≤ ν ≤ 1, with
    c_i ≤ min(lo_i, hi_i)·r_i, r_i ≤ h_i(g_i − B_iᵀβ_i), ‖β_i‖ ≤ s_i,
    g = (S G)ᵀu + Âᵀν (Â: limit rows scaled to unit norm; β_i, s_i and
    hi_i ≤ F_i only on contacts with a force-norm bound F_i, see
    :func:`graspcli.closure.certificates.farkas_margin`).

    Returns (y, ν, β, margin) with y unit-norm, ν for the *unscaled* limit
    rows, β (k, d) the force-norm split (None without bounds), or None when
    no positive margin is found.
    """
    sysm = program.system
    p, k = sysm.p, sysm.k
    Gr = sysm.row_scale[:, None] * sysm.grasp_map
    A, bb = program.ineq_A, program.ineq_b
    r_rows = 0 if A is None else A.shape[0]
    if r_rows:
        rn = np.linalg.norm(A, axis=1)
        rn[rn == 0] = 1.0
        Ah, bh = A / rn[:, None], bb / rn
    bounds = dict(_force_bounds(program))
    d = sysm.contacts[0].position.size
    bld = ConicBuilder()
    bld.add_variables(p + r_rows + 2 * k)
    iu, inu, ir, ic = 0, p, p + r_rows, p + r_rows + k
    ib = {i: bld.add_variables(d + 1) for i in sorted(bounds)}  # (s_i, β_i)
    n = bld.n
    eye = np.eye(n)
    bld.less_equal(np.vstack((eye[iu : iu + p], -eye[iu : iu + p])), np.ones(2 * p))
    if r_rows:
        bld.less_equal(np.vstack((eye[inu : inu + r_rows], -eye[inu : inu + r_rows])), np.concatenate((np.ones(r_rows), np.zeros(r_rows))))
    for i, (c, o) in enumerate(zip(sysm.contacts, sysm.offsets)):
        M = np.zeros((c.dim, n))
        M[:, iu : iu + p] = Gr[:, o : o + c.dim].T
        if r_rows:
            M[:, inu : inu + r_rows] = Ah[:, o : o + c.dim].T
        M[c.normal_index, ir + i] = -1.0
        lo, hi = program.fn_min[i], program.fn_max[i]
        if i in bounds:
            M[:, ib[i] + 1 : ib[i] + 1 + d] = -c.force_basis().T
            bld.in_soc(eye[ib[i] : ib[i] + 1 + d], np.zeros(d + 1))  # ‖β_i‖ ≤ s_i
            hi = min(hi, bounds[i])
        add_dual_cone(bld, c, M)
        row = np.zeros(n)
        row[ic + i] = 1.0
        row[ir + i] = -lo
        bld.less_equal(row[None, :], [0.0])  # c_i ≤ lo·r_i
        if np.isfinite(hi):
            row = np.zeros(n)
            row[ic + i] = 1.0
            row[ir + i] = -hi
            bld.less_equal(row[None, :], [0.0])  # c_i ≤ hi·r_i
        else:
            bld.less_equal(-eye[ir + i][None, :], [0.0])  # r_i ≥ 0
    q = np.zeros(n)
    q[iu : iu + p] = -(sysm.row_scale * sysm.external_wrench)
    if r_rows:
        q[inu : inu + r_rows] = bh
    q[ic : ic + k] = -1.0
    for i, j in ib.items():
        q[j] = bounds[i]
    sol = solve_conic(bld.build(q=q))
    if sol.status != "solved" or sol.z is None:
        return None
    y = sysm.row_scale * sol.z[iu : iu + p]
    nu = sol.z[inu : inu + r_rows] / rn if r_rows else None
    norm = float(np.linalg.norm(y))
    if norm == 0.0:
        norm = float(np.linalg.norm(nu)) if nu is not None else 0.0
    if norm == 0.0:
        return None
    y, nu = y / norm, (None if nu is None else np.maximum(nu / norm, 0.0))
    split = None
    if bounds:
        split = np.zeros((k, d))
        for i, j in ib.items():
            split[i] = sol.z[j + 1 : j + 1 + d] / norm
    chk = verify_farkas_wrench(sysm, y, program.fn_min, program.fn_max, A, bb, nu,
                               force_max=program.force_max, force_split=split)
    return (y, nu, split, chk.value) if chk.ok else None


def infeasible_solution(program: ForceProgram, method: str, iterations: int = 0, why: str = "") -> ForceSolution:
    """``infeasible`` with a verified Farkas certificate, or ``failed`` (with ``why``) when none is found.

    Every backend that finds no admissible point reports through this, so all
    infeasibility certificates come from one formulation and one check.
    """
    cert = farkas_certificate(program)
    if cert is None:
        return ForceSolution(program.objective, method, "failed", iterations=iterations,
                             message=why or "no admissible point was found and no Farkas certificate of infeasibility either")
    y, nu, split, margin = cert
    extra = {} if nu is None else {"limit_multipliers": nu.tolist()}
    if split is not None:
        extra["force_split"] = split.tolist()
    return ForceSolution(program.objective, method, "infeasible", certificate=y, certificate_margin=margin,
                         iterations=iterations, extra=extra)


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
        if not _admissible(program, x):
            return ForceSolution(
                program.objective, METHOD, "failed", iterations=sol.iterations,
                message=f"clarabel returned a point outside the cones (depth {_min_depth(program, x):.3g} N, "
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
