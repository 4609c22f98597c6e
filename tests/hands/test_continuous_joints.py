"""Unlimited (URDF ``continuous``) joints: the IK's starting configuration is computed without inf − inf.

The mid-range of a joint is taken only where both its limits are finite; a continuous joint starts
at 0, as before, and no NumPy ``RuntimeWarning`` reaches the user's terminal.
"""
from __future__ import annotations

import warnings

import numpy as np

from graspcli.hands.ik import reach_coupled
from graspcli.hands.model import home_positions, mid_range
from graspcli.spec.hand import load_hand

URDF = """<?xml version="1.0"?>
<robot name="g">
  <link name="wrist"/>
  <link name="la"/><link name="lb"/>
  <link name="ra"/><link name="rb"/>
  <joint name="l1" type="continuous"><parent link="wrist"/><child link="la"/><origin xyz="0 -0.04 0.03"/><axis xyz="1 0 0"/><limit effort="3" velocity="1"/></joint>
  <joint name="l2" type="fixed"><parent link="la"/><child link="lb"/><origin xyz="0 0 0.06"/></joint>
  <joint name="r1" type="revolute"><parent link="wrist"/><child link="ra"/><origin xyz="0 0.04 0.03" rpy="0 0 3.14159265359"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="3" velocity="1"/></joint>
  <joint name="r2" type="fixed"><parent link="ra"/><child link="rb"/><origin xyz="0 0 0.06"/></joint>
</robot>
"""
HAND = """name: continuous
urdf: g.urdf
palm_link: wrist
fingers:
  - {name: left, tip_link: lb, radius: 0.005, max_force: 20}
  - {name: right, tip_link: rb, radius: 0.005, max_force: 20}
"""


def _hand(tmp_path):
    (tmp_path / "g.urdf").write_text(URDF)
    (tmp_path / "hand.yaml").write_text(HAND)
    return load_hand(tmp_path / "hand.yaml")[0]


def test_mid_range_skips_unlimited_sides_without_a_warning():
    lim = np.array([[-np.inf, np.inf], [-1.0, 0.5], [0.2, np.inf], [-np.inf, -0.3]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        mid = mid_range(lim)
    np.testing.assert_array_equal(mid, [0.0, -0.25, 0.2, -0.3])  # 0 on an unlimited side, clipped into range


def test_continuous_joint_ik_runs_without_runtime_warnings(tmp_path):
    hand = _hand(tmp_path)
    assert np.isinf(hand.actuated_limits()).any()  # the continuous joint is unlimited
    fingers = [hand.finger("left"), hand.finger("right")]
    q = {"left": np.array([0.4]), "right": np.array([-0.3])}
    targets = [f.chain.forward(q[f.name])[:3, 3] for f in fingers]
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a RuntimeWarning (invalid value in add) fails the test
        home = home_positions(fingers[0].chain)
        sol = reach_coupled(hand, fingers, targets)
    np.testing.assert_array_equal(home, [0.0])
    assert sol.converged
    for f, p in zip(fingers, targets):
        np.testing.assert_allclose(f.chain.forward(sol.thetas[f.name])[:3, 3], p, atol=1e-9)
