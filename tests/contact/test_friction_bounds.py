"""critical_friction / dual_critical_friction: the μ at which a force (a dual vector) leaves its cone."""
from __future__ import annotations

import math

import numpy as np
import pytest

from graspcli.contact.cones import cone_depth, critical_friction, dual_critical_friction, dual_depth
from graspcli.contact.models import Contact

MODELS = [("point", 0.0), ("soft", 0.01), ("soft-linear", 0.01)]


@pytest.mark.parametrize("model, mut", MODELS)
def test_critical_friction_puts_the_force_on_the_boundary(model, mut):
    rng = np.random.default_rng(3)
    c = Contact([0, 0, 0], [0, 0, 1], model, 0.5, mut)
    for _ in range(20):
        x = rng.normal(size=c.dim)
        x[2] = abs(x[2]) + 0.1
        mu = critical_friction(c, x)
        at = c.with_friction(mu)
        assert cone_depth(at, x) == pytest.approx(0.0, abs=1e-12)
        assert cone_depth(c.with_friction(mu * 1.01), x) > 0 > cone_depth(c.with_friction(mu * 0.99), x)


@pytest.mark.parametrize("model, mut", MODELS)
def test_dual_critical_friction_puts_the_vector_on_the_dual_boundary(model, mut):
    rng = np.random.default_rng(4)
    c = Contact([0, 0, 0], [0, 0, 1], model, 0.5, mut)
    for _ in range(20):
        y = rng.normal(size=c.dim)
        y[2] = abs(y[2]) + 0.1
        mu = dual_critical_friction(c, y)
        assert dual_depth(c.with_friction(mu), y) == pytest.approx(0.0, abs=1e-12)
        assert dual_depth(c.with_friction(mu * 0.99), y) > 0 > dual_depth(c.with_friction(mu * 1.01), y)


def test_edge_cases():
    c = Contact([0, 0, 0], [0, 0, 1], "point", 0.5)
    assert critical_friction(c, [0, 0, 1]) == 0.0
    assert critical_friction(c, [1, 0, 0]) == math.inf
    assert dual_critical_friction(c, [0, 0, 1]) == math.inf
    assert dual_critical_friction(c, [0, 0, -1]) == -math.inf
    f = Contact([0, 0, 0], [0, 0, 1], "frictionless")
    assert critical_friction(f, [1.0]) == 0.0 and critical_friction(f, [-1.0]) == math.inf


def test_with_friction_keeps_the_torsion_ratio_and_frame():
    c = Contact([0, 0, 0], [0, 0, 1], "soft", 0.5, 0.01, frame=np.array([[0, 1, 0], [-1, 0, 0], [0, 0, 1.0]]))
    d = c.with_friction(0.2)
    assert d.mu == 0.2 and d.mu_torsion == pytest.approx(0.004) and np.array_equal(d.frame, c.frame)
    e = c.friction_scaled(0.5)
    assert e.mu == 0.25 and e.mu_torsion == pytest.approx(0.005)
