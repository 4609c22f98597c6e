"""The primitive wrenches of linearised contacts, as stacks: what a contact model contributes to a wrench set.

The questions the stacked wrench-space code (:mod:`graspcli.quality.wrench_space`)
and the candidate sampler (:mod:`graspcli.sampling.stacked`) ask of a contact
model, answered here so that they never branch on it themselves:

* which force directions span a contact's force coordinates (a frictionless
  contact's cone is the ray of its normal: one direction; a frictional one
  adds its two tangents);
* the unit-normal primitive forces of its linearised cone (contract §4:
  ``E`` edges with their tips on the true cone, and for soft models the two
  pure-torsion primitives ``fn = 1, mn = ±μt``), for one (μ, μt) or for a
  stack of contacts at once.

Every array is entry for entry the one :func:`graspcli.contact.cones.primitive_forces`
gives for the same contact.
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from graspcli.contact.cones import primitive_forces
from graspcli.contact.models import Contact, ContactModel
from graspcli.typed import FloatArray


def cone_is_ray(model: ContactModel) -> bool:
    """Whether the contact's friction cone is the ray of its normal (one primitive, no tangent directions)."""
    return not ContactModel(model).has_friction


def force_directions(model: ContactModel, t1: FloatArray, t2: FloatArray, n: FloatArray) -> list[FloatArray]:
    """The directions of a spatial contact's force coordinates, in x_i order (torsion not included).

    ``[n]`` for a frictionless contact, ``[t1, t2, n]`` otherwise; the
    arguments are arrays of any shape (…, 3) and are returned as given.
    """
    return [n] if cone_is_ray(model) else [t1, t2, n]


def model_primitive_forces(model: ContactModel, mu: float, mu_torsion: float, edges: int) -> FloatArray:
    """(E', m_i) unit-normal primitive forces of a spatial contact of ``model`` with friction μ and μt [m].

    Raises
    ------
    ValueError
        A frictional model with ``edges`` < 3.
    """
    model = ContactModel(model)
    if cone_is_ray(model):
        return np.ones((1, 1))
    if edges < 3:
        raise ValueError(f"cone_edges: expected at least 3, got {edges}")
    th = 2.0 * np.pi * np.arange(edges) / edges
    prim = np.zeros((edges + (2 if model.has_torsion else 0), model.dim(False)))
    prim[:edges, 0] = mu * np.cos(th)
    prim[:edges, 1] = mu * np.sin(th)
    prim[:, 2] = 1.0
    if model.has_torsion:
        prim[edges:, 3] = [mu_torsion, -mu_torsion]
    return prim


def stacked_primitive_forces(contacts: Sequence[Contact], edges: int) -> FloatArray:
    """(n, E', m_i) primitive forces of n contacts of one model and planarity (contact i of n grasps).

    Spatial frictional contacts are laid out row-wise from their μ (and μt);
    planar and frictionless ones, and fewer than 3 edges (which
    :func:`primitive_forces` refuses), contact by contact.
    """
    c0 = contacts[0]
    if c0.planar or cone_is_ray(c0.model) or edges < 3:
        return np.stack([primitive_forces(c, edges) for c in contacts])
    th = 2.0 * np.pi * np.arange(edges) / edges
    mu = np.array([c.mu for c in contacts])[:, None]
    rows = edges + (2 if c0.model.has_torsion else 0)
    prim = np.zeros((len(contacts), rows, c0.dim))
    prim[:, :edges, 0] = mu * np.cos(th)
    prim[:, :edges, 1] = mu * np.sin(th)
    prim[:, :, 2] = 1.0
    if c0.model.has_torsion:
        mt = np.array([c.mu_torsion for c in contacts])
        prim[:, edges, 3] = mt
        prim[:, edges + 1, 3] = -mt
    return prim


__all__ = ["cone_is_ray", "force_directions", "model_primitive_forces", "stacked_primitive_forces"]
