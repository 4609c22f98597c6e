"""The 4-facet friction pyramid, as an exact-cone program plus linear limits.

Many legged-robot controllers replace the Coulomb cone ‖ft‖ ≤ μ fn by the
pyramid |ft1| ≤ μ fn, |ft2| ≤ μ fn (facets along the contact frame's t1, t2).
The pyramid circumscribes the cone: along its diagonals the tangential force
reaches √2·μ·fn ≈ 1.41·μ·fn, so its solutions can slip on the real surface.

The pyramid is the intersection of the circular cone of friction √2·μ (which
touches it along those diagonals) with the four facet half-spaces, so a
pyramid program is an ordinary force program on the same contacts with μ
replaced by √2·μ and four rows ``±ft_j − μ fn ≤ 0`` per contact as linear
limits: every objective, backend and infeasibility certificate applies
unchanged. :func:`cone_violation` measures what the answer costs on the exact
cone.
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from graspcli.contact.models import Contact, ContactModel
from graspcli.typed import ArrayLike, FloatArray
from graspcli.wrench.system import WrenchSystem


def pyramid_system(system: WrenchSystem) -> tuple[WrenchSystem, FloatArray, FloatArray, tuple[str, ...]]:
    """(system with μ → √2·μ on point contacts, facet rows A, b = 0, labels) for ``A x ≤ b``.

    Frictionless contacts and planar point contacts (whose "pyramid" is the
    exact 2-D cone) are left as they are.

    Raises
    ------
    ValueError
        A soft contact: the pyramid has no torsional counterpart here.
    """
    contacts: list[Contact] = []
    rows: list[FloatArray] = []
    labels: list[str] = []
    for i, (c, o) in enumerate(zip(system.contacts, system.offsets)):
        if c.model.has_torsion:
            raise ValueError(f"contact {i}: the friction pyramid is defined for point contacts, not {c.model.value!r}")
        if c.model is not ContactModel.POINT or c.planar:
            contacts.append(c)
            continue
        contacts.append(replace(c, mu=math.sqrt(2.0) * c.mu, frame=c.frame))
        name = c.name or f"contact{i}"
        for j, axis in enumerate(("t1", "t2")):
            for sign in (1.0, -1.0):
                r = np.zeros(system.m)
                r[o + j] = sign
                r[o + c.normal_index] = -c.mu
                rows.append(r)
                labels.append(f"{name} {'+' if sign > 0 else '-'}f{axis} <= mu fn")
    A = np.array(rows) if rows else np.zeros((0, system.m))
    return system.with_contacts(tuple(contacts)), A, np.zeros(len(rows)), tuple(labels)


def cone_violation(contact: Contact, x: ArrayLike) -> float:
    """How far x_i lies outside the exact cone: max(0, ‖ft‖ − μ fn) [N] (0 when inside)."""
    x = np.asarray(x, dtype=float)
    if contact.model is ContactModel.FRICTIONLESS:
        return max(0.0, -float(x[0]))
    d = contact.position.size
    ft = x[: d - 1]
    fn = float(x[contact.normal_index])
    return max(0.0, float(np.linalg.norm(ft)) - contact.mu * fn)
