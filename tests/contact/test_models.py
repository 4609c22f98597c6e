"""contact/ as the one home of the contact model: what the other packages ask it.

The questions (``has_friction``, ``has_torsion``, ``has_lmi_block``), the
LMI barrier weights, the tangential friction ratio, the exact cones as conic
constraints, and the torque-scaled grasp map they are used with.
"""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.conic import ConicBuilder, solve_conic
from graspcli.contact import Contact, ContactModel
from graspcli.contact.cones import (
    add_dual_cone,
    add_primal_cone,
    cone_depth,
    dual_depth,
    friction_use,
    lmi_barrier_weights,
    lmi_block,
    slice_support,
)
from graspcli.wrench import WrenchSystem

SPATIAL = {
    "frictionless": Contact([0.1, 0.0, 0.0], [-1.0, 0.0, 0.0], model="frictionless"),
    "point": Contact([0.0, 0.1, 0.0], [0.0, -1.0, 0.2], model="point", mu=0.4),
    "soft": Contact([0.0, 0.0, 0.1], [0.3, 0.0, -1.0], model="soft", mu=0.6, mu_torsion=0.02),
    "soft-linear": Contact([0.0, 0.0, -0.1], [0.0, 0.0, 1.0], model="soft-linear", mu=0.5, mu_torsion=0.03),
}
PLANAR = {
    "frictionless": Contact([0.1, 0.0], [-1.0, 0.0], model="frictionless"),
    "point": Contact([0.0, 0.1], [0.2, -1.0], model="point", mu=0.7),
}
ALL = [*SPATIAL.values(), *PLANAR.values()]


def test_model_questions():
    M = ContactModel
    assert [m.has_friction for m in M] == [False, True, True, True, True]
    assert [m.has_torsion for m in M] == [False, False, True, True, False]
    assert [m.has_lmi_block for m in M] == [True, True, True, False, True]  # a patch: its corners' blocks
    assert [m.is_surface for m in M] == [False, False, False, False, True]


@pytest.mark.parametrize("contact", [c for c in ALL if c.model.has_lmi_block], ids=repr)
def test_barrier_weights_are_trace_and_determinant_of_the_lmi_block(contact):
    trace, inv_s2 = lmi_barrier_weights(contact)
    rng = np.random.default_rng(3)
    for _ in range(20):
        x = rng.normal(size=contact.dim)
        P = lmi_block(contact, x)
        assert float(trace @ x) == pytest.approx(np.trace(P).real, abs=1e-12)
        fn = x[contact.normal_index]
        det = fn if P.shape == (1, 1) else fn**2 - float(inv_s2 @ x**2)
        assert det == pytest.approx(np.linalg.det(P).real, abs=1e-10)


def test_barrier_weights_refuse_soft_linear():
    with pytest.raises(ValueError, match="no LMI block"):
        lmi_barrier_weights(SPATIAL["soft-linear"])


@pytest.mark.parametrize("contact", ALL, ids=repr)
def test_tangential_ratio_is_the_legged_formula_bit_for_bit(contact):
    """``tangential_only`` is ‖ft‖/(μ fn) unclipped, exactly as the legged report wrote it."""
    rng = np.random.default_rng(5)
    for _ in range(50):
        xi = rng.normal(size=contact.dim)
        xi[contact.normal_index] = abs(xi[contact.normal_index]) * rng.choice([1.0, 0.0, -1.0])
        legacy = (
            float(np.linalg.norm(xi[: contact.position.size - 1]) / (contact.mu * xi[contact.normal_index]))
            if contact.model.has_friction and xi[contact.normal_index] > 0 else 0.0
        )
        assert friction_use(contact, xi, tangential_only=True) == legacy


def test_tangential_ratio_exceeds_one_on_a_pyramid_corner():
    c = SPATIAL["point"]
    x = np.array([c.mu, c.mu, 1.0])  # a corner of the 4-facet pyramid
    assert friction_use(c, x, tangential_only=True) == pytest.approx(np.sqrt(2.0))
    assert friction_use(c, x) == 1.0  # the cone use is clipped


def _depth_by_program(contact: Contact, x: np.ndarray) -> float:
    """max t s.t. x − t a ∈ FC_i, by a conic program over t alone."""
    b = ConicBuilder()
    b.add_variables(1)
    add_primal_cone(b, contact, -contact.axis()[:, None], x)
    sol = solve_conic(b.build(q=[-1.0]))
    assert sol.status == "solved", sol.message
    return float(sol.z[0])


@pytest.mark.parametrize("contact", ALL, ids=repr)
def test_primal_conic_form_has_the_cone_depth(contact):
    rng = np.random.default_rng(7)
    for _ in range(3):
        x = rng.normal(size=contact.dim)
        x[contact.normal_index] = 1.0 + abs(x[contact.normal_index])
        assert _depth_by_program(contact, x) == pytest.approx(cone_depth(contact, x), abs=1e-7)


@pytest.mark.parametrize("contact", ALL, ids=repr)
def test_dual_conic_form_has_the_dual_depth(contact):
    """max s s.t. y − s a ∈ FC_i*: h(y) for the dual depth (the slice support's mirror)."""
    rng = np.random.default_rng(11)
    for _ in range(3):
        y = rng.normal(size=contact.dim)
        b = ConicBuilder()
        b.add_variables(1)
        add_dual_cone(b, contact, -contact.axis()[:, None], y)
        sol = solve_conic(b.build(q=[-1.0]))
        assert sol.status == "solved", sol.message
        assert float(sol.z[0]) == pytest.approx(dual_depth(contact, y), abs=1e-7)
        assert -slice_support(contact, -y)[0] == pytest.approx(dual_depth(contact, y), abs=1e-12)


def test_torque_scaled_grasp_map_is_cached_frozen_and_exact():
    s = WrenchSystem(tuple(SPATIAL.values()), np.zeros(6), np.zeros(3), torque_length=0.07)
    G = s.torque_scaled_grasp_map
    assert G is s.torque_scaled_grasp_map
    assert not G.flags.writeable
    np.testing.assert_array_equal(G, s.row_scale[:, None] * s.grasp_map)
    np.testing.assert_array_equal(s.scaled_grasp_map, G * s.col_scale[None, :])
