"""margin_rows: the kernel rows of x_i − t a_i ∈ FC_i agree with the closed-form cone depth, model by model."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.contact.cones import cone_depth
from graspcli.contact.margin_rows import cone_depths, has_margin_rows, margin_rows
from graspcli.contact.models import Contact


def _stack(rng, model, planar, B=6):
    d = 2 if planar else 3
    return [[Contact(rng.normal(size=d), rng.normal(size=d), model, rng.uniform(0.2, 0.9),
                     rng.uniform(0.005, 0.03) if model in ("soft", "soft-linear") else 0.0)] for _ in range(B)]


@pytest.mark.parametrize("model,planar", [("point", False), ("soft", False), ("frictionless", False),
                                          ("point", True), ("frictionless", True)])
def test_rows_measure_the_cone_depth(model, planar):
    rng = np.random.default_rng(3)
    grasps = _stack(rng, model, planar)
    c0 = grasps[0][0]
    m = c0.dim
    rows = margin_rows(grasps, (0,), m)
    assert rows.lorentz.shape[1] + rows.rows.shape[1] == 1
    for b, (c,) in enumerate(grasps):
        for _ in range(20):
            x = rng.normal(size=m)
            x[c.normal_index] = abs(x[c.normal_index]) + 0.5
            t = rng.uniform(-1.0, 1.0)
            z = np.append(x, t)
            shifted = x.copy()
            shifted[c.normal_index] -= t
            want = cone_depth(c, shifted)
            if rows.lorentz.shape[1]:
                v = rows.lorentz[b, 0] @ z
                got = v[0] - np.linalg.norm(v[1:])
            else:
                got = rows.rows[b, 0] @ z
            # in L⁴ exactly when x_i − t a_i is in the cone (the block's scale is that of the depth: fn − t first)
            assert got == pytest.approx(want, abs=1e-12)


def test_two_slots_land_at_their_offsets():
    rng = np.random.default_rng(5)
    grasps = [[Contact(rng.normal(size=3), rng.normal(size=3), "frictionless", 0.5),
               Contact(rng.normal(size=3), rng.normal(size=3), "soft", 0.5, 0.01)] for _ in range(3)]
    rows = margin_rows(grasps, (0, 1), 5)
    assert rows.lorentz.shape == (3, 1, 4, 6) and rows.rows.shape == (3, 1, 6)
    assert np.all(rows.rows[:, 0] == np.array([1.0, 0, 0, 0, 0, -1.0]))
    assert np.all(rows.lorentz[:, 0, :, 0] == 0.0)  # the frictionless slot's coordinate is not in the soft block
    assert np.all(rows.lorentz[:, 0, 0, 5] == -1.0)


def test_soft_linear_has_no_rows():
    c = Contact(np.zeros(3), np.array([0, 0, 1.0]), "soft-linear", 0.5, 0.01)
    assert not has_margin_rows(c)
    assert has_margin_rows(Contact(np.zeros(3), np.array([0, 0, 1.0]), "soft", 0.5, 0.01))
    with pytest.raises(ValueError):
        margin_rows([[c]], (0,), 4)


@pytest.mark.parametrize("model,planar", [("point", False), ("soft", False), ("frictionless", False), ("point", True)])
def test_cone_depths_are_cone_depth(model, planar):
    rng = np.random.default_rng(9)
    grasps = [g + h for g, h in zip(_stack(rng, model, planar), _stack(rng, model, planar))]  # two slots each
    dim = grasps[0][0].dim
    X = rng.normal(size=(len(grasps), 2 * dim))
    got = cone_depths(grasps, (0, dim), X)
    for b, g in enumerate(grasps):
        for i, c in enumerate(g):
            assert got[b, i] == pytest.approx(cone_depth(c, X[b, i * dim : (i + 1) * dim]), rel=1e-13, abs=1e-14)
