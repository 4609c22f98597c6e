"""add_dual_cone's rows are the previous formulation's to the bit, with or without an offset, for every model."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.conic import ConicBuilder
from graspcli.contact.cones import add_dual_cone
from graspcli.contact.models import Contact, ContactModel


def _previous(builder, contact, M, c=None):
    """The formulation before the offset-free shortcut: every block through its matrix product."""
    M = np.asarray(M, dtype=float)
    c = np.zeros(M.shape[0]) if c is None else np.asarray(c, dtype=float)
    mdl, mu = contact.model, contact.mu
    if mdl is ContactModel.FRICTIONLESS:
        builder.nonneg(M, c)
    elif contact.planar:
        T = np.array([[-mu, 1.0], [mu, 1.0]])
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


def _contact(rng, model: str, planar: bool) -> Contact:
    if planar:
        return Contact(rng.normal(size=2), -np.array([1.0, 0.0]), model, mu=float(rng.uniform(0.1, 1.0)))
    n = rng.normal(size=3)
    return Contact(rng.normal(size=3), n / np.linalg.norm(n), model, mu=float(rng.uniform(0.1, 1.0)),
                   mu_torsion=float(rng.uniform(0.001, 0.02)))


@pytest.mark.parametrize("model,planar", [("frictionless", False), ("point", False), ("soft", False),
                                          ("soft-linear", False), ("point", True), ("frictionless", True)])
def test_rows_are_the_previous_ones_bit_for_bit(model, planar):
    rng = np.random.default_rng(3)
    for trial in range(300):
        contact = _contact(rng, model, planar)
        n = int(rng.integers(contact.dim, contact.dim + 8))
        M = rng.normal(size=(contact.dim, n))
        M[rng.random(M.shape) < 0.4] = 0.0
        M[rng.random(M.shape) < 0.1] = -0.0
        for c in (None, rng.normal(size=contact.dim), np.zeros(contact.dim)):
            ours, ref = ConicBuilder(), ConicBuilder()
            ours.add_variables(n)
            ref.add_variables(n)
            add_dual_cone(ours, contact, M, c)
            _previous(ref, contact, M, c)
            a, b = ours.build(), ref.build()
            assert a.cones == b.cones
            assert a.A.tobytes() == b.A.tobytes() and a.b.tobytes() == b.b.tobytes()  # zero signs included
