"""Every metric is invariant under a rigid motion of the whole grasp (contacts, frames, COM)."""
from __future__ import annotations

import numpy as np
import pytest
from quality_cases import cube4, planar_antipodal, random_closed, random_rotation, soft_box

from graspcli.quality import BASE_METRICS, QualityContext, evaluate

#: Every base metric but the slow L∞ volume (its vertex enumeration is checked elsewhere).
NAMES = [n for n in BASE_METRICS if n != "volume_linf"]


@pytest.mark.parametrize("case", ["cube", "soft", "random"])
def test_rigid_motion_invariance(case):
    rng = np.random.default_rng(17)
    s = {"cube": cube4, "soft": soft_box, "random": lambda: random_closed(rng, 4, "point").with_contacts(random_closed(rng, 4, "point").contacts)}[case]()
    if case == "random":
        s = type(s)(s.contacts, np.array([0.0, 0, -2.0, 0.01, 0, 0]), s.reference_point, s.torque_length)
    R, t = random_rotation(rng), rng.normal(size=3)
    ca, cb = QualityContext(s, 8), QualityContext(s.moved(R, t), 8)
    a, b = evaluate(NAMES, ca), evaluate(NAMES, cb)
    for n in NAMES:
        if a[n] is None:
            assert b[n] is None
            continue
        tol = 1e-9
        if n == "epsilon_l1_exact":  # a certified bracket: equal to within its width
            ea, eb = ca.evidence()[n], cb.evidence()[n]
            tol = max(ea["upper"] - ea["lower"], eb["upper"] - eb["lower"]) + 1e-9
        assert b[n] == pytest.approx(a[n], rel=tol, abs=tol), n


def test_analytic_center_lb_of_a_symmetric_grasp_is_the_same_in_any_frame():
    # The best local maximum of a non-convex ascent: its starts were singular vectors, which the cube's
    # symmetry leaves free within its repeated singular values, and G's columns, whose tangents follow the
    # world axes; a rotated cube started elsewhere and ended at another maximum (15.19 against 14.74).
    from graspcli.closure.force_closure import force_closure
    from graspcli.quality.algebraic import analytic_center_lb

    rng = np.random.default_rng(17)
    s = cube4()
    g = analytic_center_lb(s, force_closure(s).internal_force)
    for _ in range(6):
        moved = s.moved(random_rotation(rng), rng.normal(size=3))
        assert analytic_center_lb(moved, force_closure(moved).internal_force) == pytest.approx(g, rel=1e-9)


def test_ascent_starts_move_with_the_grasp():
    from graspcli.quality.algebraic import ascent_directions

    rng = np.random.default_rng(4)
    for s in (cube4(), random_closed(rng, 4, "point"), random_closed(rng, 3, "soft")):
        R = random_rotation(rng)
        a, b = ascent_directions(s), ascent_directions(s.moved(R, rng.normal(size=3)))
        assert a.shape == b.shape
        assert np.allclose(b, a @ np.kron(np.eye(2), R).T, atol=1e-9)  # forces and torques both turn by R
        assert np.linalg.matrix_rank(a) == s.p  # they span the wrench space
    # an antipodal soft pair turns freely about its axis: its own wrenches reach only the axis' force and
    # torque, and a basis of the rest is added to span the wrench space
    a = ascent_directions(soft_box())
    assert np.linalg.matrix_rank(a) == 6


def test_planar_rotation_invariance():
    rng = np.random.default_rng(2)
    s = planar_antipodal(0.4)
    th = 0.7
    R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    names = [n for n in NAMES if n != "volume_linf"]
    # the planar frame rule (t = ẑ × n) turns with the normal: rebuild the contacts moved
    from graspcli.contact.models import Contact

    t = rng.normal(size=2)
    moved = tuple(Contact(R @ c.position + t, R @ c.normal, c.model, c.mu) for c in s.contacts)
    s2 = type(s)(moved, np.concatenate((R @ s.external_wrench[:2], s.external_wrench[2:])), R @ s.reference_point + t, s.torque_length)
    a = evaluate(names, QualityContext(s, 8))
    b = evaluate(names, QualityContext(s2, 8))
    for n in names:
        if a[n] is None:  # e.g. margin_load_scale without a normal-force bound
            assert b[n] is None, n
            continue
        assert b[n] == pytest.approx(a[n], rel=1e-7, abs=1e-9), n
