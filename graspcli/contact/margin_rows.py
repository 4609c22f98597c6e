"""The cone rows of the closure margin program, per contact model.

The margin program of :func:`graspcli.closure.force_closure.margin_program`
asks, for every contact, ``x_i − t a_i ∈ FC_i`` (a_i the cone axis: the unit
normal force of x_i). This module writes that constraint for a whole contact
slot of a stack of same-shape grasps, in the form the batched SOCP kernel
reads (:func:`graspcli.forces.solvers.batched.pd_socp_lanes`): Lorentz blocks
of 4 coordinates and non-negative rows, as linear maps of the program's
variables z = (x, t).

===============  ======================================  =================
model            rows of x_i − t a_i                     cone
===============  ======================================  =================
frictionless     fn − t                                  a row, ≥ 0
point            (fn − t, ft1/μ, ft2/μ, 0)               L⁴ (L³ padded)
planar point     (fn − t, ft/μ, 0, 0)                    L⁴ (L² padded)
soft             (fn − t, ft1/μ, ft2/μ, mn/μt)           L⁴
soft-linear      none: polyhedral in (‖ft‖, mn)          (clarabel only)
===============  ======================================  =================

The Lorentz rows are the LMI block maps of
:func:`graspcli.contact.blocks.lorentz_maps` (z_i ∈ L⁴ ⇔ P_i(x_i) ⪰ 0),
whose fn column is e₀, so ``x_i − t a_i`` maps to ``T_i x_i − t e₀``.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from graspcli.contact.blocks import is_frictionless, lorentz_maps
from graspcli.contact.models import Contact
from graspcli.typed import FloatArray


def has_margin_rows(contact: Contact) -> bool:
    """Whether the contact's margin constraint is a Lorentz block or a row (every model but soft-linear)."""
    return contact.model.has_lmi_block


@dataclass(frozen=True)
class MarginRows:
    """``x_i − t a_i ∈ FC_i`` of every contact of B same-shape grasps, on z = (x, t) of length m + 1.

    Attributes
    ----------
    lorentz : (B, nl, 4, m + 1) float
        Block k is ``lorentz[:, k] @ z ∈ L⁴`` (one per contact with friction, in contact order).
    rows : (B, nr, m + 1) float
        Row r is ``rows[:, r] @ z ≥ 0`` (one per frictionless contact, in contact order).
    """

    lorentz: FloatArray
    rows: FloatArray


def margin_rows(contacts: Sequence[Sequence[Contact]], offsets: Sequence[int], m: int) -> MarginRows:
    """The kernel rows of the margin program's cones for B grasps of one shape.

    Parameters
    ----------
    contacts : B sequences of k contacts
        The grasps' contacts; slot i has one model and dimension across the stack.
    offsets : (k,) int
        Start of each contact's x_i within x (the wrench system's ``offsets``).
    m : int
        Length of x; t is variable m.

    Raises
    ------
    ValueError
        A contact without margin rows (:func:`has_margin_rows`).
    """
    B = len(contacts)
    first = contacts[0]
    friction = [i for i, c in enumerate(first) if not is_frictionless(c)]
    plain = [i for i, c in enumerate(first) if is_frictionless(c)]
    L = np.zeros((B, len(friction), 4, m + 1))
    R = np.zeros((B, len(plain), m + 1))
    for k, i in enumerate(friction):
        c = first[i]
        if not has_margin_rows(c):
            raise ValueError(f"a {c.model.value!r} contact has no Lorentz or row form of its cone")
        T = lorentz_maps([g[i] for g in contacts])  # (B, 4, m_i); column normal_index is e₀
        L[:, k, :, offsets[i] : offsets[i] + c.dim] = T
        L[:, k, 0, m] = -1.0
    for r, i in enumerate(plain):
        R[:, r, offsets[i]] = 1.0  # x_i = [fn]
        R[:, r, m] = -1.0
    return MarginRows(L, R)


def cone_depths(contacts: Sequence[Sequence[Contact]], offsets: Sequence[int], X: FloatArray) -> FloatArray:
    """(B, k) depths of every x_i inside FC_i [N] for B same-shape grasps, at once.

    The depth of :func:`graspcli.contact.cones.cone_depth` (fn − ‖ft‖/μ,
    fn − ‖(ft/μ, mn/μt)‖, fn) as z₀ − ‖z_v‖ of the Lorentz rows z_i = T_i x_i
    above, equal to it up to rounding.

    Raises
    ------
    ValueError
        A contact without margin rows (:func:`has_margin_rows`).
    """
    X = np.asarray(X, dtype=float)
    first = contacts[0]
    out = np.empty((X.shape[0], len(first)))
    for i, c in enumerate(first):
        xi = X[:, offsets[i] : offsets[i] + c.dim]
        if is_frictionless(c):
            out[:, i] = xi[:, 0]
            continue
        if not has_margin_rows(c):
            raise ValueError(f"a {c.model.value!r} contact has no Lorentz or row form of its cone")
        z = (lorentz_maps([g[i] for g in contacts]) @ xi[:, :, None])[:, :, 0]
        out[:, i] = z[:, 0] - np.linalg.norm(z[:, 1:], axis=1)
    return out


__all__ = ["MarginRows", "cone_depths", "has_margin_rows", "margin_rows"]
