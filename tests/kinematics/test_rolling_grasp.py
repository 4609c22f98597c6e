"""A hand moving a grasped object with rolling fingertips (book §6.3): G(η), J_h, closure and
manipulability along the way, and the evidence that the fingertips stay on the object."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.closure import verify_internal_force
from graspcli.kinematics.integrate import Profile
from graspcli.kinematics.rolling_grasp import GraspState, grasp_at, move_object
from graspcli.wrench.system import WrenchSystem
from kinematics_helpers import BALL, ball_grasp, scara_box

TURN = Profile([0.0, 0.3], [[0, 0, 0, 0, 0, 0.5]] * 2)  # palm frame: about the vertical axis


def _turn(step, model="point", limits=3.0, profile=TURN, estimate=False):
    grasp, state0, _ = ball_grasp(model, limits)
    return grasp, move_object(grasp, state0, profile, step, twist_frame="palm", estimate_error=estimate)


def test_turning_a_ball_rolls_the_fingertips_and_keeps_the_grasp():
    grasp, tr = _turn(0.05, estimate=True)
    assert tr.stopped is None and len(tr.snapshots) == 7
    for s in tr.snapshots:
        mo = s.instant.motion
        assert mo.feasible and s.closure.force_closure and s.properties.manipulable
        ok = verify_internal_force(s.instant.system, s.closure.internal_force)
        assert ok.ok and ok.value == pytest.approx(s.closure.margin)
        np.testing.assert_allclose(s.instant.hand_jacobian @ mo.joint_rates, s.instant.system.grasp_map.T @ mo.twist,
                                   atol=1e-12)
        rel = s.instant.relative
        assert np.max(np.abs(rel[:, 0:3])) < 1e-12  # point contacts: no slip, no separation
        assert np.min(np.linalg.norm(rel[:, 3:5], axis=1)) > 1.0  # … but the fingertips roll
        assert np.max(s.gap) < 1e-9 and np.max(s.misalignment) < 1e-6
    assert np.max(np.abs(tr.error_estimate)) < 1e-6
    # the ball turned by 0.15 rad about the palm's z axis
    R = tr.snapshots[-1].state.object_pose[:3, :3]
    assert np.arctan2(R[1, 0], R[0, 0]) == pytest.approx(0.15, abs=1e-8)


def test_the_grasp_map_follows_the_contacts_the_hand_touches():
    """G(η) at the end is the grasp map of the contacts where the fingertips are by forward kinematics."""
    grasp, tr = _turn(0.05)
    first, last = tr.snapshots[0], tr.snapshots[-1]
    assert np.max(np.abs(last.instant.system.grasp_map - first.instant.system.grasp_map)) > 1e-3
    g_po = last.state.object_pose
    contacts = []
    for rf, th, c in zip(grasp.fingers, grasp.thetas(last.state.theta), last.instant.system.contacts):
        centre = rf.finger.chain.forward(th)[:3, 3]
        ball_centre = g_po[:3, 3]
        n_in = (ball_centre - centre) / np.linalg.norm(ball_centre - centre)  # into the ball, palm frame
        p = g_po[:3, :3].T @ (centre + rf.finger.radius * n_in - ball_centre)  # object frame
        contacts.append(c.__class__(p, g_po[:3, :3].T @ n_in, c.model, c.mu, c.mu_torsion))
        np.testing.assert_allclose(np.linalg.norm(p), BALL, atol=1e-9)
    fk = WrenchSystem(tuple(contacts), np.zeros(6), np.zeros(3), BALL)
    np.testing.assert_allclose(fk.grasp_map, last.instant.system.grasp_map, atol=1e-8)
    _, _, Jh = grasp_at(grasp, last.state)
    np.testing.assert_allclose(Jh, last.instant.hand_jacobian, atol=1e-15)


def test_two_step_sizes_agree_to_rk4s_order():
    finals = []
    for h in (0.1, 0.05, 0.0125):
        _, tr = _turn(h)
        finals.append(tr.snapshots[-1].state.pack())
    e1, e2 = np.max(np.abs(finals[0] - finals[2])), np.max(np.abs(finals[1] - finals[2]))
    assert 1e-12 < e2 < e1 and 10.0 < e1 / e2 < 24.0


def test_soft_fingertips_roll_without_spinning():
    _, tr = _turn(0.05, model="frictionless", limits=None,
                  profile=Profile([0.0, 0.2], [[0.0, 0.0, 0.01, 0.0, 0.0, 0.0]] * 2))
    assert tr.stopped is None  # frictionless: only the normal velocity is kept
    for s in tr.snapshots:
        assert np.max(np.abs(s.instant.relative[:, 2])) < 1e-12
    grasp, state0, _ = scara_box("soft")
    tr = move_object(grasp, state0, Profile([0.0, 0.1], [[0.0, 0.0, 0.01, 0.0, 0.0, 0.2]] * 2), 0.05)
    assert tr.stopped is None
    for s in tr.snapshots:
        rel = s.instant.relative
        assert np.max(np.abs(rel[:, [0, 1, 2, 5]])) < 1e-12  # soft: no slip and no spin


def test_motion_stops_at_a_joint_limit_and_at_a_twist_the_hand_cannot_follow():
    grasp, tr = _turn(0.05, profile=Profile([0.0, 2.0], [[0, 0, 0, 0, 0, 0.5]] * 2))
    assert tr.stopped is not None and "leaves its limits" in tr.stopped
    assert 0.3 < tr.snapshots[-1].time < 2.0
    grasp, state0, _ = scara_box("soft")
    tr = move_object(grasp, state0, Profile([0.0, 1.0], [[0, 0, 0, 0, 1.0, 0]] * 2), 0.05)
    assert len(tr.snapshots) == 1 and "not manipulable" in tr.stopped
    assert not tr.snapshots[0].instant.motion.direction_feasible


def test_joint_speed_limits_stop_a_motion_that_is_too_fast():
    grasp, tr = _turn(0.05, limits=0.05)
    assert "joint-speed limits" in tr.stopped and "at most" in tr.stopped
    mo = tr.snapshots[-1].instant.motion
    assert not mo.feasible and mo.direction_feasible and mo.max_scale < 1.0


def test_state_packing_round_trips():
    grasp, state0, _ = ball_grasp()
    back = GraspState.unpack(state0.pack(), grasp.dof, grasp.k)
    np.testing.assert_array_equal(back.object_pose, state0.object_pose)
    np.testing.assert_array_equal(back.theta, state0.theta)
    np.testing.assert_array_equal(back.eta, state0.eta)
