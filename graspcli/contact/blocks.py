"""What each contact model contributes to a force program: LMI blocks, Lorentz maps, pyramid facets.

The force programs of :mod:`graspcli.forces` never branch on the contact
model; they ask this module.

- :func:`lorentz_map` (:func:`lorentz_maps` for a stack of contacts): the map x_i ↦ z_i = (u, s1, s2, s3) of a contact's
  2×2 block of the MLS LMI (§5.2): ``(fn, ft1/μ, ft2/μ, 0)`` for a point
  contact, ``(fn, ft1/μ, ft2/μ, mn/μt)`` for a soft one, ``(fn, ft/μ, 0, 0)``
  for a planar point contact; a frictionless contact is a 1×1 block (a row).
- :func:`lmi_block_size`: the rows of that block in P (1 or 2); :func:`has_lmi_block`
  whether the model has one at all (soft-linear, a polyhedral cone, has none).
- :func:`friction_pyramid`: the 4-facet pyramid of a 3-D point contact as the
  circular cone of friction √2·μ cut by its four facets.
- :func:`cone_violation`: how far a force lies outside the exact cone [N].
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from graspcli.contact.models import Contact, ContactModel
from graspcli.typed import ArrayLike, FloatArray

#: J of the Lorentz form q(z) = zᵀ J z = det P_i.
LORENTZ_J = np.diag([1.0, -1.0, -1.0, -1.0])


def is_frictionless(contact: Contact) -> bool:
    """A frictionless contact (a cable or a pure normal push): its cone is the ray fn ≥ 0."""
    return contact.model is ContactModel.FRICTIONLESS


def lmi_block_size(contact: Contact) -> int:
    """Rows of the contact's block of the LMI P: 1 (frictionless) or 2."""
    return 1 if contact.model is ContactModel.FRICTIONLESS else 2


def has_lmi_block(contact: Contact) -> bool:
    """Whether the contact's cone is a block of the MLS LMI (every model but the polyhedral soft-linear)."""
    return contact.model is not ContactModel.SOFT_LINEAR


def lorentz_map(contact: Contact) -> FloatArray | None:
    """(4, m_i) map x_i ↦ z_i of a contact's 2×2 block; None for a frictionless (1×1) contact.

    Raises
    ------
    ValueError
        For ``soft-linear`` contacts, whose cone has no LMI block.
    """
    maps = lorentz_maps((contact,))
    return None if maps is None else maps[0]


def lorentz_maps(contacts: Sequence[Contact]) -> FloatArray | None:
    """(B, 4, m_i) maps of :func:`lorentz_map` for B contacts of one model and dimension, at once
    (one contact slot of a stacked batch of force programs); None for frictionless contacts.

    Raises
    ------
    ValueError
        For ``soft-linear`` contacts, whose cone has no LMI block.
    """
    first = contacts[0]
    m = first.model
    if m is ContactModel.FRICTIONLESS:
        return None
    if m is ContactModel.SOFT_LINEAR:
        raise ValueError("the soft-linear cone is polyhedral and has no LMI block; use model 'soft' for LMI objectives")
    T = np.zeros((len(contacts), 4, first.dim))
    inv_mu = 1.0 / np.array([c.mu for c in contacts])
    if first.planar:
        T[:, 0, 1] = 1.0
        T[:, 1, 0] = inv_mu
        return T
    T[:, 0, 2] = 1.0
    T[:, 1, 0] = inv_mu
    T[:, 2, 1] = inv_mu
    if m is ContactModel.SOFT:
        T[:, 3, 3] = 1.0 / np.array([c.mu_torsion for c in contacts])
    return T


def friction_pyramid(contact: Contact) -> tuple[Contact, FloatArray, tuple[str, ...]]:
    """(contact, facet rows F (r, m_i), facet names) with the pyramid as ``F x_i ≤ 0`` inside the returned cone.

    A 3-D point contact becomes the contact of friction √2·μ (the circular
    cone through the pyramid's edges) with the four facets ``±ft_j − μ fn ≤ 0``
    (order +ft1, −ft1, +ft2, −ft2); frictionless contacts and planar point
    contacts (whose "pyramid" is the exact 2-D cone) are returned as they
    are, with no rows.

    Raises
    ------
    ValueError
        A contact with torsion: the pyramid has no torsional counterpart here.
    """
    if contact.model.has_torsion:
        raise ValueError(f"the friction pyramid is defined for point contacts, not {contact.model.value!r}")
    if contact.model is not ContactModel.POINT or contact.planar:
        return contact, np.zeros((0, contact.dim)), ()
    rows, names = [], []
    for j, axis in enumerate(("t1", "t2")):
        for sign in (1.0, -1.0):
            r = np.zeros(contact.dim)
            r[j] = sign
            r[contact.normal_index] = -contact.mu
            rows.append(r)
            names.append(f"{'+' if sign > 0 else '-'}f{axis} <= mu fn")
    return replace(contact, mu=math.sqrt(2.0) * contact.mu, frame=contact.frame), np.array(rows), tuple(names)


def cone_violation(contact: Contact, x: ArrayLike) -> float:
    """How far x_i lies outside the exact cone: max(0, ‖ft‖ − μ fn) [N] (0 when inside)."""
    x = np.asarray(x, dtype=float)
    if contact.model is ContactModel.FRICTIONLESS:
        return max(0.0, -float(x[0]))
    d = contact.position.size
    ft = x[: d - 1]
    fn = float(x[contact.normal_index])
    return max(0.0, float(np.linalg.norm(ft)) - contact.mu * fn)
