"""Robust metrics: seeded Monte Carlo over friction, positions (re-projected) and normals."""
from __future__ import annotations

import numpy as np
import pytest
from quality_cases import cube4, planar_antipodal

from graspcli.geometry import Box, Sphere
from graspcli.quality import METRICS, QualityContext, RobustSettings, evaluate, robust


def ctx(settings, body=None, system=None):
    return QualityContext(system or cube4(), 8, robust=settings, body=body)


def test_reproducible_with_seed_and_different_without():
    st = RobustSettings(samples=12, mu_sigma=0.05, position_sigma=0.002, normal_sigma=0.05, seed=4)
    a = evaluate(["robust_epsilon_l1", "p_force_closure"], ctx(st, Box((0.06, 0.06, 0.06))))
    b = evaluate(["robust_epsilon_l1", "p_force_closure"], ctx(st, Box((0.06, 0.06, 0.06))))
    assert a == b
    c = evaluate(["robust_epsilon_l1"], ctx(RobustSettings(12, 0.05, 0.002, 0.05, seed=5), Box((0.06, 0.06, 0.06))))
    assert c["robust_epsilon_l1"] != a["robust_epsilon_l1"]


def test_zero_noise_gives_the_nominal_value():
    st = RobustSettings(samples=3)
    c = ctx(st)
    v = evaluate(["robust_epsilon_l1", "robust_min_singular", "p_force_closure"], c)
    assert v["robust_epsilon_l1"] == pytest.approx(METRICS["epsilon_l1"](c), abs=1e-15)
    assert v["robust_min_singular"] == pytest.approx(METRICS["min_singular"](c), abs=1e-15)
    assert v["p_force_closure"] == 1.0
    stats = c.evidence()["robust"]["metrics"]["epsilon_l1"]
    assert stats["std"] == pytest.approx(0.0, abs=1e-15)


def test_samples_stay_on_the_surface_when_reprojected():
    body = Box((0.06, 0.06, 0.06))
    st = RobustSettings(samples=20, position_sigma=0.003, seed=1)
    for s in robust.perturbed_systems(cube4(), st, body):
        P = np.array([c.position for c in s.contacts])
        assert np.all(body.surface_distance(P) <= 1e-12)
        for c in s.contacts:  # inward face normals of the box
            assert np.isclose(np.abs(c.normal).max(), 1.0)
    # without a body the points leave the surface
    P = np.array([[c.position for c in s.contacts] for s in robust.perturbed_systems(cube4(), st, None)]).reshape(-1, 3)
    assert np.max(body.surface_distance(P)) > 1e-4


def test_normal_tilt_has_the_asked_spread():
    st = RobustSettings(samples=400, normal_sigma=0.02, seed=2)
    ang = [np.arccos(np.clip(c.normal @ c0.normal, -1, 1)) for s in robust.perturbed_systems(cube4(), st) for c, c0 in zip(s.contacts, cube4().contacts)]
    # the tilt is σ‖z_t‖ with z_t a 2-D Gaussian: Rayleigh, mean σ√(π/2)
    assert np.mean(ang) == pytest.approx(0.02 * np.sqrt(np.pi / 2), rel=0.08)


def test_friction_noise_keeps_mu_positive():
    st = RobustSettings(samples=200, mu_sigma=0.5, seed=0)
    mus = [c.mu for s in robust.perturbed_systems(cube4(), st) for c in s.contacts]
    assert min(mus) >= robust.MU_FLOOR
    assert np.std(mus) > 0.2


def test_converges_as_samples_grow():
    body = Box((0.06, 0.06, 0.06))
    means, stds = [], []
    for n in (50, 400):
        c = ctx(RobustSettings(samples=n, mu_sigma=0.03, position_sigma=0.002, seed=11), body)
        evaluate(["robust_epsilon_l1"], c)
        st = c.evidence()["robust"]["metrics"]["epsilon_l1"]
        means.append(st["mean"])
        stds.append(st["std"])
    # the two estimates agree to within the standard error of the smaller one
    assert abs(means[0] - means[1]) <= 4 * stds[1] / np.sqrt(50)
    assert stds[0] == pytest.approx(stds[1], rel=0.35)


def test_statistics_and_quantile_sense():
    st = robust.statistics([1.0, 2.0, 3.0, None, 4.0], 0.25, True)
    assert st["defined"] == 4 and st["mean"] == 2.5 and st["quantile"] == pytest.approx(1.75)
    assert robust.statistics([1.0, 2.0, 3.0, 4.0], 0.25, False)["quantile"] == pytest.approx(3.25)
    assert robust.statistics([None], 0.1, True)["mean"] is None


def test_planar_robust():
    s = planar_antipodal(0.5)
    c = QualityContext(s, 8, robust=RobustSettings(samples=30, position_sigma=0.002, normal_sigma=0.05, seed=3), body=Sphere(0.05, dim=2))
    v = evaluate(["robust_epsilon_l1", "p_force_closure"], c)
    assert 0 < v["robust_epsilon_l1"] <= METRICS["epsilon_l1"](c) + 1e-12
    assert 0 < v["p_force_closure"] <= 1
