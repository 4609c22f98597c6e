"""Contact frames, cone depths, dual cones, LMI blocks and linearised primitives."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspcli.contact import Contact, ContactModel, contact_frame, planar_contact_frame
from graspcli.contact.cones import cone_depth, cone_state, dual_depth, friction_use, lmi_block, primitive_forces

finite = st.floats(-10, 10, allow_nan=False, allow_infinity=False)
vec3 = st.tuples(finite, finite, finite).filter(lambda v: np.linalg.norm(v) > 1e-3)


@given(vec3)
def test_contact_frame_rule(n):
    R = contact_frame(n)
    nn = np.asarray(n) / np.linalg.norm(n)
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)
    np.testing.assert_allclose(R[:, 2], nn, atol=1e-12)
    k = int(np.argmin(np.abs(nn)))  # least aligned world axis, first on ties
    e = np.eye(3)[k]
    t1 = np.cross(e, nn)
    np.testing.assert_allclose(R[:, 0], t1 / np.linalg.norm(t1), atol=1e-12)


def test_contact_frame_ties_take_the_first_axis():
    # n = y: x and z tie (|e·n| = 0): x is taken, t1 = x × y = z (the MLS box's first frame)
    np.testing.assert_allclose(contact_frame([0, 1, 0]), [[0, 1, 0], [0, 0, 1], [1, 0, 0]], atol=0)


def test_planar_frame():
    R = planar_contact_frame([0, 2])
    np.testing.assert_allclose(R, [[-1, 0], [0, 1]])


def test_zero_normal_is_rejected():
    with pytest.raises(ValueError, match="non-zero"):
        Contact([0, 0, 0], [0, 0, 0])


def _rand_x(rng, model):
    dim = ContactModel(model).dim()
    return rng.normal(size=dim) + (np.eye(dim)[ContactModel(model).normal_index()] * rng.uniform(0, 2))


@pytest.mark.parametrize("model", ["point", "soft"])
def test_lmi_block_psd_iff_in_cone_and_depth_is_lambda_min(rng, model):
    """MLS §5.2 Property 2 (and its SFC exercise): P_i ⪰ 0 ⇔ x_i ∈ FC_i."""
    c = Contact([0, 0, 0], [0, 0, 1], model, mu=0.7, mu_torsion=0.02)
    for _ in range(2000):
        x = _rand_x(rng, model) * np.array([1, 1, 1, 0.02][: c.dim])
        P = lmi_block(c, x)
        lam = np.linalg.eigvalsh(P).min()
        assert lam == pytest.approx(cone_depth(c, x), abs=1e-12)
        if abs(lam) > 1e-9:
            assert (lam >= 0) == (cone_depth(c, x) >= 0)


def test_soft_linear_has_no_lmi_block():
    c = Contact([0, 0, 0], [0, 0, 1], "soft-linear", 0.5, 0.01)
    with pytest.raises(ValueError):
        lmi_block(c, [0, 0, 1, 0])


@pytest.mark.parametrize("model", ["frictionless", "point", "soft", "soft-linear"])
def test_dual_depth_is_min_over_unit_normal_cone_forces(rng, model):
    """h(y) = min{y·x : x ∈ FC, fn = 1}: no cone force does better than h, the boundary attains it."""
    c = Contact([0, 0, 0], [0, 0, 1], model, 0.6, 0.015)
    prims = primitive_forces(c, 720)  # dense boundary sampling (plus torsion primitives)
    for _ in range(200):
        y = rng.normal(size=c.dim)
        h = dual_depth(c, y)
        if model in ("soft",):
            # elliptic cone: sample the whole boundary ellipsoid of (ft/μ, mn/μt)
            d = rng.normal(size=(4000, 3))
            d /= np.linalg.norm(d, axis=1, keepdims=True)
            xs = np.column_stack((0.6 * d[:, 0], 0.6 * d[:, 1], np.ones(4000), 0.015 * d[:, 2]))
        elif model == "soft-linear":
            a = rng.uniform(0, 1, 4000)
            th = rng.uniform(0, 2 * np.pi, 4000)
            sg = rng.choice([-1, 1], 4000)
            inner = np.column_stack((0.6 * a * np.cos(th), 0.6 * a * np.sin(th), np.ones(4000), sg * 0.015 * (1 - a)))
            xs = np.vstack((prims, inner))  # extreme points: the friction circle and the two torsion tips
        else:
            xs = prims
        vals = xs @ y
        assert vals.min() >= h - 1e-12
        assert vals.min() <= h + 5e-3 * np.linalg.norm(y)


def test_primitives_lie_on_the_cone_boundary():
    c = Contact([0, 0, 0], [0, 0, 1], "soft", 0.5, 0.01)
    for x in primitive_forces(c, 8):
        assert cone_depth(c, x) == pytest.approx(0.0, abs=1e-12)
    assert primitive_forces(c, 8).shape == (10, 4)  # 8 edges + 2 torsion primitives
    p = Contact([0, 0], [0, 1], "point", 0.5)
    assert primitive_forces(p, 8).shape == (2, 2)


def test_friction_use():
    c = Contact([0, 0, 0], [0, 0, 1], "point", 0.5)
    assert friction_use(c, [0.25, 0.0, 1.0]) == pytest.approx(0.5)
    assert friction_use(c, [0.0, 0.0, 0.0]) == 0.0
    s = Contact([0, 0, 0], [0, 0, 1], "soft", 0.5, 0.01)
    assert friction_use(s, [0.3, 0.0, 1.0, 0.008]) == pytest.approx(np.hypot(0.6, 0.8))


@pytest.mark.parametrize("model", ["point", "soft", "soft-linear", "frictionless"])
def test_cone_state_is_depth_and_use_bit_for_bit(rng, model):
    """cone_state(c, x, unloaded) == (cone_depth(c, x), friction_use(c, x, unloaded)), exactly, and the depth's
    tangential norm is np.linalg.norm's: the report's cone_depth / friction_use come from it."""
    c = Contact([0, 0, 0], rng.normal(size=3), model, 0.6, 0.004)
    for _ in range(2000):
        x = _rand_x(rng, model) * 10.0 ** rng.integers(-6, 4)
        unloaded = float(rng.choice([0.0, abs(x[c.normal_index]) * rng.uniform(0.5, 1.5)]))
        depth, use = cone_state(c, x, unloaded)
        assert (depth, use) == (cone_depth(c, x), friction_use(c, x, unloaded))
        if model == "point":
            assert depth == x[2] - float(np.linalg.norm(x[:2])) / c.mu
