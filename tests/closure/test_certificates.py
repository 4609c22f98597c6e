"""verify_internal_forces: the stacked check is verify_internal_force's, grasp by grasp."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.closure.certificates import verify_internal_force, verify_internal_forces
from graspcli.closure.margin_kernel import solve_margins
from graspcli.contact.models import Contact
from graspcli.wrench.system import WrenchSystem


def _systems(rng, model, k, count):
    out = []
    for _ in range(count):
        p = rng.normal(size=(k, 3))
        cs = tuple(Contact(a, -a + 0.5 * rng.normal(size=3), model, rng.uniform(0.2, 0.9),
                           0.01 if model == "soft" else 0.0) for a in p)
        out.append(WrenchSystem(cs, np.zeros(6), np.zeros(3), 1.0))
    return out


def s0_normal(systems):
    return systems[0].normal_indices


@pytest.mark.parametrize("model,k", [("point", 4), ("soft", 3), ("frictionless", 12)])
def test_stacked_check_is_the_single_one(model, k):
    rng = np.random.default_rng(21)
    systems = _systems(rng, model, k, 30)
    # the kernel's optimal internal forces (inside the cones on closure grasps), some pushed outside, some random
    X = solve_margins(systems).x.copy()
    X[10:20, s0_normal(systems)] -= 2.0
    X[20:] = rng.normal(size=X[20:].shape)
    X[3, 0] = np.nan
    X[4] = 0.0
    got = verify_internal_forces(systems, X)
    oks = set()
    for s, x, g in zip(systems, X, got):
        want = verify_internal_force(s, x)
        oks.add(want.ok)
        assert g.ok == want.ok
        assert g.value == pytest.approx(want.value, rel=1e-12, abs=1e-14)
        assert g.residual == pytest.approx(want.residual, rel=1e-9, abs=1e-15) or g.residual == want.residual
    assert oks == {True, False}


def test_wrong_shape_is_refused():
    systems = _systems(np.random.default_rng(1), "point", 3, 2)
    with pytest.raises(ValueError):
        verify_internal_forces(systems, np.zeros((2, 5)))
