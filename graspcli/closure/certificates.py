"""Independent checks of the certificates graspcli writes.

Each function re-derives its verdict from the wrench system and the
certificate alone, with the closed-form cone depths of
:mod:`graspcli.contact.cones`; none calls a solver. A test (or a user) can
hand any report's certificate to these.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from graspcli.contact.cones import cone_depth, dual_depth
from graspcli.contact.margin_rows import cone_depths
from graspcli.tol import DUAL_ROUNDING, FARKAS_TOL, INTERNAL_FORCE_RTOL, SEPARATION_TOL
from graspcli.typed import ArrayLike
from graspcli.wrench.system import WrenchSystem


@dataclass(frozen=True)
class Check:
    """Outcome of a certificate check: ``ok`` and the number it rests on."""

    ok: bool
    value: float
    residual: float = 0.0


def verify_internal_force(system: WrenchSystem, x: ArrayLike) -> Check:
    """x proves force closure (with rank G = p): G x = 0 and x strictly inside FC.

    ``value`` is the smallest cone depth divided by the mean normal force, so
    it is the ``closure_margin`` of x; ``residual`` is ‖S G x‖/(‖S G‖‖x‖)
    with S the λ-row scaling.
    """
    x = np.asarray(x, dtype=float)
    if x.shape != (system.m,) or not np.all(np.isfinite(x)):
        return Check(False, 0.0, float("inf"))
    Gr = system.torque_scaled_grasp_map
    scale = np.linalg.norm(Gr, 2) * max(np.linalg.norm(x), 1e-300)
    residual = float(np.linalg.norm(Gr @ x) / scale)
    mean_fn = float(np.mean(x[system.normal_indices]))
    if mean_fn <= 0:
        return Check(False, 0.0, residual)
    depth = min(cone_depth(c, xi) for c, xi in zip(system.contacts, system.blocks(x))) / mean_fn
    return Check(depth > 0.0 and residual <= INTERNAL_FORCE_RTOL, float(depth), residual)


def verify_internal_forces(systems: Sequence[WrenchSystem], X: ArrayLike) -> list[Check]:
    """:func:`verify_internal_force` of B same-shape systems (no soft-linear contact) at once, X (B, m).

    The same tests on the same quantities, vectorised over the stack (the
    depths from :func:`graspcli.contact.margin_rows.cone_depths`, equal to
    :func:`graspcli.contact.cones.cone_depth`'s up to rounding); each
    system's numbers come from its own row of X alone.
    """
    X = np.asarray(X, dtype=float)
    s0 = systems[0]
    if X.shape != (len(systems), s0.m):
        raise ValueError(f"expected internal forces of shape {(len(systems), s0.m)}, got {X.shape}")
    Gr = np.array([s.torque_scaled_grasp_map for s in systems])
    finite = np.all(np.isfinite(X), axis=1)
    Xf = np.where(finite[:, None], X, 0.0)
    scale = np.linalg.norm(Gr, 2, axis=(1, 2)) * np.maximum(np.linalg.norm(Xf, axis=1), 1e-300)
    residual = np.linalg.norm((Gr @ Xf[:, :, None])[:, :, 0], axis=1) / scale
    mean_fn = np.mean(Xf[:, s0.normal_indices], axis=1)
    positive = mean_fn > 0
    depth = np.min(cone_depths([s.contacts for s in systems], s0.offsets, Xf), axis=1) / np.where(positive, mean_fn, 1.0)
    out = []
    for f, p, d, r in zip(finite.tolist(), positive.tolist(), depth.tolist(), residual.tolist()):
        if not f:
            out.append(Check(False, 0.0, float("inf")))
        elif not p:
            out.append(Check(False, 0.0, r))
        else:
            out.append(Check(d > 0.0 and r <= INTERNAL_FORCE_RTOL, d, r))
    return out


def _scaled_direction(system: WrenchSystem, v: ArrayLike) -> np.ndarray:
    """u = S⁻¹v/‖S⁻¹v‖: the certificate in λ-scaled wrench coordinates."""
    u = np.asarray(v, dtype=float) / system.row_scale
    n = np.linalg.norm(u)
    return u / n if n > 0 else u


def verify_separating_wrench(system: WrenchSystem, v: ArrayLike, tol: float = SEPARATION_TOL) -> Check:
    """v ≠ 0 with v·G_i x_i ≥ 0 for every x_i ∈ FC_i (MLS Property 4 (4)).

    Then the wrench −v cannot be resisted, so the grasp is not force closure.
    ``value`` is min_i h_i(G_iᵀ u) for the λ-scaled unit direction u of v
    (h the dual-cone depth); the check passes when it is ≥ −tol.
    """
    v = np.asarray(v, dtype=float)
    if v.shape != (system.p,) or not np.all(np.isfinite(v)) or not np.any(v):
        return Check(False, -float("inf"))
    u = _scaled_direction(system, v)
    Gr = system.torque_scaled_grasp_map
    y = Gr.T @ u
    depth = min(dual_depth(c, yi) for c, yi in zip(system.contacts, system.blocks(y)))
    return Check(depth >= -tol, float(depth))


def farkas_margin(
    system: WrenchSystem,
    y: ArrayLike,
    fn_min: ArrayLike | None = None,
    fn_max: ArrayLike | None = None,
    ineq_A: ArrayLike | None = None,
    ineq_b: ArrayLike | None = None,
    nu: ArrayLike | None = None,
    force_max: ArrayLike | None = None,
    force_split: ArrayLike | None = None,
) -> float:
    r"""Margin by which (y, ν) proves that no admissible forces balance w_ext [N].

    .. math:: y·w_{ext} − ν·b + \sum_i \min\{g_i·x_i : x_i ∈ FC_i,\;
              fn^{min}_i ≤ fn_i ≤ fn^{max}_i\},\qquad g = G^T y + A^T ν

    Positive ⇔ certificate: for any admissible x (A x ≤ b, ν ≥ 0),
    y·G x ≥ y·G x + ν·(A x − b) ≥ Σ_i min_i − ν·b > −y·w_ext, so G x ≠ −w_ext.
    Without bounds or limits this is the contract's condition: y·G_i x_i ≥ 0
    on every cone and y·w_ext > 0. Uses min_{fn∈[lo,hi]} fn·h = min(lo·h, hi·h)
    with h the dual-cone depth.

    Force-norm bounds ‖B_i x_i‖ ≤ F_i (``force_max``, a fingertip's
    max_force) enter two ways, both lower bounds of the contact's minimum:
    fn ≤ ‖B_i x_i‖ ≤ F_i caps hi at F_i, and ``force_split`` β_i (k, d) moves
    B_iᵀβ_i of g_i onto the ball, where min β_i·B_i x_i = −F_i‖β_i‖:

    .. math:: \min g_i·x_i \ge \min\{(g_i − B_i^Tβ_i)·x_i : x_i ∈ FC_i,\;
              fn_i ∈ [lo_i, \min(hi_i, F_i)]\} − F_i ‖β_i‖

    (the support function of an intersection is at least the sum of the two
    supports of a split; with β_i free the bound is exact).
    """
    y = np.asarray(y, dtype=float)
    k = system.k
    lo = np.zeros(k) if fn_min is None else np.asarray(fn_min, dtype=float)
    hi = np.full(k, np.inf) if fn_max is None else np.asarray(fn_max, dtype=float)
    g = system.grasp_map.T @ y
    total = float(y @ system.external_wrench)
    if ineq_A is not None and nu is not None:
        nu = np.asarray(nu, dtype=float)
        if np.any(nu < 0):
            return -float("inf")
        g = g + np.asarray(ineq_A, dtype=float).T @ nu
        total -= float(nu @ np.asarray(ineq_b, dtype=float))
    fmax = None if force_max is None else np.asarray(force_max, dtype=float)
    split = None if force_split is None else np.asarray(force_split, dtype=float)
    for i, (c, gi) in enumerate(zip(system.contacts, system.blocks(g))):
        hi_i = hi[i]
        if fmax is not None and np.isfinite(fmax[i]):
            hi_i = min(hi_i, fmax[i])
            if split is not None:
                beta = split[i][: c.position.size]
                gi = gi - c.force_basis().T @ beta
                total -= fmax[i] * float(np.linalg.norm(beta))
        h = dual_depth(c, gi)
        if -DUAL_ROUNDING * max(1.0, float(np.linalg.norm(gi))) <= h < 0 and np.isinf(hi_i):
            h = 0.0  # on the dual cone's boundary up to rounding
        if h >= 0:
            total += lo[i] * h
        elif np.isinf(hi_i):
            return -float("inf")
        else:
            total += hi_i * h
    return total


def verify_farkas_wrench(
    system: WrenchSystem,
    y: ArrayLike,
    fn_min: ArrayLike | None = None,
    fn_max: ArrayLike | None = None,
    ineq_A: ArrayLike | None = None,
    ineq_b: ArrayLike | None = None,
    nu: ArrayLike | None = None,
    tol: float = FARKAS_TOL,
    force_max: ArrayLike | None = None,
    force_split: ArrayLike | None = None,
) -> Check:
    """(y, ν) proves force infeasibility when :func:`farkas_margin` > tol.

    The margin is homogeneous in (y, ν); pass y of unit norm (ν scaled alike)
    so that ``tol`` is in newtons.
    """
    y = np.asarray(y, dtype=float)
    if y.shape != (system.p,) or not np.all(np.isfinite(y)):
        return Check(False, -float("inf"))
    if not np.any(y) and (nu is None or not np.any(nu)):
        return Check(False, -float("inf"))
    margin = farkas_margin(system, y, fn_min, fn_max, ineq_A, ineq_b, nu, force_max, force_split)
    return Check(margin > tol, margin)
