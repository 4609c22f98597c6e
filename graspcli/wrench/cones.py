"""Exact friction cones as conic constraints on an affine argument.

``add_primal_cone(builder, contact, M, c)`` constrains ``v = M z + c ∈ FC_i``;
``add_dual_cone`` constrains ``v ∈ FC_i*``. Passing ``M`` lets one function
serve plain force variables (M selects x_i), shrunk cones (``x_i − t a_i``,
for closure margins) and dual problems (``G_iᵀ u − s a_i``).

Second-order-cone forms (MLS §5.2; the LMIs P_i ⪰ 0 are equivalent):

* point: (μ fn, ft1, ft2) ∈ SOC₃;  dual: (yn, μ yt1, μ yt2) ∈ SOC₃
* soft:  (fn, ft1/μ, ft2/μ, mn/μt) ∈ SOC₄;  dual: (yn, μ yt1, μ yt2, μt ym) ∈ SOC₄
* soft-linear: ‖ft‖ ≤ μ u, |mn| ≤ μt (fn − u) with one auxiliary u;
  dual: (yn, μ yt) ∈ SOC₃ and yn ≥ μt |ym|
* frictionless: fn ≥ 0;  planar point: μ fn ± ft ≥ 0 (self-dual up to μ ↔ 1/μ)
"""
from __future__ import annotations

import numpy as np

from graspcli.conic.program import ConicBuilder
from graspcli.contact.models import Contact, ContactModel
from graspcli.typed import FloatArray


def add_primal_cone(builder: ConicBuilder, contact: Contact, M: FloatArray, c: FloatArray | None = None) -> None:
    """Constrain ``M z + c ∈ FC_i`` (M is (m_i, n) over the builder's variables)."""
    M = np.asarray(M, dtype=float)
    c = np.zeros(M.shape[0]) if c is None else np.asarray(c, dtype=float)
    mdl, mu = contact.model, contact.mu
    if mdl is ContactModel.FRICTIONLESS:
        builder.nonneg(M, c)
    elif contact.planar:
        T = np.array([[1.0, mu], [-1.0, mu]])  # μ fn ± ft ≥ 0
        builder.nonneg(T @ M, T @ c)
    elif mdl is ContactModel.POINT:
        T = np.array([[0.0, 0.0, mu], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
        builder.in_soc(T @ M, T @ c)
    elif mdl is ContactModel.SOFT:
        mt = contact.mu_torsion
        T = np.array([[0.0, 0.0, 1.0, 0.0], [1 / mu, 0.0, 0.0, 0.0], [0.0, 1 / mu, 0.0, 0.0], [0.0, 0.0, 0.0, 1 / mt]])
        builder.in_soc(T @ M, T @ c)
    else:  # soft-linear: ‖ft‖ ≤ μ u and |mn| ≤ μt (fn − u)
        u = builder.add_variables(1)
        n = builder.n
        Mp = np.zeros((M.shape[0], n))
        Mp[:, : M.shape[1]] = M
        eu = np.zeros(n)
        eu[u] = 1.0
        builder.in_soc(np.vstack((mu * eu, Mp[0], Mp[1])), np.array([0.0, c[0], c[1]]))
        mt = contact.mu_torsion
        rows = np.vstack((mt * (Mp[2] - eu) - Mp[3], mt * (Mp[2] - eu) + Mp[3]))
        builder.nonneg(rows, np.array([mt * c[2] - c[3], mt * c[2] + c[3]]))


def add_dual_cone(builder: ConicBuilder, contact: Contact, M: FloatArray, c: FloatArray | None = None) -> None:
    """Constrain ``M z + c ∈ FC_i*`` (the dual cone)."""
    M = np.asarray(M, dtype=float)
    c = np.zeros(M.shape[0]) if c is None else np.asarray(c, dtype=float)
    mdl, mu = contact.model, contact.mu
    if mdl is ContactModel.FRICTIONLESS:
        builder.nonneg(M, c)
    elif contact.planar:
        T = np.array([[-mu, 1.0], [mu, 1.0]])  # yn ∓ μ yt ≥ 0
        builder.nonneg(T @ M, T @ c)
    elif mdl is ContactModel.POINT:
        T = np.array([[0.0, 0.0, 1.0], [mu, 0.0, 0.0], [0.0, mu, 0.0]])
        builder.in_soc(T @ M, T @ c)
    elif mdl is ContactModel.SOFT:
        T = np.array([[0.0, 0.0, 1.0, 0.0], [mu, 0.0, 0.0, 0.0], [0.0, mu, 0.0, 0.0], [0.0, 0.0, 0.0, contact.mu_torsion]])
        builder.in_soc(T @ M, T @ c)
    else:
        T = np.array([[0.0, 0.0, 1.0, 0.0], [mu, 0.0, 0.0, 0.0], [0.0, mu, 0.0, 0.0]])
        builder.in_soc(T @ M, T @ c)
        mt = contact.mu_torsion
        R = np.array([[0.0, 0.0, 1.0, -mt], [0.0, 0.0, 1.0, mt]])
        builder.nonneg(R @ M, R @ c)
