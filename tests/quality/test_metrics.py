"""The first quality set: ε L1, volume L1, σmin, isotropy, ψ (contract §4)."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.closure import force_closure
from graspcli.contact import Contact
from graspcli.quality import METRICS, QualityContext, evaluate
from graspcli.quality.wrench_space import epsilon_l1, primitive_wrenches
from graspcli.wrench import WrenchSystem

from conftest import box_contacts, random_rotation, sphere_grasp

NAMES = ["epsilon_l1", "volume_l1", "min_singular", "isotropy", "psi"]


def test_reference_values_of_the_cube():
    s = WrenchSystem(box_contacts(), np.zeros(6), np.zeros(3), 0.05196152422706632)
    q = evaluate(NAMES, QualityContext(s))
    assert q == pytest.approx({"epsilon_l1": 0.132234, "volume_l1": 0.0038032, "min_singular": 0.902671,
                               "isotropy": 0.451335, "psi": 0.0}, rel=2e-6, abs=1e-6)


def test_epsilon_is_the_distance_to_the_nearest_facet_by_brute_force():
    """ε equals the minimum over random directions of the support function (a lower-envelope check)."""
    from scipy.spatial import ConvexHull

    s = WrenchSystem(box_contacts(), np.zeros(6), np.zeros(3), 0.0519615)
    W = primitive_wrenches(s, 8)
    eps = epsilon_l1(s, 8)
    rng = np.random.default_rng(0)
    d = rng.normal(size=(20000, 6))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    support = (d @ W.T).max(axis=1)
    assert support.min() >= eps - 1e-12  # every direction reaches at least ε
    hull = ConvexHull(W)
    # the nearest facet's normal attains it
    i = int(np.argmax(hull.equations[:, -1]))
    assert (hull.equations[i, :-1] @ W.T).max() == pytest.approx(eps, rel=1e-9)


def test_epsilon_zero_iff_not_force_closure(rng):
    branches = {True: 0, False: 0}
    for model in ("point", "soft"):
        for _ in range(15):
            s = sphere_grasp(rng, int(rng.integers(2, 5)), model, mu=0.5)
            r = force_closure(s)
            eps = epsilon_l1(s, 16)
            branches[r.force_closure] += 1
            if not r.force_closure:
                assert eps == 0.0  # the inscribed pyramid lies inside the exact cone
            else:
                # closed with room to spare (the 16-edge pyramid loses 1 − cos(π/16) ≈ 2 % of μ):
                # the linearised wrench space holds a ball about the origin
                assert r.margin > 0.05
                assert eps > 0.0, (model, s.k, r.margin)
    assert branches[True] >= 5 and branches[False] >= 5  # both sides of the iff are exercised


def test_doubling_cone_edges_never_decreases_epsilon(rng):
    for _ in range(10):
        s = sphere_grasp(rng, 4, "point", mu=0.7)
        e4, e8, e16 = (epsilon_l1(s, e) for e in (4, 8, 16))
        assert e4 <= e8 + 1e-12 and e8 <= e16 + 1e-12


def test_invariance_under_rigid_motion(rng):
    for _ in range(5):
        s = sphere_grasp(rng, 4, "soft", mu=0.6)
        R, t = random_rotation(rng), rng.normal(size=3)
        q1 = evaluate(["min_singular", "isotropy", "psi"], QualityContext(s))
        q2 = evaluate(["min_singular", "isotropy", "psi"], QualityContext(s.moved(R, t)))
        assert q2 == pytest.approx(q1, rel=1e-9, abs=1e-12)
        # ε moves with the linearised cones' orientation only by the linearisation error
        assert epsilon_l1(s.moved(R, t), 64) == pytest.approx(epsilon_l1(s, 64), rel=2e-2, abs=1e-9)


def test_lambda_normalised_quality_is_scale_free(rng):
    for _ in range(5):
        s = sphere_grasp(rng, 4, "soft", mu=0.6, mu_torsion=0.01)
        k = 13.0
        cs = tuple(Contact(k * c.position, c.normal, c.model, c.mu, k * c.mu_torsion) for c in s.contacts)
        s2 = WrenchSystem(cs, s.external_wrench, k * s.reference_point, k * s.torque_length)
        q1, q2 = (evaluate(NAMES, QualityContext(x)) for x in (s, s2))
        assert q2 == pytest.approx(q1, rel=1e-8, abs=1e-12)


def test_psi_is_zero_for_balanced_and_positive_otherwise():
    s = WrenchSystem(box_contacts(), np.zeros(6), np.zeros(3), 0.05)
    assert METRICS["psi"](QualityContext(s)) == pytest.approx(0.0, abs=1e-20)
    one_sided = WrenchSystem((Contact([0, -0.05, 0], [0, 1, 0]), Contact([0.01, -0.05, 0], [0, 1, 0])), np.zeros(6), np.zeros(3), 0.05)
    # ‖2 n‖² plus the torque of the offset contact, (0.01 m × 1 N)/λ = 0.2, squared
    assert METRICS["psi"](QualityContext(one_sided)) == pytest.approx(4.0 + 0.2**2)


def test_planar_metrics():
    th = 2 * np.pi * np.arange(3) / 3
    disk = tuple(Contact(0.04 * np.array([np.cos(t), np.sin(t)]), -np.array([np.cos(t), np.sin(t)]), "point", 0.4) for t in th)
    s = WrenchSystem(disk, np.zeros(3), np.zeros(2), 0.04)
    q = evaluate(["min_singular", "isotropy", "psi", "epsilon_l1"], QualityContext(s))
    assert q["isotropy"] == pytest.approx(1.0)  # threefold symmetry: GGᵀ ∝ I
    assert q["psi"] == pytest.approx(0.0, abs=1e-20)
    assert q["epsilon_l1"] > 0
