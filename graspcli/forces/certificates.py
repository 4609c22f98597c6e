"""Certificates of force programs: Farkas wrenches, the infeasible solution, polish, SOCP duality gaps.

Every backend that finds no admissible point reports through
:func:`infeasible_solution`, so all infeasibility certificates come from one
formulation (:func:`farkas_certificate`, a bounded SOCP that maximises the
certificate margin) and one check
(:func:`graspcli.closure.certificates.verify_farkas_wrench`). Optimal points
are polished onto ``G x = −w_ext`` by a least-norm step when that keeps every
cone (:func:`polish`); an optimum of the stacked SOCP kernel is accepted only
with a certified duality gap (:func:`certify_socp`).
"""
from __future__ import annotations

import numpy as np

from graspcli.closure.certificates import verify_farkas_wrench
from graspcli.conic import ConicBuilder, solve_conic
from graspcli.contact.cones import cone_depth
from graspcli.forces.lmi.reduction import Reduced, norms
from graspcli.forces.program import ForceProgram
from graspcli.forces.solution import ForceSolution
from graspcli.tol import ACTIVE_RTOL, DUAL_ROUNDING_RTOL, FARKAS_RETRY_SHIFT, GFO_CERT_RTOL
from graspcli.contact.cones import add_dual_cone


def force_bounds(program: ForceProgram) -> list[tuple[int, float]]:
    """(contact, F_i) for every finite contact-force norm bound."""
    if program.force_max is None:
        return []
    return [(i, float(F)) for i, F in enumerate(program.force_max) if np.isfinite(F)]


def min_depth(program: ForceProgram, x: np.ndarray) -> float:
    sysm = program.system
    return min(cone_depth(c, xi) for c, xi in zip(sysm.contacts, sysm.blocks(x)))


def admissible(program: ForceProgram, x: np.ndarray) -> bool:
    """x within every cone, bound and limit up to rounding (``program.feasibility_tolerance(x)``)."""
    tol = program.feasibility_tolerance(x)
    fn = x[program.system.normal_indices]
    if min_depth(program, x) < -tol or np.any(fn > program.fn_max + tol) or np.any(fn < program.fn_min - tol):
        return False
    if program.ineq_A is not None:
        viol = program.ineq_A @ x - program.ineq_b
        if np.any(viol > tol * np.maximum(1.0, np.abs(program.ineq_b))):
            return False
    bounds = force_bounds(program)
    if bounds:
        norms = np.linalg.norm(program.system.contact_forces(x), axis=1)
        if any(norms[i] > F + tol * max(1.0, F) for i, F in bounds):
            return False
    return True


def polish(program: ForceProgram, x: np.ndarray) -> np.ndarray:
    """Least-norm correction onto G x = −w_ext, kept only if x stays admissible."""
    sysm = program.system
    Gr = sysm.torque_scaled_grasp_map
    r = Gr @ x - sysm.row_scale * program.target
    dx, *_ = np.linalg.lstsq(Gr, r, rcond=None)
    x2 = x - dx
    if sysm.residual(x2) < sysm.residual(x) and admissible(program, x2):
        return x2
    return x


def farkas_certificate(program: ForceProgram):
    """max (S w)·u − ν·b̂ + Σ c_i − Σ F_i s_i over ‖u‖∞ ≤ 1, 0 ≤ ν ≤ 1, with
    c_i ≤ min(lo_i, hi_i)·r_i, r_i ≤ h_i(g_i − B_iᵀβ_i), ‖β_i‖ ≤ s_i,
    g = (S G)ᵀu + Âᵀν (Â: limit rows scaled to unit norm; β_i, s_i and
    hi_i ≤ F_i only on contacts with a force-norm bound F_i, see
    :func:`graspcli.closure.certificates.farkas_margin`), r_i ≥ 0 on a
    contact with no upper bound.

    Returns (y, ν, β, margin) with y unit-norm, ν for the *unscaled* limit
    rows, β (k, d) the force-norm split (None without bounds), or None when
    no positive margin is found. An optimum that fails the check is solved
    again with r_i ≥ FARKAS_RETRY_SHIFT, so that a point a reduced-accuracy
    solve leaves just outside a dual cone comes back inside it. Where both
    fail and the wrench term dwarfs the others (a load of 1e11 N against
    unit bounds: the solver stalls), it is solved once more with (S w)
    scaled to unit max-norm: any point the check passes certifies, optimal
    for the scaled objective or not, and its margin is the check's.
    """
    cert = _farkas_certificate(program, 0.0) or _farkas_certificate(program, FARKAS_RETRY_SHIFT)
    big = float(np.max(np.abs(program.system.row_scale * program.system.external_wrench), initial=0.0))
    if cert is None and big > 1.0:
        cert = _farkas_certificate(program, 0.0, wrench_scale=1.0 / big)
    return cert


def _farkas_certificate(program: ForceProgram, shift: float, wrench_scale: float = 1.0):
    """:func:`farkas_certificate` with r_i ≥ ``shift`` on every contact without an upper bound, and the wrench
    term of the objective times ``wrench_scale``."""
    sysm = program.system
    p, k = sysm.p, sysm.k
    Gr = sysm.torque_scaled_grasp_map
    A, bb = program.ineq_A, program.ineq_b
    r_rows = 0 if A is None else A.shape[0]
    if r_rows:
        rn = np.linalg.norm(A, axis=1)
        rn[rn == 0] = 1.0
        Ah, bh = A / rn[:, None], bb / rn
    bounds = dict(force_bounds(program))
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
            bld.less_equal(-eye[ir + i][None, :], [-shift if shift else 0.0])  # r_i ≥ shift (0 but in the retry)
    q = np.zeros(n)
    q[iu : iu + p] = -(sysm.row_scale * sysm.external_wrench)
    if wrench_scale != 1.0:
        q[iu : iu + p] *= wrench_scale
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


def certified(gap: float, f: float) -> bool:
    """A certified gap f(y) − g(z) within GFO_CERT_RTOL·|f| (a gap below −tol means y is infeasible)."""
    return bool(-GFO_CERT_RTOL * abs(f) <= gap <= GFO_CERT_RTOL * abs(f))


def certified_all(gaps: np.ndarray, fs: np.ndarray) -> np.ndarray:
    """:func:`certified` elementwise: (B,) bool."""
    tol = GFO_CERT_RTOL * np.abs(fs)
    return (-tol <= gaps) & (gaps <= tol)


def kernel_dual_gaps(R: Reduced, Y: np.ndarray, duals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(bound, f) of :func:`certify_socp`'s first candidate (the kernel's own z) for every problem at once."""
    Z0, NL, S0, NR = R.D[0], R.D[1], R.D[5], R.D[6]
    B, nl, nr, n = Y.shape[0], Z0.shape[1], S0.shape[1], Y.shape[1]
    if nr:
        N = np.concatenate((NL.reshape(B, 4 * nl, n), NR), axis=1)
        h = np.concatenate((Z0.reshape(B, 4 * nl), S0), axis=1)
    else:  # the same contiguous arrays the concatenation would copy
        N, h = NL.reshape(B, 4 * nl, n), Z0.reshape(B, 4 * nl)
    kappa = float(R.kappa)
    f = R.const + np.einsum("bn,bn->b", R.c, Y) + 0.5 * kappa * np.einsum("bn,bn->b", Y, Y)
    zl = duals[:, : 4 * nl].reshape(B, nl, 4)
    inside = np.all(zl[..., 0] >= norms(zl[..., 1:]), axis=1)
    if nr:
        inside &= np.all(duals[:, 4 * nl:] >= 0.0, axis=1)
    r = R.c - np.einsum("bmn,bm->bn", N, duals)
    zh = np.einsum("bm,bm->b", duals, h)
    if kappa > 0.0:
        gap = f - (R.const - zh - np.einsum("bn,bn->b", r, r) / (2.0 * kappa))
    else:
        gap = f - (R.const - zh) + norms(r) * norms(Y)
    return np.where(inside, gap, np.inf), f


def certify_socp(R: Reduced, b: int, y: np.ndarray, zd: np.ndarray) -> tuple[float, float]:
    """A certified bound on f(y) − f* for SOCP problem b of a batched group: (bound, f(y)).

    The problem is min f(y) = c·y + κ/2‖y‖² + const s.t. s = h + N y ∈ K
    (K: Lorentz blocks of 4 coordinates, then non-negative rows). For any
    z ∈ K weak duality gives f* ≥ g(z) = const − z·h − ‖c − Nᵀz‖²/(2κ)
    (κ > 0), or f* ≥ const − z·h when Nᵀz = c (κ = 0). The kernel's own dual
    point ``zd`` is the first candidate; the second is polished on the
    primal slacks' active set (see :data:`graspcli.tol.ACTIVE_RTOL`):
    z_k = λ_k (s0, −s_v) on blocks on the cone boundary, z_k free on blocks
    at the apex, zr_j ≥ 0 on active rows, 0 elsewhere, starting from the
    kernel's z there and moved least (in norm) to satisfy Nᵀz = c + κ y. The smaller
    certified gap f(y) − g(z) of the two is returned (+inf when neither
    candidate is a dual point, e.g. a negative λ); for κ = 0 the remaining
    rounding residual r = c − Nᵀz is charged as ‖r‖·‖y‖.
    """
    Z0, NL, S0, NR = R.D[0][b], R.D[1][b], R.D[5][b], R.D[6][b]
    nl, nr, n = Z0.shape[0], S0.shape[0], y.size
    N = np.vstack((NL.reshape(4 * nl, n), NR))
    h = np.concatenate((Z0.ravel(), S0))
    c, kappa, const = R.c[b], float(R.kappa), float(R.const[b])
    f = const + float(c @ y) + 0.5 * kappa * float(y @ y)
    s = h + N @ y

    def in_cone(z: np.ndarray) -> bool:
        zl = z[: 4 * nl].reshape(nl, 4)
        return bool(np.all(zl[:, 0] >= np.linalg.norm(zl[:, 1:], axis=1)) and np.all(z[4 * nl:] >= 0.0))

    def bound(z: np.ndarray) -> float:
        if not in_cone(z):
            return np.inf
        r = c - N.T @ z
        if kappa > 0.0:
            return f - (const - float(z @ h) - float(r @ r) / (2.0 * kappa))
        return f - (const - float(z @ h)) + float(np.linalg.norm(r) * np.linalg.norm(y))

    zd = np.asarray(zd, dtype=float)
    best = bound(zd)
    sl = s[: 4 * nl].reshape(nl, 4)
    norms = np.linalg.norm(sl, axis=1)
    scale = max(float(np.max(norms, initial=0.0)), float(np.max(np.abs(s[4 * nl:]), initial=0.0)), 1e-300)
    tol = ACTIVE_RTOL * scale
    cols, kinds = [], []  # columns of E (z = E u) and what each unknown must satisfy
    for k in range(nl):
        if norms[k] <= tol:  # at the apex: z_k anywhere in the cone
            for a in range(4):
                e = np.zeros(N.shape[0])
                e[4 * k + a] = 1.0
                cols.append(e)
                kinds.append(("apex", k))
        elif sl[k, 0] - np.linalg.norm(sl[k, 1:]) <= tol:  # on the boundary: z_k ∝ (s0, −s_v)
            e = np.zeros(N.shape[0])
            e[4 * k : 4 * k + 4] = np.concatenate(([sl[k, 0]], -sl[k, 1:])) / norms[k]
            cols.append(e)
            kinds.append(("ray", k))
    for j in range(nr):
        if s[4 * nl + j] <= tol:
            e = np.zeros(N.shape[0])
            e[4 * nl + j] = 1.0
            cols.append(e)
            kinds.append(("ray", -1))
    if cols:
        E = np.array(cols).T
        A = N.T @ E
        u0 = E.T @ zd  # the kernel's dual on the active set (E's columns are orthonormal)
        du, *_ = np.linalg.lstsq(A, c + kappa * y - A @ u0, rcond=None)  # least change that restores Nᵀz = c + κy
        u = u0 + du
        rays = np.array([kd == "ray" for kd, _ in kinds])
        u[rays & (u < 0.0) & (u > -DUAL_ROUNDING_RTOL * max(1.0, float(np.max(np.abs(u)))))] = 0.0  # rounding below zero
        best = min(best, bound(E @ u))
    return best, f
