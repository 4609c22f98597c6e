"""Montana's contact equations (MLS Theorem 3): closed forms and the rigid motion they must imply."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.geometry.surface import CylinderChart, EllipsoidChart, PlaneChart, SphereChart, TorusChart, right_handed
from graspcli.kinematics.integrate import Profile, integrate
from graspcli.kinematics.montana import (
    SurfacePair,
    body_twist,
    contact_coordinates,
    contact_pose,
    contact_rates,
    local_contact,
    relative_curvature,
    relative_velocity,
    rigid_rate,
    rotation_angle,
)

RNG = np.random.default_rng(5339)


def mls_539(eta, wx, wy, rho):
    """MLS eq. (5.39): a sphere of radius ρ rolling on a plane, η̇ = g1 ωx + g2 ωy."""
    u, psi = eta[0], eta[4]
    g1 = np.array([0.0, 1 / np.cos(u), -rho * np.sin(psi), -rho * np.cos(psi), -np.tan(u)])
    g2 = np.array([-1.0, 0.0, -rho * np.cos(psi), rho * np.sin(psi), 0.0])
    return g1 * wx + g2 * wy


def random_eta(n=8):
    return np.column_stack((RNG.uniform(-1.2, 1.2, n), RNG.uniform(-3, 3, n), RNG.uniform(-1.2, 1.2, n),
                            RNG.uniform(-3, 3, n), RNG.uniform(-np.pi, np.pi, n)))


def test_sphere_rolling_on_a_plane_is_mls_539():
    rho = 0.02
    pair = SurfacePair(right_handed(SphereChart(rho)), PlaneChart())
    for eta in random_eta():
        eta[2:4] *= 0.05  # plane coordinates in metres
        wx, wy = RNG.normal(size=2)
        np.testing.assert_allclose(contact_rates(pair, eta, [0, 0, 0, wx, wy, 0]), mls_539(eta, wx, wy, rho), atol=1e-14)


def test_sliding_on_a_plane_moves_only_the_object_contact_and_spin_only_psi():
    rho = 0.03
    pair = SurfacePair(right_handed(SphereChart(rho)), PlaneChart())
    eta = np.array([0.4, 0.2, 0.01, -0.02, 0.7])
    base = contact_rates(pair, eta, [0, 0, 0, 0.3, -0.2, 0])
    v = np.array([0.05, -0.01])
    slid = contact_rates(pair, eta, [*v, 0, 0.3, -0.2, 0])
    c, s = np.cos(eta[4]), np.sin(eta[4])
    R_psi = np.array([[c, -s], [-s, -c]])  # MLS's R_ψ: α̇_o gains R_ψ v (K_o = 0, M_o = I)
    np.testing.assert_allclose(slid[:2], base[:2], atol=1e-15)
    np.testing.assert_allclose(slid[2:4] - base[2:4], R_psi @ v, atol=1e-15)
    spun = contact_rates(pair, eta, [0, 0, 0, 0.3, -0.2, 1.5])
    np.testing.assert_allclose(spun - base, [0, 0, 0, 0, 1.5], atol=1e-15)


def test_sphere_on_sphere_closed_form():
    """Exercise 16 of MLS ch. 5: relative curvature (1/ρ_f + 1/ρ_o) I, rolling scaled by k = ρ_fρ_o/(ρ_f + ρ_o)."""
    rf, ro = 0.01, 0.05
    k = rf * ro / (rf + ro)
    pair = SurfacePair(right_handed(SphereChart(rf)), right_handed(SphereChart(ro)))
    for eta in random_eta():
        wx, wy, wz = RNG.normal(size=3)
        uf, uo, psi = eta[0], eta[2], eta[4]
        c, s = np.cos(psi), np.sin(psi)
        duf, dvf = -k * wy / rf, k * wx / (rf * np.cos(uf))
        duo, dvo = k * (-c * wy - s * wx) / ro, k * (s * wy - c * wx) / (ro * np.cos(uo))
        dpsi = wz - np.sin(uf) * dvf - np.sin(uo) * dvo
        np.testing.assert_allclose(contact_rates(pair, eta, [0, 0, 0, wx, wy, wz]), [duf, dvf, duo, dvo, dpsi], atol=1e-12)
        np.testing.assert_allclose(relative_curvature(pair, eta), np.eye(2) / k, atol=1e-10)


def test_contact_pose_and_coordinates_invert_each_other():
    for fc, oc in ((EllipsoidChart(0.3, 0.4, 0.5), TorusChart(1.0, 0.3)), (right_handed(SphereChart(0.2)), PlaneChart()),
                   (TorusChart(0.5, 0.2), right_handed(EllipsoidChart(1.0, 1.2, 0.8)))):
        pair = SurfacePair(fc, oc)
        for eta in random_eta(4):
            g = contact_pose(pair, eta)
            assert np.allclose(g[:3, :3].T @ g[:3, :3], np.eye(3), atol=1e-12) and np.linalg.det(g[:3, :3]) > 0
            loc = local_contact(pair, eta)
            st = contact_coordinates(pair, g, loc.object.point[0])
            assert st.gap < 1e-12 and st.misalignment < 1e-7
            np.testing.assert_allclose(fc.project(st.eta[0:2]), fc.project(eta[0:2]), atol=1e-9)
            np.testing.assert_allclose(np.cos(st.eta[4] - eta[4]), 1.0, atol=1e-12)


def test_relative_velocity_and_body_twist_are_inverse():
    pair = SurfacePair(EllipsoidChart(0.3, 0.4, 0.5), TorusChart(1.0, 0.3))
    eta = np.array([0.2, 0.1, 0.3, -0.4, 1.0])
    rel = RNG.normal(size=6)
    np.testing.assert_allclose(relative_velocity(pair, eta, body_twist(pair, eta, rel)), rel, atol=1e-14)


def test_singular_relative_curvature_is_an_error():
    # a cylinder lying on a plane: K_f + K_o = diag(1/r, 0) — the contact point along the axis is not determined
    pair = SurfacePair(CylinderChart(0.1), PlaneChart())
    with pytest.raises(ValueError, match="singular"):
        contact_rates(pair, [0.0, 0.0, 0.0, 0.0, 0.0], [0, 0, 0, 1.0, 0, 0])


def _rigid_run(pair, eta0, profile, step, rates=None):
    """Integrate η (Montana, or ``rates``) together with g_of from the body twist; return (η, g) per step."""
    g0 = contact_pose(pair, eta0)

    def rate(t, y, rel):
        eta = y[:5]
        g = np.eye(4)
        g[:3, :3], g[:3, 3] = y[5:14].reshape(3, 3), y[14:]
        de = contact_rates(pair, eta, rel) if rates is None else rates(eta, rel)
        dg = rigid_rate(g, body_twist(pair, eta, rel))
        return np.concatenate((de, dg[:3, :3].ravel(), dg[:3, 3]))

    run = integrate(rate, np.concatenate((eta0, g0[:3, :3].ravel(), g0[:3, 3])), profile, step)
    out = []
    for y in run.states:
        g = np.eye(4)
        g[:3, :3], g[:3, 3] = y[5:14].reshape(3, 3), y[14:]
        out.append((y[:5], g))
    return out


def _pose_error(pair, states):
    worst = 0.0
    for eta, g in states:
        ge = contact_pose(pair, eta)
        worst = max(worst, np.linalg.norm(ge[:3, 3] - g[:3, 3]), rotation_angle(ge[:3, :3].T @ g[:3, :3]))
    return worst


FINGERS = {"sphere (MLS chart, left-handed)": SphereChart(0.3), "sphere (right-handed)": right_handed(SphereChart(0.3)),
           "ellipsoid": EllipsoidChart(0.3, 0.4, 0.5), "torus": TorusChart(1.0, 0.3), "cylinder": CylinderChart(0.25)}
OBJECTS = {"plane": PlaneChart(), "plane (left-handed)": PlaneChart(e1=(0, 1, 0), e2=(1, 0, 0)),
           "ellipsoid (right-handed)": right_handed(EllipsoidChart(0.3, 0.4, 0.5)), "torus": TorusChart(1.0, 0.3)}
PROFILE = Profile([0.0, 0.5, 1.0], [[0.05, -0.02, 0, 0.8, -0.5, 0.3], [0.0, 0.03, 0, -0.4, 0.9, -0.2],
                                    [0.02, 0.0, 0, 0.3, 0.2, 0.5]])


# a cylinder on a plane has a singular relative curvature (see above): every other pair
PAIRS = [(f, o) for f in sorted(FINGERS) for o in sorted(OBJECTS) if not (f == "cylinder" and o.startswith("plane"))]


@pytest.mark.parametrize(("finger", "obj"), PAIRS)
def test_contact_equations_agree_with_the_rigid_motion_to_the_integrators_order(finger, obj):
    """Rolling, sliding and spinning: the pose integrated from the twist is the pose η implies,
    up to RK4's O(h⁴) (halving h divides the gap by ≈ 16). Either hand of Gauss frame."""
    pair = SurfacePair(FINGERS[finger], OBJECTS[obj])
    eta0 = np.array([0.2, 0.3, 0.1, 0.2, 0.4])
    e1 = _pose_error(pair, _rigid_run(pair, eta0, PROFILE, 0.1))
    e2 = _pose_error(pair, _rigid_run(pair, eta0, PROFILE, 0.05))
    assert e1 < 1e-5
    assert 10.0 < e1 / e2 < 24.0


def test_the_books_form_on_mls_left_handed_sphere_chart_is_not_a_rigid_motion():
    """5.39 holds for a right-handed Gauss frame; applied to MLS's own chart (left-handed) the
    contact coordinates drift away from any rigid placement of the sphere."""
    rho = 0.3
    prof = Profile([0.0, 1.0], [[0, 0, 0, 0.8, -0.5, 0.0]] * 2)
    eta0 = np.array([0.2, 0.3, 0.1, 0.2, 0.4])
    book = lambda eta, rel: mls_539(eta, rel[3], rel[4], rho)  # noqa: E731
    right = SurfacePair(right_handed(SphereChart(rho)), PlaneChart())
    left = SurfacePair(SphereChart(rho), PlaneChart())
    assert _pose_error(right, _rigid_run(right, eta0, prof, 0.05, book)) < 1e-6
    assert _pose_error(left, _rigid_run(left, eta0, prof, 0.05, book)) > 0.1
    assert _pose_error(left, _rigid_run(left, eta0, prof, 0.05)) < 1e-6  # the signed equations are
