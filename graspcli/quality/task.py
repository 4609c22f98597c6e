"""Task-oriented quality: how large a task's wrench set the grasp resists per unit force.

A task is a set of disturbance wrenches the grasp must resist (the contacts
supply −w for each w): an ellipsoid {F : Fᵀ A F ≤ 1} or the polytope spanned
by a list of wrenches (Li & Sastry 1988; Roa & Suárez 2015, "task
wrench space"). The measure is the largest scale t such that the whole set
t·T is resisted with unit-bounded contact forces on the linearised cones
(``cone_edges``, as for ε): Σ fn ≤ 1 (L1) or every fn ≤ 1 (L∞). 1/t is the
total (L1) or per-contact (L∞) normal force the task needs [N].

All wrenches are λ-scaled, F = [f; τ/λ] [N]: ``task_matrix`` A acts on
scaled wrenches (A = I, the default, is the unit ball, and then the task
measures equal ε_1 and ε_∞); ``task_wrenches`` are given in [N, N·m] and
scaled here.
"""
from __future__ import annotations

import numpy as np

from graspcli.conic import ConicBuilder, solve_conic
from graspcli.quality import wrench_space
from graspcli.typed import FloatArray
from graspcli.wrench.system import WrenchSystem


def sqrt_psd(A: FloatArray) -> FloatArray:
    """A^{1/2} of a symmetric positive definite (p, p) matrix."""
    lam, V = np.linalg.eigh(np.asarray(A, dtype=float))
    return (V * np.sqrt(lam)) @ V.T


def ellipsoid_scale(system: WrenchSystem, task_matrix: FloatArray, edges: int, norm: str) -> float:
    """Largest t with t·{F : FᵀAF ≤ 1} inside the L1 or L∞ wrench space [1/N].

    Under F' = A^{1/2} F the ellipsoid is the unit ball, so t is the ε of the
    transformed wrench space (the same expanding-polytope search).
    """
    T = sqrt_psd(task_matrix)
    if norm == "l1":
        return wrench_space.epsilon_l1(system, edges, transform=T)
    return wrench_space.epsilon_linf(system, edges, transform=T)


def polytope_scale(system: WrenchSystem, wrenches: FloatArray, edges: int, norm: str) -> float | None:
    """Largest t such that every −t·w_j is a contact wrench with unit-bounded forces [1/N].

    The linear program ``max t s.t. Σ_e c_je P_e = −t S w_j, c_j ≥ 0`` with
    Σ c_j ≤ 1 (L1) or Σ_{e ∈ contact i} c_je ≤ 1 for every i (L∞), one copy
    of c per task wrench (the set is convex and holds 0, so resisting every
    vertex resists the polytope). ``wrenches`` (q, p) in [N, N·m]. None when
    the LP solver fails (a result, not an error: the metric is then null).
    """
    W = np.asarray(wrenches, dtype=float) * system.row_scale[None, :]
    blocks = wrench_space.contact_primitives(system, edges)
    P = np.vstack(blocks)  # (N, p)
    N, p = P.shape
    q = W.shape[0]
    b = ConicBuilder()
    b.add_variables(q * N + 1)
    t = q * N
    for j in range(q):
        A = np.zeros((p, q * N + 1))
        A[:, j * N : (j + 1) * N] = P.T
        A[:, t] = W[j]
        b.equal(A, np.zeros(p))
        b.nonneg(np.eye(q * N + 1)[j * N : (j + 1) * N], np.zeros(N))
        if norm == "l1":
            row = np.zeros(q * N + 1)
            row[j * N : (j + 1) * N] = 1.0
            b.less_equal(row[None, :], np.ones(1))
        else:
            start = 0
            rows = []
            for blk in blocks:
                row = np.zeros(q * N + 1)
                row[j * N + start : j * N + start + blk.shape[0]] = 1.0
                rows.append(row)
                start += blk.shape[0]
            b.less_equal(np.array(rows), np.ones(len(rows)))
    cost = np.zeros(q * N + 1)
    cost[t] = -1.0
    sol = solve_conic(b.build(q=cost))
    if sol.status != "solved" or sol.z is None:
        return None
    return max(float(sol.z[t]), 0.0)


def task_scale(
    system: WrenchSystem,
    edges: int,
    norm: str,
    task_matrix: FloatArray | None = None,
    task_wrenches: FloatArray | None = None,
) -> float | None:
    """The task measure: polytope when ``task_wrenches`` are given, else the ellipsoid (A = I by default)."""
    if task_wrenches is not None:
        return polytope_scale(system, task_wrenches, edges, norm)
    A = np.eye(system.p) if task_matrix is None else task_matrix
    return ellipsoid_scale(system, A, edges, norm)


def external_margin(system: WrenchSystem, edges: int, norm: str) -> float | None:
    """Largest disturbance along the spec's own load that the grasp resists per unit force [N per N].

    t = max{t : −t·ŵ ∈ W}, ŵ = S w_ext/‖S w_ext‖ the λ-scaled direction of the
    external wrench: ε restricted to the one direction that matters, so
    ``external_margin ≥ ε`` of the same norm.

    Raises
    ------
    ValueError
        When the external wrench is zero (no direction to measure along).
    """
    w = system.row_scale * system.external_wrench
    nw = float(np.linalg.norm(w))
    if nw == 0.0:
        raise ValueError("external_margin: the external wrench is zero (give object.mass or task.wrench)")
    return polytope_scale(system, (system.external_wrench / nw)[None, :], edges, norm)
