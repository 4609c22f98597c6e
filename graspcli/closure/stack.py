"""Force closure over a stack of wrench systems (all grasps of a unit of work).

:func:`force_closure_stack` gives, grasp by grasp, exactly the
:class:`ClosureResult` of :func:`graspcli.closure.force_closure` (the same
verdicts, margins and certificates, to the bit), with the per-grasp Python
taken out of the common case. Grasps are grouped by shape (planar or not,
and the model of each contact); for each group

1. the singular values of every λ-scaled grasp map come from one stacked
   SVD (the same LAPACK call per matrix as a single SVD);
2. the margin program of every full-rank grasp (:func:`margin_program`:
   variables (x, t), rows S G x = 0, aᵀx = k, x_i − t a_i ∈ FC_i) is laid
   out once as a dense (n, r, m + 1) stack whose entries are those the
   conic builder writes, and each grasp's CSC matrix is read off it
   directly, so clarabel receives the matrices the one-at-a-time path
   builds, without a per-grasp program build or dense-to-sparse conversion
   (together ~80 % of a closure decision's time);
3. the solution goes through the same verification and, where the margin
   is not positive, the same separation program as a single grasp
   (:func:`graspcli.closure.force_closure.closure_from_margin`).

Rank-deficient grasps and soft-linear contacts (whose cones need auxiliary
variables) take the one-at-a-time path.
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from graspcli.closure.force_closure import (
    ClosureResult,
    closure_from_margin,
    force_closure,
    grasp_rank,
    rank_deficient,
)
from graspcli.contact.models import ContactModel
from graspcli.typed import FloatArray
from graspcli.wrench.system import WrenchSystem


def _shape(system: WrenchSystem) -> tuple | None:
    """The group key of a system, or None when it takes the one-at-a-time path."""
    if any(c.model is ContactModel.SOFT_LINEAR for c in system.contacts):
        return None
    return (system.planar, tuple(c.model for c in system.contacts))


def margin_matrices(systems: Sequence[WrenchSystem]) -> tuple[FloatArray, FloatArray, tuple[tuple[str, int], ...]]:
    """Dense A (n, r, m + 1), b (r,) and the cones of the margin programs of same-shape systems.

    Row for row and entry for entry the ``A``, ``b`` of
    :func:`graspcli.closure.force_closure.margin_program` (the conic
    builder's ``b − A z ∈ K`` form): the equalities [S G | 0] z = 0 and
    [a | 0] z = k, then per contact the rows of ``−T M`` with M = [I | −e_n]
    selecting x_i − t a_i and T the cone's map of
    :func:`graspcli.contact.cones.add_primal_cone`.
    """
    s0 = systems[0]
    n, p, m, k = len(systems), s0.p, s0.m, s0.k
    cones: list[tuple[str, int]] = [("zero", p), ("zero", 1)]
    for c in s0.contacts:
        cones.append(("nonneg", 1) if c.model is ContactModel.FRICTIONLESS
                     else ("nonneg", 2) if c.planar else ("soc", c.dim))
    r = sum(d for _, d in cones)
    A = np.zeros((n, r, m + 1))
    b = np.zeros(r)
    A[:, :p, :m] = np.stack([s.torque_scaled_grasp_map for s in systems])
    A[:, p, :m] = s0.axis
    b[p] = float(k)
    row, t = p + 1, m
    for i, (c, o) in enumerate(zip(s0.contacts, s0.offsets)):
        mu = np.array([s.contacts[i].mu for s in systems])
        if c.model is ContactModel.FRICTIONLESS:  # fn − t ≥ 0
            A[:, row, o] = -1.0
            A[:, row, t] = 1.0
            row += 1
        elif c.planar:  # μ(fn − t) ± ft ≥ 0
            A[:, row, o], A[:, row, o + 1], A[:, row, t] = -1.0, -mu, mu
            A[:, row + 1, o], A[:, row + 1, o + 1], A[:, row + 1, t] = 1.0, -mu, mu
            row += 2
        elif c.model is ContactModel.POINT:  # (μ(fn − t), ft1, ft2) ∈ L³
            A[:, row, o + 2], A[:, row, t] = -mu, mu
            A[:, row + 1, o] = -1.0
            A[:, row + 2, o + 1] = -1.0
            row += 3
        else:  # soft: (fn − t, ft1/μ, ft2/μ, mn/μt) ∈ L⁴
            mt = np.array([s.contacts[i].mu_torsion for s in systems])
            A[:, row, o + 2], A[:, row, t] = -1.0, 1.0
            A[:, row + 1, o] = -(1 / mu)
            A[:, row + 2, o + 1] = -(1 / mu)
            A[:, row + 3, o + 3] = -(1 / mt)
            row += 4
    return A, b, tuple(cones)


def _solve_group(systems: list[WrenchSystem]) -> list[ClosureResult]:
    """The ClosureResult of every system of one shape."""
    from graspcli.conic.clarabel_ import CSC, solve_sparse

    stack = np.stack([s.scaled_grasp_map for s in systems])
    U, sv, Vt = np.linalg.svd(stack, full_matrices=True)
    out: list[ClosureResult | None] = [None] * len(systems)
    full = []
    for j, s in enumerate(systems):
        rank, sv_full, Uj = grasp_rank(s, (U[j], sv[j], Vt[j]))
        if rank < s.p:
            out[j] = rank_deficient(s, rank, sv_full, Uj)
        else:
            full.append((j, rank, sv_full))
    if full:
        A, b, cones = margin_matrices([systems[j] for j, _, _ in full])
        nvar = A.shape[2]
        q = np.zeros(nvar)
        q[-1] = -1.0
        P = CSC(np.zeros((nvar, nvar)))  # a linear objective
        for (j, rank, sv_full), Aj in zip(full, A):
            sol = solve_sparse(P, q, CSC(Aj), b, cones)
            out[j] = closure_from_margin(systems[j], rank, sv_full, sol)
    return out  # type: ignore[return-value]


def force_closure_stack(systems: Sequence[WrenchSystem]) -> list[ClosureResult]:
    """One :class:`ClosureResult` per wrench system, in input order: :func:`force_closure`'s, grouped by shape.

    Parameters
    ----------
    systems : sequence of WrenchSystem, length n
        The grasps of one unit; they may differ in contact count and model.

    Returns
    -------
    list of ClosureResult, length n
    """
    systems = list(systems)
    out: list[ClosureResult | None] = [None] * len(systems)
    groups: dict[tuple, list[int]] = {}
    for i, s in enumerate(systems):
        key = _shape(s)
        if key is None:
            out[i] = force_closure(s)
        else:
            groups.setdefault(key, []).append(i)
    for idx in groups.values():
        for i, result in zip(idx, _solve_group([systems[i] for i in idx])):
            out[i] = result
    return out  # type: ignore[return-value]


__all__ = ["force_closure_stack", "margin_matrices"]
