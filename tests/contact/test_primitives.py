"""The stacked primitive forces and force directions: entry for entry those of one contact."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.contact.cones import primitive_forces
from graspcli.contact.models import Contact, ContactModel
from graspcli.contact.primitives import cone_is_ray, force_directions, model_primitive_forces, stacked_primitive_forces

SPATIAL = ["frictionless", "point", "soft", "soft-linear"]


def _contacts(model: str, n: int, planar: bool = False) -> list[Contact]:
    rng = np.random.default_rng(3)
    d = 2 if planar else 3
    return [Contact(rng.normal(size=d), rng.normal(size=d), model, float(rng.uniform(0.2, 1.0)),
                    0.0 if planar or model in ("point", "frictionless") else float(rng.uniform(0.001, 0.01)))
            for _ in range(n)]


@pytest.mark.parametrize("model", SPATIAL)
@pytest.mark.parametrize("edges", [3, 8])
def test_model_primitives_are_the_contacts(model, edges):
    for c in _contacts(model, 4):
        np.testing.assert_array_equal(model_primitive_forces(c.model, c.mu, c.mu_torsion, edges), primitive_forces(c, edges))


@pytest.mark.parametrize("model", SPATIAL)
@pytest.mark.parametrize("edges", [2, 8])
def test_stacked_primitives_are_the_contacts(model, edges):
    cs = _contacts(model, 5)
    if edges < 3 and model != "frictionless":
        with pytest.raises(ValueError, match="cone_edges"):
            stacked_primitive_forces(cs, edges)
        return
    np.testing.assert_array_equal(stacked_primitive_forces(cs, edges), np.stack([primitive_forces(c, edges) for c in cs]))


@pytest.mark.parametrize("model", ["frictionless", "point"])
def test_planar_stacked_primitives(model):
    cs = _contacts(model, 3, planar=True)
    np.testing.assert_array_equal(stacked_primitive_forces(cs, 8), np.stack([primitive_forces(c, 8) for c in cs]))


def test_few_edges_refused():
    with pytest.raises(ValueError, match="cone_edges"):
        model_primitive_forces(ContactModel.POINT, 0.5, 0.0, 2)


def test_ray_and_directions():
    t1, t2, n = np.eye(3)
    assert cone_is_ray(ContactModel.FRICTIONLESS) and not cone_is_ray(ContactModel.SOFT)
    assert [d.tolist() for d in force_directions(ContactModel.FRICTIONLESS, t1, t2, n)] == [n.tolist()]
    assert [d.tolist() for d in force_directions(ContactModel.POINT, t1, t2, n)] == [t1.tolist(), t2.tolist(), n.tolist()]
