"""Grasp maps of a stack of systems, computed at once: bit for bit each system's own."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.contact.models import Contact
from graspcli.wrench.system import WrenchSystem, prime_grasp_maps

KEYS = ("grasp_map", "row_scale", "col_scale", "scaled_grasp_map")


def _systems(rng, n, models):
    out = []
    for _ in range(n):
        d = rng.normal(size=(len(models), 3))
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        scale = rng.uniform(1e-3, 10.0)
        cs = tuple(Contact(scale * di, -di, m, mu=0.5, mu_torsion=0.01 * scale) for di, m in zip(d, models))
        out.append(WrenchSystem(cs, rng.normal(size=6), rng.normal(size=3) * scale, float(rng.uniform(0.01, 2.0))))
    return out


@pytest.mark.parametrize("models", [("point",) * 4, ("soft",) * 3, ("frictionless", "soft", "point", "soft", "point")])
def test_primed_maps_are_the_properties_bit_for_bit(models):
    rng = np.random.default_rng(len(models))
    fresh = _systems(rng, 200, models)
    rng = np.random.default_rng(len(models))
    primed = _systems(rng, 200, models)
    prime_grasp_maps(primed)
    for a, b in zip(fresh, primed):
        assert all(k in b.__dict__ for k in KEYS)  # computed by the stacked pass, not by the properties
        for k in KEYS:
            got, want = getattr(b, k), getattr(a, k)
            assert got.dtype == want.dtype and got.flags.c_contiguous and not got.flags.writeable
            np.testing.assert_array_equal(got, want)


def test_mixed_layouts_planar_and_computed_systems_are_left_alone():
    rng = np.random.default_rng(3)
    points, softs = _systems(rng, 3, ("point",) * 3), _systems(rng, 1, ("soft",) * 3)
    planar = WrenchSystem((Contact(np.array([0.1, 0.0]), np.array([-1.0, 0.0]), "point", 0.5),
                           Contact(np.array([-0.1, 0.0]), np.array([1.0, 0.0]), "point", 0.5)),
                          np.zeros(3), np.zeros(2), 0.1)
    done = points[0].grasp_map
    prime_grasp_maps(points + softs + [planar])
    assert points[0].grasp_map is done  # already computed: kept
    assert "grasp_map" in points[1].__dict__ and "grasp_map" in points[2].__dict__
    assert "grasp_map" not in softs[0].__dict__  # a layout of one: the property computes it on use
    assert "grasp_map" not in planar.__dict__
