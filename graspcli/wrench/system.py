"""Wrench systems: contacts + reference point + external wrench → grasp map G.

A grasp, a legged stance and a cable robot are all the same object here: a
set of unilateral force sources (contacts, feet, cables as frictionless
contacts along the cable) acting on one rigid body, whose wrenches about a
reference point must balance the external wrench:

.. math::  G x = -w_{ext},\\quad x_i \\in FC_i  \\qquad (\\text{MLS eq. 5.13})

with ``G = [G_1 … G_k]`` and ``G_i = Ad^T_{g_{oc_i}^{-1}} B_i`` (MLS §5.2).

Surface contacts (``model: patch``) are solved as their four corner point
contacts (:mod:`graspcli.contact.patch`): ``contacts`` holds the corners,
``sources`` the contacts as given and ``patches`` where each patch's corners are.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from graspcli.contact.models import Contact
from graspcli.contact.patch import expand_patches
from graspcli.geometry.se3 import skew
from graspcli.typed import ArrayLike, FloatArray, frozen


def _cross2(r: FloatArray, f: FloatArray) -> FloatArray:
    """z-component of r × f for (2,) r and (2, n) f."""
    return r[0] * f[1] - r[1] * f[0]


def contact_grasp_map(contact: Contact, reference_point: FloatArray) -> FloatArray:
    """G_i (p, m_i): wrench on the body about ``reference_point`` per unit x_i."""
    B = contact.force_basis()  # (d, m_i) force part
    r = contact.position - reference_point
    if contact.planar:
        return np.vstack((B, _cross2(r, B)[None, :]))
    torque = skew(r) @ B
    if contact.model.has_torsion:
        torque[:, 3] = contact.normal  # mn is a moment about n
    return np.vstack((B, torque))


def prime_grasp_maps(systems: Sequence["WrenchSystem"]) -> None:
    """Compute the grasp maps of many spatial systems at once, each cached as its own ``grasp_map``
    (with ``row_scale``, ``col_scale`` and ``scaled_grasp_map``).

    Systems of one contact layout (the same models in the same order) share
    one stacked product r̂ B per contact slot: ``np.matmul`` on a stack runs
    the 2-D product matrix by matrix, so every G is bit for bit the one
    :func:`contact_grasp_map` builds alone (a stacked ``einsum`` is not).
    Planar systems, systems whose map is already computed, and a layout
    with a single system are left to the property.
    """
    groups: dict[tuple, list[WrenchSystem]] = {}
    for s in systems:
        if not s.planar and "grasp_map" not in s.__dict__:
            groups.setdefault(tuple(c.model for c in s.contacts), []).append(s)
    for models, group in groups.items():
        if len(group) < 2:
            continue
        blocks, torsion = [], []
        m0 = 0
        bases = [s._force_bases for s in group]  # built once per system, kept for its contact_forces
        for j, model in enumerate(models):
            contacts = [s.contacts[j] for s in group]
            B = np.array([b[j] for b in bases])  # (N, 3, m_j)
            r = np.array([c.position for c in contacts]) - np.array([s.reference_point for s in group])
            S = np.zeros((len(group), 3, 3))  # skew(r) of each, entry for entry
            S[:, 0, 1], S[:, 0, 2] = -r[:, 2], r[:, 1]
            S[:, 1, 0], S[:, 1, 2] = r[:, 2], -r[:, 0]
            S[:, 2, 0], S[:, 2, 1] = -r[:, 1], r[:, 0]
            torque = np.matmul(S, B)
            if model.has_torsion:
                torque[:, :, 3] = [c.normal for c in contacts]  # mn is a moment about n
                torsion.append(m0 + 3)
            blocks.append(np.concatenate((B, torque), axis=1))
            m0 += B.shape[2]
        G = np.concatenate(blocks, axis=2)
        lam = np.array([s.torque_length for s in group])
        rows = np.ones((len(group), 6))
        rows[:, 3:] = (1.0 / lam)[:, None]
        cols = np.ones((len(group), m0))
        cols[:, torsion] = lam[:, None]
        scaled = rows[:, :, None] * G * cols[:, None, :]  # elementwise, in the property's order
        for i, s in enumerate(group):  # what the cached properties would hold
            s.__dict__.update(grasp_map=frozen(G[i]), row_scale=frozen(rows[i]), col_scale=frozen(cols[i]),
                              scaled_grasp_map=frozen(scaled[i]))


@dataclass(frozen=True)
class WrenchSystem:
    """Force sources on one rigid body, in the body frame.

    Parameters
    ----------
    contacts : sequence of Contact
        All planar or all spatial.
    external_wrench : (p,) float
        w_ext about ``reference_point``: [f; τ] [N, N·m] (planar [fx, fy, tz]).
        The contacts must supply ``G x = -w_ext``.
    reference_point : (d,) float
        Torque reference point (the body's centre of mass) [m].
    torque_length : float
        λ, the length that turns torques into forces for quality metrics [m].

    Attributes
    ----------
    sources : tuple of Contact
        The contacts as given; ``contacts`` replaces every patch among them by
        its four corner contacts (the same tuple when there is none).
    patches : tuple of (int, int)
        Per patch, in order: its index in ``sources`` and the index of its
        first corner in ``contacts`` (the corners are consecutive).
    """

    contacts: tuple[Contact, ...]
    external_wrench: FloatArray
    reference_point: FloatArray
    torque_length: float = 1.0
    planar: bool = field(init=False)
    sources: tuple[Contact, ...] = field(init=False, repr=False)
    patches: tuple[tuple[int, int], ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        sources = tuple(self.contacts)
        contacts, patches = expand_patches(sources)
        if not patches:
            contacts = sources
        if not contacts:
            raise ValueError("contacts: expected at least one contact")
        planar = contacts[0].planar
        if any(c.planar != planar for c in contacts):
            raise ValueError("contacts: mixes planar and spatial contacts")
        d, p = (2, 3) if planar else (3, 6)
        ref = np.asarray(self.reference_point, dtype=float)
        if ref.shape != (d,):
            raise ValueError(f"reference_point: expected a {d}-vector, got shape {ref.shape}")
        w = np.asarray(self.external_wrench, dtype=float)
        if w.shape != (p,):
            raise ValueError(f"external_wrench: expected a {p}-vector, got shape {w.shape}")
        if not (np.isfinite(self.torque_length) and self.torque_length > 0):
            raise ValueError(f"torque_length: expected a positive length, got {self.torque_length}")
        object.__setattr__(self, "contacts", contacts)
        object.__setattr__(self, "sources", sources)
        object.__setattr__(self, "patches", patches)
        object.__setattr__(self, "reference_point", frozen(ref))
        object.__setattr__(self, "external_wrench", frozen(w))
        object.__setattr__(self, "torque_length", float(self.torque_length))
        object.__setattr__(self, "planar", planar)

    # -- sizes and layout -------------------------------------------------
    @property
    def k(self) -> int:
        """Number of contacts."""
        return len(self.contacts)

    @property
    def p(self) -> int:
        """Wrench dimension: 6 spatial, 3 planar."""
        return 3 if self.planar else 6

    @cached_property
    def offsets(self) -> tuple[int, ...]:
        """Start of each x_i in the stacked x; ``offsets[-1] == m``."""
        return tuple(int(v) for v in np.concatenate(([0], np.cumsum([c.dim for c in self.contacts]))))

    @property
    def m(self) -> int:
        """Total number of force coordinates."""
        return self.offsets[-1]

    def blocks(self, x: ArrayLike) -> list[FloatArray]:
        """Split a stacked (m,) x into the per-contact x_i."""
        x = np.asarray(x, dtype=float)
        o = self.offsets
        return [x[o[i] : o[i + 1]] for i in range(self.k)]

    @cached_property
    def normal_indices(self) -> FloatArray:
        """(k,) int: index of each fn in the stacked x."""
        idx = np.array([o + c.normal_index for o, c in zip(self.offsets, self.contacts)], dtype=np.int64)
        idx.setflags(write=False)
        return idx

    @cached_property
    def axis(self) -> FloatArray:
        """(m,) stacked cone axes a (1 at each fn, 0 elsewhere)."""
        a = np.zeros(self.m)
        a[self.normal_indices] = 1.0
        return frozen(a)

    # -- grasp maps -------------------------------------------------------
    @cached_property
    def grasp_map(self) -> FloatArray:
        """G (p, m) in the body frame, torques about the reference point."""
        return frozen(np.hstack([contact_grasp_map(c, self.reference_point) for c in self.contacts]))

    @cached_property
    def row_scale(self) -> FloatArray:
        """(p,) 1 on force rows, 1/λ on torque rows."""
        s = np.ones(self.p)
        s[self.p // 2 + (1 if self.planar else 0) :] = 1.0 / self.torque_length
        return frozen(s)

    @cached_property
    def col_scale(self) -> FloatArray:
        """(m,) λ on every soft contact's moment coordinate, 1 elsewhere."""
        s = np.ones(self.m)
        for o, c in zip(self.offsets, self.contacts):
            if c.model.has_torsion:
                s[o + 3] = self.torque_length
        return frozen(s)

    @cached_property
    def torque_scaled_grasp_map(self) -> FloatArray:
        """G with torque rows divided by λ: (p, m) float [N per N; torques in N·m/λ]. Computed once."""
        return frozen(self.row_scale[:, None] * self.grasp_map)

    @cached_property
    def scaled_grasp_map(self) -> FloatArray:
        """Dimensionless G: torques divided by λ, soft moments taken as mn/λ [N per N]."""
        return frozen(self.row_scale[:, None] * self.grasp_map * self.col_scale[None, :])

    def wrench(self, x: ArrayLike) -> FloatArray:
        """Net contact wrench G x (p,)."""
        return self.grasp_map @ np.asarray(x, dtype=float)

    def residual(self, x: ArrayLike) -> float:
        """‖G x + w_ext‖: how far x is from balancing the external wrench."""
        return float(np.linalg.norm(self.wrench(x) + self.external_wrench))

    def contact_forces(self, x: ArrayLike) -> FloatArray:
        """(k, d) contact forces in the body frame [N]."""
        return np.array([B @ xi for B, xi in zip(self._force_bases, self.blocks(x))])

    @cached_property
    def _force_bases(self) -> tuple[FloatArray, ...]:
        """Each contact's :meth:`~graspcli.contact.models.Contact.force_basis`, built once (read-only)."""
        bases = tuple(c.force_basis() for c in self.contacts)
        for B in bases:
            B.setflags(write=False)
        return bases

    # -- transformations -------------------------------------------------
    def moved(self, rotation: ArrayLike, translation: ArrayLike) -> "WrenchSystem":
        """The same system after a rigid motion of the whole body and its contacts."""
        R = np.asarray(rotation, dtype=float)
        t = np.asarray(translation, dtype=float)
        w = self.external_wrench
        if self.planar:
            w2 = np.concatenate((R @ w[:2], w[2:]))
        else:
            w2 = np.concatenate((R @ w[:3], R @ w[3:]))
        return WrenchSystem(
            contacts=tuple(c.moved(R, t) for c in self.sources),
            external_wrench=w2,
            reference_point=R @ self.reference_point + t,
            torque_length=self.torque_length,
        )

    def friction_scaled(self, factor: float) -> "WrenchSystem":
        """The same system with every contact's μ and μt multiplied by ``factor`` (patches before expansion)."""
        return self.with_contacts(tuple(c.friction_scaled(factor) for c in self.sources))

    def with_contacts(self, contacts: tuple[Contact, ...]) -> "WrenchSystem":
        """The same body and load with other contacts (patches among them are expanded again)."""
        return WrenchSystem(contacts, self.external_wrench, self.reference_point, self.torque_length)
