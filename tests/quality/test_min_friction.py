"""min_friction: the critical friction coefficient μ*, against closed forms and force-closure verdicts."""
from __future__ import annotations

import math

import numpy as np
import pytest

from graspcli.closure import force_closure
from graspcli.closure.certificates import verify_separating_wrench
from graspcli.contact.cones import cone_depth
from graspcli.contact.models import Contact
from graspcli.quality import METRICS, HIGHER_IS_BETTER, QualityContext
from graspcli.quality.min_friction import critical_friction_bracket, system_at_friction
from graspcli.tol import MIN_FRICTION_TOL
from graspcli.wrench.system import WrenchSystem


def _system(contacts) -> WrenchSystem:
    return WrenchSystem(tuple(contacts), np.zeros(6), np.zeros(3), 0.05)


def _two_soft(th1: float, th2: float, out_of_plane: float = 0.0, mu: float = 0.5, mu_t: float = 0.005):
    """Two soft contacts joined along y; normals tilted by θ1, θ2 in the y-z plane, then turned about y."""
    c, s = math.cos(out_of_plane), math.sin(out_of_plane)
    turn = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    n1 = turn @ np.array([0.0, math.cos(th1), math.sin(th1)])
    n2 = np.array([0.0, -math.cos(th2), math.sin(th2)])
    return _system([Contact([0, -0.03, 0], n1, "soft", mu, mu_t), Contact([0, 0.03, 0], n2, "soft", mu, mu_t)])


def _three_symmetric(tilt: float, twist: float, model: str = "point"):
    """Three contacts at 120° on a circle; each normal leans by `tilt` off the inward radius, turned by `twist`."""
    z = np.array([0.0, 0.0, 1.0])
    out = []
    for k in range(3):
        a = 2 * math.pi * k / 3
        r = np.array([math.cos(a), math.sin(a), 0.0])
        n = math.cos(tilt) * (-r) + math.sin(tilt) * (math.cos(twist) * z + math.sin(twist) * np.cross(z, r))
        out.append(Contact(0.05 * r, n, model, 0.7, 0.004 if model.startswith("soft") else 0.0))
    return _system(out)


def _check_certificates(system: WrenchSystem, br) -> None:
    """The bracket's two certificates prove its two ends, checked in closed form."""
    assert br.converged and br.upper - br.lower <= MIN_FRICTION_TOL
    x = br.internal_force
    assert x is not None
    G = system.torque_scaled_grasp_map
    assert np.linalg.norm(G @ x) <= 1e-12 * np.linalg.norm(G, 2) * np.linalg.norm(x)
    above = system_at_friction(system, br.upper * (1 + 1e-9) + 1e-15)
    assert min(cone_depth(c, xi) for c, xi in zip(above.contacts, above.blocks(x))) > 0
    if br.lower > 0:
        assert br.separating_wrench is not None
        assert verify_separating_wrench(system_at_friction(system, br.lower), br.separating_wrench).ok


@pytest.mark.parametrize("th1, th2", [(0.3, 0.5), (0.6, 0.1), (0.25, 0.25), (0.0, 0.4)])
def test_two_soft_contacts_in_one_plane_need_max_tan_theta(th1, th2):
    system = _two_soft(th1, th2)
    br = critical_friction_bracket(system)
    assert br.value == pytest.approx(max(math.tan(th1), math.tan(th2)), abs=2 * MIN_FRICTION_TOL)
    _check_certificates(system, br)


def test_torsion_lowers_mu_star_out_of_the_plane():
    """Normals turned out of the joining plane: torsional moments can balance, μ* ≤ max tan θ_i."""
    th1, th2, turn = 0.3, 0.5, 0.4
    system = _two_soft(th1, th2, turn)
    br = critical_friction_bracket(system)
    n1 = system.contacts[0].normal
    theta1 = math.acos(float(n1 @ np.array([0.0, 1.0, 0.0])))
    assert br.value <= max(math.tan(theta1), math.tan(th2)) + MIN_FRICTION_TOL
    _check_certificates(system, br)


@pytest.mark.parametrize("tilt, twist", [(0.4, 0.0), (0.4, 0.2), (0.7, 1.3), (0.1, math.pi / 2)])
def test_three_symmetric_point_contacts_closed_form(tilt, twist):
    """The internal force must be the inward radial squeeze (symmetry and torque balance): μ* = tan(tilt)."""
    system = _three_symmetric(tilt, twist)
    br = critical_friction_bracket(system)
    assert br.value == pytest.approx(math.tan(tilt), abs=2 * MIN_FRICTION_TOL)
    _check_certificates(system, br)


@pytest.mark.parametrize("make", [lambda: _two_soft(0.3, 0.5), lambda: _three_symmetric(0.5, 0.3),
                                  lambda: _three_symmetric(0.3, 0.0, "soft"),
                                  lambda: _three_symmetric(0.3, 0.6, "soft-linear")])
def test_agrees_with_force_closure_on_both_sides(make):
    system = make()
    mu = critical_friction_bracket(system).value
    assert mu > 0
    for factor, expected in ((0.99, False), (0.999, False), (1.001, True), (1.01, True), (2.0, True)):
        assert force_closure(system_at_friction(system, mu * factor)).force_closure is expected, factor


def test_independent_of_the_spec_mu_but_keeps_the_torsion_ratio():
    a = critical_friction_bracket(_two_soft(0.3, 0.5, 0.4, mu=0.2, mu_t=0.002)).value
    b = critical_friction_bracket(_two_soft(0.3, 0.5, 0.4, mu=0.9, mu_t=0.009)).value
    c = critical_friction_bracket(_two_soft(0.3, 0.5, 0.4, mu=0.9, mu_t=0.0009)).value
    assert a == pytest.approx(b, abs=2 * MIN_FRICTION_TOL)
    assert c > a + 1e-6  # less torsion per unit of μ: more friction needed


def test_rank_deficient_grasp_has_no_mu_star():
    """Two antipodal point contacts cannot resist a moment about the line joining them."""
    system = _system([Contact([0, -0.03, 0], [0, 1, 0]), Contact([0, 0.03, 0], [0, -1, 0])])
    br = critical_friction_bracket(system)
    assert br.value is None and "rank" in br.reason


def test_contacts_that_cannot_squeeze_have_no_mu_star():
    """Full-rank G, but every normal is +z (a stance on flat ground): nothing presses down, at any μ."""
    cs = [Contact(0.05 * np.array([math.cos(a), math.sin(a), 0.0]), [0.0, 0.0, 1.0]) for a in (0.0, 2.1, 4.2)]
    system = _system(cs)
    assert np.linalg.matrix_rank(system.grasp_map) == 6
    br = critical_friction_bracket(system)
    assert br.value is None and "presses" in br.reason


def test_registered_metric_reports_bracket_as_evidence():
    ctx = QualityContext(_three_symmetric(0.4, 0.2))
    assert METRICS["min_friction"](ctx) == pytest.approx(math.tan(0.4), abs=2 * MIN_FRICTION_TOL)
    ev = ctx.evidence()["min_friction"]
    assert ev["converged"] and ev["lower"] <= ev["upper"]
    assert HIGHER_IS_BETTER["min_friction"] is False


def test_invariant_under_a_rigid_motion():
    from scipy.spatial.transform import Rotation

    system = _three_symmetric(0.5, 0.3)
    R = Rotation.from_rotvec([0.3, -0.8, 0.5]).as_matrix()
    moved = system.moved(R, [0.1, 0.2, -0.3])
    assert critical_friction_bracket(moved).value == pytest.approx(critical_friction_bracket(system).value,
                                                                   abs=2 * MIN_FRICTION_TOL)


@pytest.mark.parametrize("th1, th2", [(0.2, 0.5), (0.4, 0.4)])
def test_planar_two_point_contacts_need_max_tan_theta(th1, th2):
    """In the plane two point contacts are force closure exactly when the joining line is in both cones."""
    n1 = np.array([math.cos(th1), math.sin(th1)])
    n2 = np.array([-math.cos(th2), math.sin(th2)])
    system = WrenchSystem((Contact([-0.03, 0.0], n1, "point", 0.9), Contact([0.03, 0.0], n2, "point", 0.9)),
                          np.zeros(3), np.zeros(2), 0.05)
    br = critical_friction_bracket(system)
    assert br.value == pytest.approx(max(math.tan(th1), math.tan(th2)), abs=2 * MIN_FRICTION_TOL)
    for factor, expected in ((0.999, False), (1.001, True)):
        assert force_closure(system_at_friction(system, br.value * factor)).force_closure is expected
