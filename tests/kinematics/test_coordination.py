"""Coordinated motion generation (MLS §5.7 Problem 6): joint rates for an object twist."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.hands.properties import grasp_properties
from graspcli.kinematics.coordination import coordinated_motion
from graspcli.kinematics.rolling_grasp import grasp_at
from graspcli.tol import SUBSPACE_RTOL
from kinematics_helpers import ball_grasp, scara_box

RNG = np.random.default_rng(57)

GRASPS = {
    "ball-point": lambda: ball_grasp("point"),
    "ball-soft": lambda: ball_grasp("soft"),
    "ball-frictionless": lambda: ball_grasp("frictionless"),
    "scara-soft": lambda: scara_box("soft"),
    "scara-point": lambda: scara_box("point"),
}


def _setup(name):
    grasp, state, gaps = GRASPS[name]()
    assert np.max(gaps) < 1e-9
    system, jac, Jh = grasp_at(grasp, state)
    return grasp, state, system, jac, Jh


def _twists(n=6):
    return RNG.normal(size=(n, 6)) * [0.02, 0.02, 0.02, 0.5, 0.5, 0.5]


def _followable(system, Jh, n=6):
    """Random twists V with GᵀV ∈ R(J_h): the V-part of the null space of [Gᵀ, −J_h]."""
    A = np.hstack((system.grasp_map.T, -Jh))
    _, sv, Vt = np.linalg.svd(A)
    rank = int(np.sum(sv > 1e-12 * sv[0]))
    basis = Vt[rank:, :6].T
    return (basis @ RNG.normal(size=(basis.shape[1], n))).T * [0.02, 0.02, 0.02, 0.5, 0.5, 0.5]


@pytest.mark.parametrize("name", ["ball-point", "ball-soft", "scara-soft"])
def test_joint_rates_reproduce_the_object_twist_through_G_and_J_h(name):
    """J_h θ̇ = GᵀV, and V comes back from the achieved contact velocities (G has rank 6)."""
    grasp, _, system, jac, Jh = _setup(name)
    for V in _followable(system, Jh):
        mo = coordinated_motion(system, Jh, V)
        assert mo.direction_feasible and mo.feasible
        achieved = Jh @ mo.joint_rates
        # (the soft ball grasp has a nearly followable extra direction, σ ≈ 3e-10 of [Gᵀ, −J_h]:
        # the followable twists are known to ~1e-10 only)
        np.testing.assert_allclose(achieved, system.grasp_map.T @ V, atol=1e-10)
        V_back = np.linalg.lstsq(system.grasp_map.T, achieved, rcond=None)[0]
        np.testing.assert_allclose(V_back, V, atol=1e-9)
        # and without G at all: each fingertip's point at the contact moves with the object's point
        for i, th_dot in enumerate(grasp.thetas(mo.joint_rates)):
            p = system.contacts[i].position
            tip = jac[i] @ th_dot
            np.testing.assert_allclose(tip[:3], V[:3] + np.cross(V[3:], p), atol=1e-12)
            if system.contacts[i].model.has_torsion:  # soft: no spin about the normal either
                n = system.contacts[i].normal
                assert abs((tip[3:] - V[3:]) @ n) < 1e-10


@pytest.mark.parametrize("name", sorted(GRASPS))
def test_feasibility_agrees_with_the_manipulability_of_table_5_4(name):
    _, _, system, _, Jh = _setup(name)
    props = grasp_properties(system, Jh)
    motions = [coordinated_motion(system, Jh, V) for V in _twists(12)]
    if props.manipulable:
        assert all(m.direction_feasible and m.feasible for m in motions)
        assert max(m.direction_residual for m in motions) <= SUBSPACE_RTOL
    else:
        mo = coordinated_motion(system, Jh, props.unfollowable_twist)
        assert not mo.direction_feasible and not mo.feasible and mo.max_scale == 0.0
        # the twist Table 5.4 names is refused with the residual it reports for the grasp
        assert mo.direction_residual == pytest.approx(props.manipulability_residual, rel=1e-9)
        assert not all(m.direction_feasible for m in motions)
    # soft fingers cannot spin their tips about the contact normals these grasps need
    assert props.manipulable == (name not in ("scara-soft", "ball-soft"))


def test_the_mls_scara_grasp_cannot_turn_the_box_about_the_contact_line():
    _, _, system, _, Jh = _setup("scara-soft")
    spin = coordinated_motion(system, Jh, [0, 0, 0, 0, 1.0, 0])
    assert not spin.direction_feasible and spin.relative_residual > 0.1
    for V in ([0, 0, 0.01, 0, 0, 0], [0.01, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0, 0.3]):
        assert coordinated_motion(system, Jh, V).feasible


def test_joint_speed_bounds_and_the_largest_scale_that_fits():
    grasp, state, system, _, Jh = _setup("ball-point")
    V = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.5])
    free = coordinated_motion(system, Jh, V)
    lim = 0.5 * np.max(np.abs(free.joint_rates))
    bounded = coordinated_motion(system, Jh, V, np.full(Jh.shape[1], lim))
    assert np.all(np.abs(bounded.joint_rates) <= lim * (1 + 1e-12))
    assert not bounded.feasible and bounded.residual > 0 and bounded.at_limit
    assert bounded.direction_feasible and 0 < bounded.max_scale < 1
    s = bounded.max_scale
    assert coordinated_motion(system, Jh, V * s * (1 - 1e-6), np.full(Jh.shape[1], lim)).feasible
    assert not coordinated_motion(system, Jh, V * s * (1 + 1e-3), np.full(Jh.shape[1], lim)).feasible
    assert free.max_scale == float("inf")
    with pytest.raises(ValueError, match="positive"):
        coordinated_motion(system, Jh, V, np.zeros(Jh.shape[1]))


def test_a_joint_that_moves_no_constrained_direction_adds_no_rank():
    """A column of J_h that is zero up to rounding must not be normalised into a unit column of noise
    (it would add a spurious direction to R(J_h) and huge joint rates)."""
    from graspcli.contact.models import Contact
    from graspcli.wrench.system import WrenchSystem

    contacts = (Contact([0.03, 0, 0], [-1, 0, 0], "frictionless"), Contact([-0.03, 0, 0], [1, 0, 0], "frictionless"))
    system = WrenchSystem(contacts, np.zeros(6), np.zeros(3), 0.03)
    Jh = np.array([[0.1, 0.0, 3e-17], [0.1, 0.0, -2e-17]])  # joint 2 cannot move either contact along its normal
    props = grasp_properties(system, Jh)
    assert props.jh_rank == 1
    mo = coordinated_motion(system, Jh, [0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    assert np.all(mo.joint_rates == 0.0)
    mo = coordinated_motion(system, Jh, [-0.01, 0.0, 0.0, 0.0, 0.0, 0.0])  # both contacts move along −x
    assert not mo.direction_feasible and np.max(np.abs(mo.joint_rates)) < 1.0
