"""Friction cones FC_i: depth, dual cones, support, LMI blocks, linearisation, conic constraints.

All functions take the contact's force coordinates ``x_i`` in the order of
:class:`~graspcli.contact.models.ContactModel` and never depend on the pose,
so they are shared by grasps, feet and cables.

Depth. For every model the cone axis ``a_i`` is the unit normal force, and
``depth(x_i) = max{t : x_i - t·a_i ∈ FC_i}``. For the point and soft models
this is λmin(P_i(x_i)), the smallest eigenvalue of the MLS LMI block, so a
positive depth is strict interiority.

Dual depth. The dual cone FC_i* = {y : y·x ≥ 0 ∀ x ∈ FC_i}; its depth
``h(y) = min{y·x : x ∈ FC_i, fn = 1}`` is ≥ 0 exactly on FC_i* and is the
least work a unit-normal cone force can do against y; its mirror
:func:`slice_support` is the support function of the slice {x ∈ FC_i : fn = 1}.

Conic constraints. ``add_primal_cone(builder, contact, M, c)`` constrains
``v = M z + c ∈ FC_i``; ``add_dual_cone`` constrains ``v ∈ FC_i*``. Passing
``M`` lets one function serve plain force variables (M selects x_i), shrunk
cones (``x_i − t a_i``, for closure margins) and dual problems
(``G_iᵀ u − s a_i``). Second-order-cone forms (MLS §5.2; the LMIs P_i ⪰ 0
are equivalent):

* point: (μ fn, ft1, ft2) ∈ SOC₃;  dual: (yn, μ yt1, μ yt2) ∈ SOC₃
* soft:  (fn, ft1/μ, ft2/μ, mn/μt) ∈ SOC₄;  dual: (yn, μ yt1, μ yt2, μt ym) ∈ SOC₄
* soft-linear: ‖ft‖ ≤ μ u, |mn| ≤ μt (fn − u) with one auxiliary u;
  dual: (yn, μ yt) ∈ SOC₃ and yn ≥ μt |ym|
* frictionless: fn ≥ 0;  planar point: μ fn ± ft ≥ 0 (self-dual up to μ ↔ 1/μ)

This module and :mod:`graspcli.contact.models` are the only places that
branch on the contact model; everyone else asks them.
"""
from __future__ import annotations

import math

import numpy as np

from graspcli.conic.program import ConicBuilder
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
    return _depth(contact, *_split(contact, np.asarray(x, dtype=float)))


def _depth(contact: Contact, ft: FloatArray, fn: float, mn: float) -> float:
    m = contact.model
    if m is ContactModel.FRICTIONLESS:
        return fn
    t = math.sqrt(ft.dot(ft))  # what np.linalg.norm computes for a vector, bit for bit, without its checks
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


def friction_use(contact: Contact, x: ArrayLike, unloaded: float = 0.0, *, tangential_only: bool = False) -> float:
    """Cone use of ``x_i`` [-]: how much of the friction cone the force takes.

    By default the use in [0, 1] on the exact cone: ‖ft‖/(μ fn) for point
    contacts, the cone's left side over fn for soft ones (1 on the boundary).
    With ``tangential_only`` the tangential ratio ‖ft‖/(μ fn) alone, torsion
    ignored and not clipped: a force solved on a linearised pyramid may
    exceed 1 (the pyramid's corners reach √2 μ fn).

    Frictionless contacts and contacts with ``fn <= unloaded`` [N] (or
    fn ≤ 0) report 0 (no load, nothing used).
    """
    ft, fn, mn = _split(contact, np.asarray(x, dtype=float))
    if contact.model is ContactModel.FRICTIONLESS or fn <= unloaded or fn <= 0.0:
        return 0.0
    if tangential_only:
        return float(np.linalg.norm(ft) / (contact.mu * fn))
    return _use(fn, _depth(contact, ft, fn, mn))


def _use(fn: float, depth: float) -> float:
    return float(min(max((fn - depth) / fn, 0.0), 1.0))


def cone_state(contact: Contact, x: ArrayLike, unloaded: float = 0.0) -> tuple[float, float]:
    """(:func:`cone_depth`, :func:`friction_use` with ``unloaded``) of ``x_i`` in one pass: the same two numbers."""
    ft, fn, mn = _split(contact, np.asarray(x, dtype=float))
    depth = _depth(contact, ft, fn, mn)
    if contact.model is ContactModel.FRICTIONLESS or fn <= unloaded or fn <= 0.0:
        return depth, 0.0
    return depth, _use(fn, depth)


def critical_friction(contact: Contact, x: ArrayLike) -> float:
    """The smallest μ [-] at which ``x_i`` lies in the contact's cone, the ratio μt/μ kept.

    With r = μt/μ: ‖ft‖/fn for point contacts, sqrt(‖ft‖² + (mn/r)²)/fn for
    soft ones, (‖ft‖ + |mn|/r)/fn for soft-linear ones (x_i is strictly
    inside for every larger μ). ``inf`` when fn ≤ 0 and the force is not
    zero; a frictionless contact gives 0 when fn ≥ 0 and ``inf`` otherwise.
    """
    ft, fn, mn = _split(contact, np.asarray(x, dtype=float))
    if contact.model is ContactModel.FRICTIONLESS:
        return 0.0 if fn >= 0.0 else math.inf
    t = float(np.linalg.norm(ft))
    if contact.model.has_torsion:
        r = contact.mu_torsion / contact.mu
        t = math.hypot(t, mn / r) if contact.model is ContactModel.SOFT else t + abs(mn) / r
    if fn <= 0.0:
        return 0.0 if (t == 0.0 and fn == 0.0) else math.inf
    return t / fn


def dual_critical_friction(contact: Contact, y: ArrayLike) -> float:
    """The largest μ [-] at which ``y`` lies in the dual cone FC_i*, the ratio μt/μ kept.

    ``y·x ≥ 0`` for every x in FC_i(μ) exactly when μ is at most this:
    yn/‖yt‖ for point contacts, yn/sqrt(‖yt‖² + (r ym)²) for soft ones,
    yn/max(‖yt‖, r|ym|) for soft-linear ones (r = μt/μ); ``inf`` when y has
    no tangential part and yn ≥ 0, ``-inf`` when yn < 0 (in no dual cone).
    A frictionless contact gives ``inf`` when yn ≥ 0, else ``-inf``.
    """
    yt, yn, ym = _split(contact, np.asarray(y, dtype=float))
    if yn < 0.0:
        return -math.inf
    if contact.model is ContactModel.FRICTIONLESS:
        return math.inf
    t = float(np.linalg.norm(yt))
    if contact.model.has_torsion:
        r = contact.mu_torsion / contact.mu
        t = math.hypot(t, r * ym) if contact.model is ContactModel.SOFT else max(t, r * abs(ym))
    return math.inf if t == 0.0 else yn / t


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
    if not m.has_lmi_block:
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


def lmi_barrier_weights(contact: Contact) -> tuple[FloatArray, FloatArray]:
    """The weights of tr P_i and det P_i in the contact's force coordinates, each (m_i,).

    ``tr P_i(x_i) = trace · x_i`` and, for frictional contacts,
    ``det P_i(x_i) = fn² − Σ_j inv_s2_j x_j²`` (inv_s2 = 1/μ² on the
    tangential coordinates, 1/μt² on the moment, 0 on fn); a frictionless
    block is [[fn]] (trace 1, no quadratic part). The layout of the barrier
    ``tr P − log det P`` of the analytic-centre quality (MLS §5.5).

    Raises
    ------
    ValueError
        For ``soft-linear``, which has no LMI block.
    """
    if not contact.model.has_lmi_block:
        raise ValueError("the soft-linear cone has no LMI block")
    trace = np.zeros(contact.dim)
    inv_s2 = np.zeros(contact.dim)
    ni = contact.normal_index
    if contact.model is ContactModel.FRICTIONLESS:
        trace[ni] = 1.0
    else:
        trace[ni] = 2.0
        for j in range(contact.dim):
            if j != ni:
                s = contact.mu_torsion if (contact.model.has_torsion and j == 3) else contact.mu
                inv_s2[j] = 1.0 / s**2
    return trace, inv_s2


def slice_support(contact: Contact, y: FloatArray) -> tuple[float, FloatArray]:
    """max{y·x : x ∈ FC_i, fn = 1} and a maximiser x (m_i,), in closed form.

    The support function of the cone's unit-normal slice, ``y`` (m_i,) in the
    contact's force coordinates. The value equals ``-dual_depth(contact, -y)``;
    the maximiser puts the tangential (and torsional) part on the slice's
    boundary along y.
    """
    m = contact.model
    x = np.zeros(contact.dim)
    x[contact.normal_index] = 1.0
    if m is ContactModel.FRICTIONLESS:
        return float(y[0]), x
    mu = contact.mu
    if contact.planar:
        s = 1.0 if y[0] >= 0 else -1.0
        x[0] = s * mu
        return float(y[1] + mu * abs(y[0])), x
    yt = y[:2]
    yn = float(y[2])
    nt = float(np.linalg.norm(yt))
    if m is ContactModel.POINT:
        if nt > 0:
            x[:2] = mu * yt / nt
        return yn + mu * nt, x
    mt = contact.mu_torsion
    if m is ContactModel.SOFT:  # (ft/μ, mn/μt) in the unit disc
        z = np.array([mu * yt[0], mu * yt[1], mt * y[3]])
        nz = float(np.linalg.norm(z))
        if nz > 0:
            x[0], x[1], x[3] = mu * z[0] / nz, mu * z[1] / nz, mt * z[2] / nz
        return yn + nz, x
    # soft-linear: ‖ft‖/μ + |mn|/μt ≤ 1, a double cone: the best is a vertex
    if mu * nt >= mt * abs(y[3]):
        if nt > 0:
            x[:2] = mu * yt / nt
        return yn + mu * nt, x
    x[3] = mt * np.sign(y[3])
    return yn + mt * abs(float(y[3])), x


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


# -- exact cones as conic constraints -------------------------------------------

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
    mdl, mu = contact.model, contact.mu
    # T @ c of c = 0 is 0 (+0.0 in every row): no product to form for the common call without an offset
    if mdl is ContactModel.FRICTIONLESS:
        builder.nonneg(M, np.zeros(M.shape[0]) if c is None else np.asarray(c, dtype=float))
        return
    if contact.planar:
        T = np.array([[-mu, 1.0], [mu, 1.0]])  # yn ∓ μ yt ≥ 0
    elif mdl is ContactModel.POINT:
        T = np.array([[0.0, 0.0, 1.0], [mu, 0.0, 0.0], [0.0, mu, 0.0]])
    elif mdl is ContactModel.SOFT:
        T = np.array([[0.0, 0.0, 1.0, 0.0], [mu, 0.0, 0.0, 0.0], [0.0, mu, 0.0, 0.0], [0.0, 0.0, 0.0, contact.mu_torsion]])
    else:
        T = np.array([[0.0, 0.0, 1.0, 0.0], [mu, 0.0, 0.0, 0.0], [0.0, mu, 0.0, 0.0]])
    Tc = np.zeros(T.shape[0]) if c is None else T @ np.asarray(c, dtype=float)
    if contact.planar:
        builder.nonneg(T @ M, Tc)
        return
    builder.in_soc(T @ M, Tc)
    if mdl not in (ContactModel.POINT, ContactModel.SOFT):
        mt = contact.mu_torsion
        R = np.array([[0.0, 0.0, 1.0, -mt], [0.0, 0.0, 1.0, mt]])
        builder.nonneg(R @ M, np.zeros(2) if c is None else R @ np.asarray(c, dtype=float))
