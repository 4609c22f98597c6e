"""Friction cones FC_i: membership depth, dual cones, LMI blocks, linearisation.

All functions take the contact's force coordinates ``x_i`` in the order of
:class:`~graspcli.contact.models.ContactModel` and never depend on the pose,
so they are shared by grasps, feet and cables.

Depth. For every model the cone axis ``a_i`` is the unit normal force, and
``depth(x_i) = max{t : x_i - t·a_i ∈ FC_i}``. For the point and soft models
this is λmin(P_i(x_i)), the smallest eigenvalue of the MLS LMI block, so a
positive depth is strict interiority.

Dual depth. The dual cone FC_i* = {y : y·x ≥ 0 ∀ x ∈ FC_i}; its depth
``h(y) = min{y·x : x ∈ FC_i, fn = 1}`` is ≥ 0 exactly on FC_i* and is the
least work a unit-normal cone force can do against y.
"""
from __future__ import annotations

import math

import numpy as np

from graspcli.contact.models import Contact, ContactModel
from graspcli.typed import ArrayLike, FloatArray


def _split(contact: Contact, x: FloatArray) -> tuple[FloatArray, float, float]:
    """(tangential part, normal part, torsional part) of x_i."""
    if contact.model is ContactModel.FRICTIONLESS:
        return np.zeros(0), float(x[0]), 0.0
    if contact.planar:
        return x[:1], float(x[1]), 0.0
    mn = float(x[3]) if contact.model.has_torsion else 0.0
    return x[:2], float(x[2]), mn


def cone_depth(contact: Contact, x: ArrayLike) -> float:
    """Depth of ``x_i`` inside FC_i [N]: ≥ 0 iff inside, > 0 iff strictly inside."""
    ft, fn, mn = _split(contact, np.asarray(x, dtype=float))
    m = contact.model
    if m is ContactModel.FRICTIONLESS:
        return fn
    t = float(np.linalg.norm(ft))
    if m is ContactModel.POINT:
        return fn - t / contact.mu
    if m is ContactModel.SOFT:
        return fn - math.hypot(t / contact.mu, mn / contact.mu_torsion)
    return fn - (t / contact.mu + abs(mn) / contact.mu_torsion)


def dual_depth(contact: Contact, y: ArrayLike) -> float:
    """``h(y) = min{y·x : x ∈ FC_i, fn = 1}``; y ∈ FC_i* iff h(y) ≥ 0."""
    yt, yn, ym = _split(contact, np.asarray(y, dtype=float))
    m = contact.model
    if m is ContactModel.FRICTIONLESS:
        return yn
    t = float(np.linalg.norm(yt))
    if m is ContactModel.POINT:
        return yn - contact.mu * t
    if m is ContactModel.SOFT:
        return yn - math.hypot(contact.mu * t, contact.mu_torsion * ym)
    return yn - max(contact.mu * t, contact.mu_torsion * abs(ym))


def friction_use(contact: Contact, x: ArrayLike, unloaded: float = 0.0) -> float:
    """Cone use in [0, 1]: ‖ft‖/(μ fn) for point, the cone's left side over fn for soft.

    Contacts with ``fn <= unloaded`` [N] report 0 (no load, nothing used).
    """
    x = np.asarray(x, dtype=float)
    _, fn, _ = _split(contact, x)
    if contact.model is ContactModel.FRICTIONLESS or fn <= unloaded or fn <= 0.0:
        return 0.0
    use = (fn - cone_depth(contact, x)) / fn
    return float(min(max(use, 0.0), 1.0))


def lmi_block(contact: Contact, x: ArrayLike) -> np.ndarray:
    """The MLS §5.2 LMI block P_i(x_i) (P_i ⪰ 0 ⇔ x_i ∈ FC_i).

    frictionless: [[fn]]; point: [[fn + ft1/μ, ft2/μ], [ft2/μ, fn − ft1/μ]];
    soft: the Hermitian [[fn + ft1/μ, ft2/μ − j·mn/μt], [ft2/μ + j·mn/μt, fn − ft1/μ]].
    Planar point contacts give [[fn + ft/μ, 0], [0, fn − ft/μ]].

    Raises
    ------
    ValueError
        For ``soft-linear``, whose cone is polyhedral in (‖ft‖, mn) and has no
        2×2 LMI block.
    """
    x = np.asarray(x, dtype=float)
    m = contact.model
    if m is ContactModel.FRICTIONLESS:
        return np.array([[x[0]]])
    if m is ContactModel.SOFT_LINEAR:
        raise ValueError("the soft-linear cone has no 2x2 LMI block")
    mu = contact.mu
    if contact.planar:
        ft, fn = x
        return np.array([[fn + ft / mu, 0.0], [0.0, fn - ft / mu]])
    ft1, ft2, fn = x[:3]
    if m is ContactModel.POINT:
        return np.array([[fn + ft1 / mu, ft2 / mu], [ft2 / mu, fn - ft1 / mu]])
    j = x[3] / contact.mu_torsion
    return np.array([[fn + ft1 / mu, ft2 / mu - 1j * j], [ft2 / mu + 1j * j, fn - ft1 / mu]])


def primitive_forces(contact: Contact, edges: int) -> FloatArray:
    """Unit-normal force primitives of the linearised cone, (E', m_i).

    Edge k is ``n + μ(cos θk·t1 + sin θk·t2)``, θk = 2πk/E, with its tip on the
    true cone boundary (an inscribed pyramid). Soft contacts add the two pure
    torsion primitives ``fn = 1, mn = ±μt`` (contract §4). Planar point
    contacts have the two edges ``n ± μ t``; frictionless contacts the normal.
    """
    m = contact.model
    if m is ContactModel.FRICTIONLESS:
        return np.ones((1, 1))
    mu = contact.mu
    if contact.planar:
        return np.array([[mu, 1.0], [-mu, 1.0]])
    if edges < 3:
        raise ValueError(f"cone_edges: expected at least 3, got {edges}")
    th = 2.0 * np.pi * np.arange(edges) / edges
    prim = np.zeros((edges, contact.dim))
    prim[:, 0] = mu * np.cos(th)
    prim[:, 1] = mu * np.sin(th)
    prim[:, 2] = 1.0
    if m.has_torsion:
        tors = np.zeros((2, 4))
        tors[:, 2] = 1.0
        tors[:, 3] = [contact.mu_torsion, -contact.mu_torsion]
        prim = np.vstack((prim, tors))
    return prim
