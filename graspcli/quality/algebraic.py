"""Algebraic measures of the λ-scaled grasp map (MLS §5.5; Roa & Suárez 2015).

The singular values σ_1 ≥ … ≥ σ_p of the scaled grasp map S G C (torques
divided by λ, soft moments taken as mn/λ) are the semi-axes of the wrench
ellipsoid {G x : ‖x‖ ≤ 1}; the measures below are functions of them, of
the normal directions (ψ), or of the friction cones' LMI blocks (the
analytic-centre quality of MLS §5.5).
"""
from __future__ import annotations

import numpy as np

from graspcli.contact.cones import lmi_barrier_weights
from graspcli.typed import FloatArray
from graspcli.wrench.system import WrenchSystem
from graspcli.tol import (ASCENT_DIRECTION_RTOL, ASCENT_EIGENSPACE_RTOL, ASCENT_MIN_STEP, ASCENT_RTOL,
                          NEWTON_DECREMENT_TOL, NEWTON_MIN_STEP, RANK_RTOL)


#: Newton iterations allowed on one analytic-centre problem: self-concordant
#: barriers need ~5 damped steps plus a handful of quadratic ones from the
#: starting points used here.
NEWTON_MAX_ITER = 100

ASCENT_MAX_ITER = 60

#: Starts of the local ascent that are kept after the scan of candidate
#: directions (the best by φ); each is refined to a local maximum.
ASCENT_REFINED = 6

#: Seeded random directions added to the grasp's own candidate directions.
#: Random directions do not move with the grasp, so they are off by default
#: (the value is then invariant under rigid motions of the whole grasp).
ASCENT_RANDOM_STARTS = 0


def singular_values(system: WrenchSystem) -> FloatArray:
    """(p,) singular values of the scaled grasp map, largest first [N per N]; 0 at or below the rank cut."""
    sv = np.linalg.svd(system.scaled_grasp_map, compute_uv=False)
    full = np.zeros(system.p)
    full[: sv.size] = sv
    return rank_cut(full)


def rank_cut(sv: FloatArray) -> FloatArray:
    """(..., p) singular values, largest first, with those at or below RANK_RTOL·σmax set to 0, in place.

    The rank test of force closure (:func:`graspcli.closure.force_closure.grasp_rank`) counts only the values
    above that cut: a grasp it finds rank-deficient has min_singular, isotropy and ellipsoid_volume exactly 0,
    not the SVD's roundoff (9e-33 for two antipodal point contacts).
    """
    smax = np.where(sv[..., :1] > 0, sv[..., :1], 1.0)
    sv[sv <= RANK_RTOL * smax] = 0.0
    return sv


def min_singular(system: WrenchSystem) -> float:
    """σmin of the scaled grasp map [N per N]: the weakest wrench direction."""
    return float(singular_values(system)[-1])


def isotropy(system: WrenchSystem) -> float:
    """σmin/σmax of the scaled grasp map ∈ [0, 1] [-]: 1 for a uniform grasp."""
    sv = singular_values(system)
    return float(sv[-1] / sv[0]) if sv[0] > 0 else 0.0


def ellipsoid_volume(system: WrenchSystem) -> float:
    """Π σ_i = sqrt(det(S G C (S G C)ᵀ)) [(N per N)^p]: the wrench ellipsoid's volume
    up to the unit ball's volume (Li & Sastry 1988).

    0 when G has rank < p.
    """
    return float(np.prod(singular_values(system)))


def psi(system: WrenchSystem) -> float:
    """MLS §5.5 simplified measure ξᵀGᵀGξ = ‖Σ_i [n_i ; (p_i × n_i)/λ]‖² [-].

    ξ puts a unit normal force on every contact; ψ = 0 for a balanced grasp.
    """
    Gr = system.torque_scaled_grasp_map
    s = Gr @ system.axis
    return float(s @ s)


# -- the analytic-centre quality ---------------------------------------------

def _barrier_terms(system: WrenchSystem) -> tuple[FloatArray, FloatArray, list[tuple[int, int, int, bool]]]:
    """Layout of f(x) = Σ_i tr P_i − log det P_i.

    Returns the trace weight per coordinate, the 1/s² weights of the
    quadratic part of det P_i = fn² − Σ_j (x_j/s_j)², and per contact
    (start, stop, normal index, whether P_i is the 1×1 [[fn]]) in the
    stacked x; the per-contact weights are :func:`~graspcli.contact.cones.lmi_barrier_weights`.
    """
    trace = np.zeros(system.m)
    inv_s2 = np.zeros(system.m)
    layout = []
    for o, c in zip(system.offsets, system.contacts):
        if not c.model.has_lmi_block:
            raise ValueError("analytic_center_lb: soft-linear contacts have no LMI block P_i (use 'soft')")
        trace[o : o + c.dim], inv_s2[o : o + c.dim] = lmi_barrier_weights(c)
        layout.append((o, o + c.dim, o + c.normal_index, not c.model.has_friction))
    return trace, inv_s2, layout


def _barrier(x: FloatArray, trace, inv_s2, layout, want_derivatives: bool):
    """f(x) = Σ_i tr P_i(x_i) − log det P_i(x_i) (Hermitian soft block), or None outside."""
    val = float(trace @ x)
    g = trace.copy() if want_derivatives else None
    H = np.zeros((x.size, x.size)) if want_derivatives else None
    for a, b, ni, frictionless in layout:
        fn = x[ni]
        if frictionless:
            if fn <= 0:
                return None
            val -= np.log(fn)
            if want_derivatives:
                g[ni] -= 1.0 / fn
                H[ni, ni] += 1.0 / fn**2
            continue
        w = inv_s2[a:b]
        xi = x[a:b]
        d = fn**2 - float(w @ xi**2)
        if fn <= 0 or d <= 0:
            return None
        val -= np.log(d)
        if want_derivatives:
            gd = -2.0 * w * xi
            gd[ni - a] = 2.0 * fn
            hd = -2.0 * w
            hd[ni - a] = 2.0
            g[a:b] -= gd / d
            H[a:b, a:b] += -np.diag(hd) / d + np.outer(gd, gd) / d**2
    return (val, g, H) if want_derivatives else val


def analytic_center_value(
    system: WrenchSystem, wrench: FloatArray, internal_force: FloatArray
) -> tuple[float, FloatArray, FloatArray]:
    """φ(F) = min{tr P(x) − log det P(x) : S G x = F, P(x) ≻ 0} and ∂φ/∂F.

    MLS §5.5's inner problem, with the trace term of MLS Problem 3(a) (C = I,
    the contract's ``analytic_center`` force objective) that keeps it bounded:
    without it, adding internal force drives log det P⁻¹ to −∞ on every
    force-closure grasp. Solved by Newton's method with equality constraints
    (Boyd & Vandenberghe §10.2) from a feasible start: the least-norm
    solution plus enough of the internal force to enter every cone.

    Parameters
    ----------
    wrench : (p,) float
        F, λ-scaled (torques / λ) [N].
    internal_force : (m,) float
        Strictly inside every cone with G x = 0 (the closure certificate).

    Returns
    -------
    (φ [-], x (m,) minimiser [N], ν (p,) = ∂φ/∂F)
    """
    A = system.torque_scaled_grasp_map
    F = np.asarray(wrench, dtype=float)
    trace, inv_s2, layout = _barrier_terms(system)
    x = np.linalg.lstsq(A, F, rcond=None)[0]
    xn = np.asarray(internal_force, dtype=float)
    t = 1.0
    while _barrier(x + t * xn, trace, inv_s2, layout, False) is None:
        t *= 2.0
        if t > 1e12:
            raise ValueError("analytic_center_lb: no feasible start (is the internal force strictly inside?)")
    x = x + t * xn
    p, m = A.shape
    K = np.zeros((m + p, m + p))
    K[:m, m:] = A.T
    K[m:, :m] = A
    w = np.zeros(p)
    for _ in range(NEWTON_MAX_ITER):
        val, g, H = _barrier(x, trace, inv_s2, layout, True)
        K[:m, :m] = H
        sol = np.linalg.solve(K, np.concatenate((-g, np.zeros(p))))
        dx, w = sol[:m], sol[m:]
        dec = float(-g @ dx)
        if dec / 2.0 <= NEWTON_DECREMENT_TOL:
            break
        step = 1.0
        while True:  # backtracking: stay in the domain, Armijo decrease
            trial = _barrier(x + step * dx, trace, inv_s2, layout, False)
            if trial is not None and trial <= val - 0.25 * step * dec:
                break
            step *= 0.5
            if step < NEWTON_MIN_STEP:
                break
        if trial is None or trial > val - 0.25 * step * dec:
            break  # no step stays inside and decreases f in floating point: x is the minimiser to rounding
        x = x + step * dx
    val = _barrier(x, trace, inv_s2, layout, False)
    return float(val), x, -w


def _sqrt_inv(A: FloatArray) -> FloatArray:
    lam, V = np.linalg.eigh(A)
    return (V / np.sqrt(lam)) @ V.T


def _geometric_wrenches(system: WrenchSystem) -> FloatArray:
    """(n, p) wrenches made of the grasp's geometry alone, torques λ-scaled: each moves with a rigid motion.

    The wrench of each contact's unit normal force, their sum along the
    cone axes, and a unit force and a unit torque along each normal (planar:
    the one torque).
    """
    Gs = system.torque_scaled_grasp_map
    p = system.p
    forces = p // 2 + (1 if system.planar else 0)  # the force rows come first
    rows = [Gs[:, system.normal_indices].T, (Gs @ system.axis)[None, :]]
    normals = np.array([c.normal for c in system.contacts], dtype=float)
    normals /= np.linalg.norm(normals, axis=1)[:, None]
    force = np.zeros((system.k, p))
    force[:, :forces] = normals
    rows.append(force)
    torque = np.zeros((1 if system.planar else system.k, p))
    if system.planar:
        torque[0, -1] = 1.0
    else:
        torque[:, forces:] = normals
    rows.append(torque)
    return np.vstack(rows)


def _projector_rows(basis: FloatArray, vectors: FloatArray) -> FloatArray:
    """Each row of ``vectors`` projected onto the span of ``basis``'s orthonormal columns."""
    return (vectors @ basis) @ basis.T


def ascent_directions(system: WrenchSystem) -> FloatArray:
    """(n, p) unit wrench directions, λ-scaled, the ascent of :func:`analytic_center_lb` starts from (and their negatives).

    The geometric wrenches of :func:`_geometric_wrenches`, and their
    projections onto each eigenspace of Gs Gsᵀ (a repeated singular value's
    whole eigenspace) and onto each contact's wrench space (the span of its
    columns of Gs). A rigid motion of the grasp moves every one of them with
    it, so the best local maximum, and g, are the same in any frame. A basis
    would not move with it: singular vectors are arbitrary within a repeated
    singular value (a symmetric grasp's), and the tangent rule's t1, t2
    follow the world axes, so a rotated cube started elsewhere and ended at
    another local maximum (15.19 against 14.74). Directions that are one up
    to sign are kept once, in order. When they do not span the wrench space,
    a basis of the rest is added: no wrench made of the geometry reaches a
    subspace that a continuous symmetry of the grasp turns into itself (the
    forces and torques across an antipodal pair's axis), and there no
    choice is the grasp's own.
    """
    Gs = system.torque_scaled_grasp_map
    p = system.p
    base = _geometric_wrenches(system)
    U, sv, _ = np.linalg.svd(Gs)
    sv = np.concatenate((sv, np.zeros(p - sv.size)))
    parts = [base]
    i = 0
    while i < p:  # singular values come sorted: a repeated one is a run
        j = i + 1
        while j < p and sv[i] - sv[j] <= ASCENT_EIGENSPACE_RTOL * max(sv[0], 1e-300):
            j += 1
        parts.append(_projector_rows(U[:, i:j], base))
        i = j
    o = system.offsets
    for c in range(system.k):
        Q, R = np.linalg.qr(Gs[:, o[c] : o[c + 1]])
        d = np.abs(np.diag(R))
        parts.append(_projector_rows(Q[:, d > RANK_RTOL * max(float(d.max(initial=0.0)), 1e-300)], base))
    cand = np.vstack(parts)
    norms = np.linalg.norm(cand, axis=1)
    cand = cand[norms > ASCENT_DIRECTION_RTOL * norms.max()]
    cand /= np.linalg.norm(cand, axis=1)[:, None]
    same = np.abs(cand @ cand.T) >= 1.0 - ASCENT_DIRECTION_RTOL
    cand = cand[[r for r in range(len(cand)) if not same[r, :r].any()]]
    _, spread, Vt = np.linalg.svd(cand)
    reached = int(np.sum(spread > RANK_RTOL * spread[0]))
    if reached < p:  # the rest is a subspace a continuous symmetry turns into itself (an antipodal pair's axis)
        cand = np.vstack((cand, Vt[reached:]))
    return cand


def analytic_center_lb(
    system: WrenchSystem,
    internal_force: FloatArray | None,
    task_matrix: FloatArray | None = None,
    seed: int = 0,
) -> float | None:
    """A lower bound on the MLS §5.5 analytic-centre quality g(α) [-] (lower is better).

    .. math:: g = \\max_{F^T A F = 1} \\; \\min_{S G x = F,\\; P(x) \\succ 0}
              \\operatorname{tr} P(x) - \\log\\det P(x)

    The inner minimum φ(F) is solved exactly (:func:`analytic_center_value`).
    φ is convex in F, so the outer problem maximises a convex function over
    an ellipsoid: not a convex program, and in general not solvable to a
    certificate. The value returned is the best local maximum found by
    projected gradient ascent (∂φ/∂F is the multiplier of S G x = F) from
    the grasp's own directions (:func:`ascent_directions`, mapped onto the
    ellipsoid; the same in any frame, so g is invariant under a rigid
    motion of the whole grasp): an attained F, hence a lower bound on g,
    the worst-case task wrench's analytic-centre cost. ``None`` when the grasp is not force closure
    (some F cannot be resisted at all: g = +∞).
    """
    if internal_force is None:
        return None
    p = system.p
    A = np.eye(p) if task_matrix is None else np.asarray(task_matrix, dtype=float)
    T = _sqrt_inv(A)  # F = T v with ‖v‖ = 1 sweeps FᵀAF = 1
    cand = ascent_directions(system)
    if ASCENT_RANDOM_STARTS:
        cand = np.vstack((cand, np.random.default_rng(seed).normal(size=(ASCENT_RANDOM_STARTS, p))))
    cand = cand @ np.linalg.inv(T).T  # directions F ↦ v = T⁻¹F
    cand = cand[np.linalg.norm(cand, axis=1) > 0]
    cand /= np.linalg.norm(cand, axis=1)[:, None]
    starts = np.vstack((cand, -cand))

    def value(v):
        phi, _, nu = analytic_center_value(system, T @ v, internal_force)
        return phi, T.T @ nu

    scored = sorted(((value(v)[0], i) for i, v in enumerate(starts)), reverse=True)
    best = scored[0][0]
    for _, i in scored[:ASCENT_REFINED]:
        v = starts[i]
        phi, grad = value(v)
        step = 1.0
        for _ in range(ASCENT_MAX_ITER):
            gt = grad - (grad @ v) * v  # tangent to the sphere
            if np.linalg.norm(gt) == 0:
                break
            while step > ASCENT_MIN_STEP:
                trial = v + step * gt
                trial /= np.linalg.norm(trial)
                phi_t, grad_t = value(trial)
                if phi_t > phi:
                    break
                step *= 0.5
            else:
                break
            gain = phi_t - phi
            v, phi, grad = trial, phi_t, grad_t
            step *= 2.0
            if gain <= ASCENT_RTOL * max(1.0, abs(phi)):
                break
        best = max(best, phi)
    return float(best)
