"""Degenerate posture sets: postures that do not vary have no eigenpostures (not rounding noise), and postures
outside the hand's joint limits are used as given but named."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.kinematics.synergies import (LIMIT_VIOLATIONS_SHOWN, limit_violations, no_variation_message,
                                           principal_synergies)
from graspcli.spec.hand import load_hand
from graspcli.spec.kinematics import read_postures
from hand_helpers import HANDS

HAND, _ = load_hand(HANDS / "anthropomorphic.yaml")
NAMES, POSTURES = read_postures(HANDS / "anthropomorphic-postures.csv", HAND.joint_names)
#: A power grasp of the shipped set, to six decimals: its mean over five copies is off by rounding.
POWER = [0.834380, 0.450314, 1.168132, 1.251570, 0.0, 0.856060, 0.936315, 0.668797,
         0.0, 0.790337, 0.864431, 0.617450, 0.0, 0.856060, 0.936315, 0.668797]


def test_identical_postures_have_no_eigenpostures():
    C = np.tile(POWER, (5, 1))  # centring leaves rounding: variance 3e-32 rad² along a noise direction
    syn = principal_synergies(C)
    assert syn.variances.tolist() == [0.0] * 4  # exactly, not 3e-32 rad² of rounding
    assert syn.explained.tolist() == [0.0] * 4  # not 1.0 of the rounding
    assert not np.any(syn.components)  # no direction: zero columns, not a noise eigenposture
    assert not syn.varies
    assert 0.0 < syn.spread < 1e-28  # what was computed, kept for the message
    np.testing.assert_array_equal(syn.mean, C.mean(axis=0))
    np.testing.assert_array_equal(syn.project(POSTURES[7], 3), syn.mean)  # every posture projects onto the mean
    np.testing.assert_array_equal(syn.coefficients(POSTURES[7], 3), np.zeros(3))
    msg = no_variation_message(syn)
    assert msg.startswith(f"synergies: the postures do not vary (variance {syn.spread:.3g} rad², 5 postures)")


def test_all_zero_postures_do_not_vary_either():
    syn = principal_synergies(np.zeros((4, 16)))
    assert not syn.varies and syn.spread == 0.0 and "variance 0 rad²" in no_variation_message(syn)


def test_postures_that_vary_are_unchanged():
    syn = principal_synergies(POSTURES)
    assert syn.varies and syn.spread == pytest.approx(float(np.sum(syn.variances)), rel=1e-12)
    assert syn.cumulative[2] == pytest.approx(0.984, abs=5e-4)  # the shipped set's 98.4 %
    two = np.vstack((POSTURES[0], POSTURES[0] + 1e-6))  # a small but real spread is a synergy
    assert principal_synergies(two).varies


def test_shipped_postures_are_within_the_limits():
    assert limit_violations(HAND, POSTURES, NAMES) == []


def test_postures_outside_the_limits_are_named_by_row_and_joint():
    C = POSTURES.copy()
    j = HAND.joint_names.index("index_mcp")
    lo, hi = (float(x) for x in HAND.finger("index").chain.limits[1])
    C[4, j] = 10.0 * hi  # ten times past the upper limit
    (msg,) = limit_violations(HAND, C, NAMES)
    assert msg == (f"synergies: 1 of {len(C)} postures are outside the hand's joint limits (used as given): "
                   f"row 5 {NAMES[4]!r}: index_mcp = {10.0 * hi:.6g} rad not in [{lo:.6g}, {hi:.6g}]")
    many = POSTURES * 10.0 + 5.0
    (msg,) = limit_violations(HAND, many, NAMES)
    assert msg.startswith(f"synergies: {len(C)} of {len(C)} postures are outside")
    assert msg.count("row ") == LIMIT_VIOLATIONS_SHOWN and msg.endswith(f"; and {len(C) - LIMIT_VIOLATIONS_SHOWN} more postures")
    assert limit_violations(HAND, C[:4], None) == []  # the row is numbered in the set it is given
