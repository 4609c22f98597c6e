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
unchanged. :func:`graspcli.contact.blocks.cone_violation` measures what the answer costs on the exact
cone.
"""
from __future__ import annotations

import numpy as np

from graspcli.contact.blocks import friction_pyramid
from graspcli.contact.models import Contact
from graspcli.typed import FloatArray
from graspcli.wrench.system import WrenchSystem


def pyramid_system(system: WrenchSystem) -> tuple[WrenchSystem, FloatArray, FloatArray, tuple[str, ...]]:
    """(system with μ → √2·μ on point contacts, facet rows A, b = 0, labels) for ``A x ≤ b``.

    Frictionless contacts and planar point contacts (whose "pyramid" is the
    exact 2-D cone) are left as they are (:func:`graspcli.contact.blocks.friction_pyramid`).

    Raises
    ------
    ValueError
        A soft contact: the pyramid has no torsional counterpart here.
    """
    contacts: list[Contact] = []
    rows: list[FloatArray] = []
    labels: list[str] = []
    for i, (c, o) in enumerate(zip(system.contacts, system.offsets)):
        try:
            widened, facets, names = friction_pyramid(c)
        except ValueError as exc:
            raise ValueError(f"contact {i}: {exc}") from None
        contacts.append(widened)
        name = c.name or f"contact{i}"
        for facet, suffix in zip(facets, names):
            r = np.zeros(system.m)
            r[o : o + c.dim] = facet
            rows.append(r)
            labels.append(f"{name} {suffix}")
    A = np.array(rows) if rows else np.zeros((0, system.m))
    return system.with_contacts(tuple(contacts)), A, np.zeros(len(rows)), tuple(labels)
