"""Finger kinematics: PoE forward kinematics, Jacobians against finite differences,
URDF conversion against yourdfpy's own forward kinematics, IK round trips."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.hands.chain import Chain, Joint, JointType
from graspcli.hands.ik import limit_margin, reach
from graspcli.geometry.se3 import adjoint, inverse, pose, revolute_twist, rpy_from_matrix, rpy_matrix, twist_exp
from graspcli.spec.hand import load_hand

from hand_helpers import HANDS, SHIPPED_HANDS, fd_spatial_jacobian, random_theta


@pytest.fixture(scope="module", params=[p.name for p in SHIPPED_HANDS])
def hand(request):
    return load_hand(HANDS / request.param)[0]


def test_rpy_round_trip():
    rng = np.random.default_rng(1)
    for _ in range(50):
        rpy = rng.uniform([-np.pi, -1.5, -np.pi], [np.pi, 1.5, np.pi])
        R = rpy_matrix(rpy)
        assert np.allclose(R.T @ R, np.eye(3), atol=1e-14) and np.isclose(np.linalg.det(R), 1.0)
        assert np.allclose(rpy_from_matrix(R), rpy, atol=1e-12)
    # fixed-axis XYZ: roll about x first, then pitch about y, then yaw about z
    assert np.allclose(rpy_matrix([0.3, 0, 0]) @ [0, 1, 0], [0, np.cos(0.3), np.sin(0.3)])


def test_twist_exponential_is_a_rotation_about_the_axis_line():
    q = np.array([0.1, -0.2, 0.3])
    w = np.array([0, 0, 1.0])
    g = twist_exp(revolute_twist(w, q), 0.7)
    assert np.allclose(g[:3, :3], rpy_matrix([0, 0, 0.7]))
    assert np.allclose(g[:3, :3] @ q + g[:3, 3], q)  # points on the axis stay put
    assert np.allclose(adjoint(g) @ adjoint(inverse(g)), np.eye(6))


def test_spatial_and_body_jacobians_match_finite_differences(hand):
    rng = np.random.default_rng(7)
    for finger in hand.fingers:
        for _ in range(5):
            th = random_theta(finger.chain, rng)
            Js = finger.chain.spatial_jacobian(th)
            assert np.allclose(Js, fd_spatial_jacobian(finger.chain, th), atol=1e-8), finger.name
            g = finger.chain.forward(th)
            Jb = finger.chain.body_jacobian(th)
            assert np.allclose(adjoint(g) @ Jb, Js, atol=1e-12)
            # tip velocity: the linear part of the body twist, rotated into the palm frame
            assert np.allclose(finger.chain.tip_jacobian(th), g[:3, :3] @ Jb[:3], atol=1e-12)


def test_urdf_chains_agree_with_yourdfpy_forward_kinematics():
    import yourdfpy

    hand, _ = load_hand(HANDS / "anthropomorphic.yaml")
    urdf = yourdfpy.URDF.load(str(HANDS / "anthropomorphic.urdf"), load_meshes=False)
    rng = np.random.default_rng(3)
    for _ in range(5):
        cfg = {}
        for f in hand.fingers:
            cfg.update(zip(f.joint_names, random_theta(f.chain, rng)))
        urdf.update_cfg(cfg)
        for f in hand.fingers:
            ours = f.chain.forward([cfg[n] for n in f.joint_names])
            theirs = urdf.get_transform(f"{f.name}_tip", "palm")
            assert np.allclose(ours, theirs, atol=1e-12), f.name


def test_urdf_limits_and_efforts_are_taken_from_the_file():
    hand, _ = load_hand(HANDS / "anthropomorphic.yaml")
    index = hand.finger("index")
    assert index.joint_names == ("index_abd", "index_mcp", "index_pip", "index_dip")
    assert np.allclose(index.chain.limits[1], [-0.2, 1.6])
    assert np.allclose(index.chain.max_torques, [0.6, 0.9, 0.6, 0.4])
    assert hand.dof == 16


def test_ik_round_trip_inside_limits(hand):
    rng = np.random.default_rng(11)
    for finger in hand.fingers:
        for _ in range(4):
            th = random_theta(finger.chain, rng)
            target = finger.chain.forward(th)[:3, 3]
            sol = reach(finger.chain, target, seed=5)
            assert sol.converged, (finger.name, sol.residual)
            assert np.linalg.norm(finger.chain.forward(sol.theta)[:3, 3] - target) <= 1e-9
            assert np.all(limit_margin(finger.chain, sol.theta) >= 0.0)


def test_ik_is_deterministic_and_reports_the_residual_of_an_unreachable_target():
    chain = Chain(
        (Joint("a", JointType.REVOLUTE, revolute_twist([0, 0, 1], [0, 0, 0]), -1.0, 1.0, 1.0),
         Joint("b", JointType.REVOLUTE, revolute_twist([0, 0, 1], [0.1, 0, 0]), -1.0, 1.0, 1.0)),
        pose(None, [0.2, 0, 0]),
    )
    far = np.array([0.5, 0.0, 0.0])  # 0.3 m beyond the stretched finger
    sol = reach(chain, far)
    assert not sol.converged and sol.residual == pytest.approx(0.3, abs=1e-6)
    behind = np.array([-0.2, 0.0, 0.0])  # on the reach circle, but only with |θa| = π > 1
    s1, s2 = reach(chain, behind, seed=2), reach(chain, behind, seed=2)
    assert not s1.converged and np.array_equal(s1.theta, s2.theta)
    assert np.all(np.abs(s1.theta) <= 1.0)
