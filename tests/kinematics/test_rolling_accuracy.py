"""A rolling trajectory says when it is not accurate, and when the bodies interpenetrate near the contact.

Accuracy: the pose check and the step-doubling estimate against ROLLING_POSITION_RTOL of the bodies'
length scale and ROLLING_ANGLE_TOL. Interpenetration: the relative curvature K_f + K~_o, the
second-order gap between the surfaces, is not positive semidefinite (a ball too big for a torus's saddle).
"""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.geometry.surface import PlaneChart, SphereChart, TorusChart, right_handed
from graspcli.kinematics.integrate import Profile
from graspcli.kinematics.montana import SurfacePair, local_contact, relative_curvature
from graspcli.kinematics.rolling import (ROLLING_ANGLE_TOL, ROLLING_POSITION_RTOL, interpenetrates,
                                         relative_curvature_eigenvalues, rolling_trajectory)

BALL_ON_PLANE = SurfacePair(right_handed(SphereChart(0.02)), PlaneChart())


def _roll(pair, eta0, omega, step=0.01, method="rk4", end=1.0):
    prof = Profile([0.0, end], [[0, 0, 0, *omega, 0]] * 2)
    return rolling_trajectory(pair, eta0, prof, step, method)


def test_a_diverged_integration_is_not_accurate():
    # 10^6 rad/s with 10 ms steps on a 2 cm ball: the pose is off by ~1e13 m
    tr = _roll(BALL_ON_PLANE, [0.5, 0.0, 0.0, 0.0, 0.0], (1.0e6, 0.0))
    acc = tr.accuracy
    assert tr.stopped is None  # it ran to the end ...
    assert not acc.within  # ... but its numbers are not the motion's
    assert acc.length == pytest.approx(0.02) and acc.position_tolerance == pytest.approx(ROLLING_POSITION_RTOL * 0.02)
    assert acc.angle_tolerance == ROLLING_ANGLE_TOL
    assert acc.position_error > 1e6 and acc.position_error >= np.max(tr.pose_error[:, 0])
    assert acc.exceeded_at == pytest.approx(0.01)  # the first step already
    (msg,) = tr.warnings
    assert msg.startswith("rolling: the integration error exceeds its tolerance from t = 0.01 s (position error ")
    assert "tolerance 2e-05 m" in msg and "take a shorter step or a higher-order integrator" in msg


def test_a_coarse_first_order_run_is_flagged_and_an_accurate_one_is_not():
    coarse = _roll(BALL_ON_PLANE, [0.5, 0.0, 0.0, 0.0, 0.3], (2.0, 0.0), method="euler", end=3.0)
    assert not coarse.accuracy.within  # euler at 10 ms: ~1 mm off on a 2 cm ball
    fine = _roll(BALL_ON_PLANE, [0.5, 0.0, 0.0, 0.0, 0.3], (2.0, 0.0), end=3.0)
    assert fine.accuracy.within and fine.accuracy.exceeded_at is None and fine.warnings == ()
    assert fine.accuracy.position_error < 1e-4 * fine.accuracy.position_tolerance


def test_the_error_estimate_counts_as_an_arc_length():
    # without the pose check's help: the estimate alone, mapped by the metric, exceeds the tolerance
    tr = _roll(BALL_ON_PLANE, [0.5, 0.0, 0.0, 0.0, 0.3], (2.0, 0.0), method="euler", end=3.0)
    est = tr.error_estimate
    loc = local_contact(BALL_ON_PLANE, tr.eta[-1])
    arc = max(np.linalg.norm(loc.finger.metric[0] @ est[-1, 0:2]), np.linalg.norm(loc.object.metric[0] @ est[-1, 2:4]))
    assert tr.accuracy.position_error >= arc > 0


BIG_BALL_IN_TORUS = SurfacePair(right_handed(SphereChart(0.05)), right_handed(TorusChart(0.06, 0.02)))


def test_a_ball_in_the_saddle_of_a_torus_interpenetrates_at_the_start():
    # a 5 cm ball on the inner equator (u = pi) of a torus whose hole is 4 cm: curvatures 20 + (50, -25)
    eta0 = [0.0, 0.0, np.pi, 0.0, 0.0]
    np.testing.assert_allclose(np.sort(np.diag(relative_curvature(BIG_BALL_IN_TORUS, eta0))), [-5.0, 70.0], atol=1e-9)
    tr = _roll(BIG_BALL_IN_TORUS, eta0, (1.0, 0.5))
    ip = tr.interpenetration
    assert ip is not None and ip.at_start and ip.time == 0.0
    np.testing.assert_allclose(ip.eigenvalues, [-5.0, 70.0], atol=1e-9)
    assert tr.warnings[0] == ("rolling: the bodies interpenetrate near the contact at the start: the relative curvature "
                              "K_f + K~_o is not positive semidefinite (eigenvalues -5, 70 1/m); the motion is integrated "
                              "as asked")
    assert tr.stopped is None and tr.accuracy.within  # integrated as asked, and accurately


def test_the_same_ball_outside_the_torus_does_not():
    tr = _roll(BIG_BALL_IN_TORUS, [0.0, 0.0, 0.0, np.pi, 0.0], (1.0, 0.5))  # the outer equator: convex on convex
    assert tr.interpenetration is None and tr.warnings == ()
    loc = local_contact(BIG_BALL_IN_TORUS, tr.eta[0])
    np.testing.assert_allclose(relative_curvature_eigenvalues(loc), [32.5, 70.0], atol=1e-9)


def test_interpenetration_is_a_negative_eigenvalue_beyond_the_singular_cut():
    assert interpenetrates([-5.0, 70.0])
    assert not interpenetrates([0.0, 70.0])  # singular (a cylinder on a plane): Montana's equations refuse it
    assert not interpenetrates([-1e-12, 70.0])  # rounding of a singular curvature
    assert not interpenetrates([32.5, 70.0])
