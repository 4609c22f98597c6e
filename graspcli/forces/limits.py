"""Joint-torque limits as linear limits on contact forces: τ = Jᵀ f.

A finger or leg with Jacobian J_i (its tip's velocity from its joint rates)
needs joint torques τ_i = J_iᵀ F_i to exert the tip wrench F_i (contract §2.2).
F_i is linear in the contact coordinates x_i, so ``τ_lo ≤ τ ≤ τ_hi`` becomes
rows of ``A x ≤ b`` in a :class:`~graspcli.forces.program.ForceProgram`; the
barrier objective takes the same rows as the DEXMART torque-slack blocks.

A Jacobian may be (d, n): the tip's linear velocity, so τ = Jᵀ f with f the
contact force; or (p, n): the tip twist [v; ω] (planar [vx, vy, ω]), so
τ = Jᵀ [f; m] with m the contact moment (soft contacts' mn about the normal).
Both in the same frame as the contact positions.
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from graspcli.typed import ArrayLike, FloatArray
from graspcli.wrench.system import WrenchSystem


def tip_wrench_basis(system: WrenchSystem, i: int, rows: int) -> FloatArray:
    """(rows, m_i): contact i's force (rows = d) or force-and-moment (rows = p) per unit x_i."""
    c = system.contacts[i]
    F = c.force_basis()
    d = c.position.size
    if rows == d:
        return F
    if rows != system.p:
        raise ValueError(f"jacobian of contact {i}: expected {d} or {system.p} rows, got {rows}")
    M = np.zeros((system.p - d, c.dim))
    if c.model.has_torsion:
        M[:, 3] = c.normal
    return np.vstack((F, M))


def torque_map(system: WrenchSystem, i: int, jacobian: ArrayLike) -> FloatArray:
    """(n_i, m) matrix T with τ_i = T x for the stacked contact coordinates x."""
    J = np.atleast_2d(np.asarray(jacobian, dtype=float))
    o = system.offsets
    T = np.zeros((J.shape[1], system.m))
    T[:, o[i] : o[i + 1]] = J.T @ tip_wrench_basis(system, i, J.shape[0])
    return T


def joint_torque_limits(
    system: WrenchSystem,
    jacobians: Mapping[int, ArrayLike],
    limits: Mapping[int, ArrayLike],
    names: Mapping[int, Sequence[str]] | None = None,
) -> tuple[FloatArray, FloatArray, tuple[str, ...]]:
    """Rows ``A x ≤ b`` for ``lo ≤ τ_i ≤ hi`` on every contact with a Jacobian.

    Parameters
    ----------
    jacobians : {contact index: (d or p, n_i) float}
    limits : {contact index: (n_i, 2) float}
        [lo, hi] per joint [N·m or N]; ±inf for an unlimited side.
    names : {contact index: n_i joint names}, optional

    Returns
    -------
    A : (r, m) float
    b : (r,) float
    labels : tuple of str
        ``"<joint> <= hi"`` / ``"<joint> >= lo"``, one per row.
    """
    rows, rhs, labels = [], [], []
    for i in sorted(jacobians):
        T = torque_map(system, i, jacobians[i])
        lim = np.asarray(limits[i], dtype=float).reshape(-1, 2)
        if lim.shape[0] != T.shape[0]:
            raise ValueError(f"torque_limits of contact {i}: expected {T.shape[0]} [lo, hi] pairs, got {lim.shape[0]}")
        jn = list(names[i]) if names and i in names else [f"contact{i}.joint{j}" for j in range(T.shape[0])]
        for j in range(T.shape[0]):
            lo, hi = lim[j]
            if np.isfinite(hi):
                rows.append(T[j])
                rhs.append(hi)
                labels.append(f"{jn[j]} <= {hi:g}")
            if np.isfinite(lo):
                rows.append(-T[j])
                rhs.append(-lo)
                labels.append(f"{jn[j]} >= {lo:g}")
    if not rows:
        return np.zeros((0, system.m)), np.zeros(0), ()
    return np.array(rows), np.array(rhs), tuple(labels)


def joint_torques(system: WrenchSystem, jacobians: Mapping[int, ArrayLike], x: ArrayLike) -> dict[int, FloatArray]:
    """τ_i = J_iᵀ F_i x_i for every contact with a Jacobian [N·m]."""
    x = np.asarray(x, dtype=float)
    return {i: torque_map(system, i, J) @ x for i, J in sorted(jacobians.items())}
