"""Rolling trajectories: closed forms, the integrator's order, MLS's rolling corollary, and where they stop."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.geometry.surface import CylinderChart, EllipsoidChart, PlaneChart, SphereChart, TorusChart, right_handed
from graspcli.kinematics.integrate import MAX_STEPS, METHODS, Profile, integrate, step_counts
from graspcli.kinematics.montana import SurfacePair
from graspcli.kinematics.rolling import rolling_trajectory

RHO, U0, OMEGA, T_END = 0.02, 0.5, 2.0, 3.0
PAIR = SurfacePair(right_handed(SphereChart(RHO)), PlaneChart())


def latitude_roll(t, psi0=0.3):
    """Closed form of eq. (5.39) with ω = (ωx, 0) constant from η₀ = (u₀, 0, 0, 0, ψ₀).

    u_f stays at u₀, v_f = sec(u₀) ωx t, ψ = ψ₀ − tan(u₀) ωx t, and the plane's contact
    runs round a circle of radius ρ cot u₀ (the sphere rolls like its tangent cone).
    """
    psi = psi0 - np.tan(U0) * OMEGA * t
    R = RHO / np.tan(U0)
    return np.column_stack((np.full_like(t, U0), OMEGA * t / np.cos(U0), -R * (np.cos(psi) - np.cos(psi0)),
                            R * (np.sin(psi) - np.sin(psi0)), psi))


def _latitude(step, method="rk4", estimate=False):
    prof = Profile([0.0, T_END], [[0, 0, 0, OMEGA, 0, 0]] * 2, "hold")
    return rolling_trajectory(PAIR, [U0, 0.0, 0.0, 0.0, 0.3], prof, step, method, estimate_error=estimate)


def test_sphere_on_plane_follows_its_closed_form():
    tr = _latitude(0.01, estimate=True)
    np.testing.assert_allclose(tr.eta, latitude_roll(tr.times), atol=1e-9)
    assert tr.stopped is None and tr.steps == 300
    # no slip: equal distances on both surfaces, ρ ωx t on the sphere's latitude circle... measured
    # along the path: ‖M_f α̇_f‖ = ρ ωx
    np.testing.assert_allclose(tr.arc_length[:, 0], RHO * OMEGA * tr.times, rtol=1e-12)
    np.testing.assert_allclose(tr.arc_length[:, 1], tr.arc_length[:, 0], rtol=1e-12)
    assert np.max(tr.pose_error) < 1e-7


@pytest.mark.parametrize("method", sorted(METHODS))
def test_two_step_sizes_agree_to_the_integrators_order(method):
    p = METHODS[method].order
    h = 0.05 if p > 1 else 0.01
    e = [np.max(np.abs(tr.eta - latitude_roll(tr.times))) for tr in (_latitude(h, method), _latitude(h / 2, method))]
    assert 2.0**p * 0.8 < e[0] / e[1] < 2.0**p * 1.25, (method, e)


def test_step_doubling_estimates_the_actual_error():
    tr = _latitude(0.1, "rk4", estimate=True)
    actual = np.max(np.abs(tr.eta - latitude_roll(tr.times)))
    estimate = np.max(np.abs(tr.error_estimate))
    assert 0.5 < estimate / actual < 2.0


def test_sphere_on_sphere_along_the_equator_has_a_linear_closed_form():
    rf, ro, w = 0.01, 0.05, 3.0
    k = rf * ro / (rf + ro)
    pair = SurfacePair(right_handed(SphereChart(rf)), right_handed(SphereChart(ro)))
    prof = Profile([0.0, 1.0], [[0, 0, 0, w, 0, 0]] * 2)
    tr = rolling_trajectory(pair, np.zeros(5), prof, 0.05)
    t = tr.times
    np.testing.assert_allclose(tr.eta, np.column_stack((0 * t, k * w * t / rf, 0 * t, -k * w * t / ro, 0 * t)), atol=1e-12)


def test_rolling_only_keeps_the_corollary():
    """No sliding: the contact travels equal distances on both surfaces; no spin either:
    ψ̇ = T_f M_f α̇_f + T_o M_o α̇_o."""
    pair = SurfacePair(EllipsoidChart(0.01, 0.015, 0.02), TorusChart(0.06, 0.02))
    prof = Profile([0.0, 0.5, 1.0], [[0, 0, 0, 2.0, -1.0, 0], [0, 0, 0, 1.0, 1.5, 0], [0, 0, 0, -1.0, 2.0, 0]])
    tr = rolling_trajectory(pair, [0.1, 0.3, 0.4, 0.0, 0.3], prof, 0.01)
    np.testing.assert_allclose(tr.arc_length[:, 0], tr.arc_length[:, 1], rtol=1e-12)
    for eta, rate in zip(tr.eta[::10], tr.rates[::10]):
        gf, go = pair.geometry(eta)
        want = gf.torsion[0] @ gf.metric[0] @ rate[0:2] + go.torsion[0] @ go.metric[0] @ rate[2:4]
        np.testing.assert_allclose(rate[4], want, atol=1e-12)
    slide = Profile([0.0, 1.0], [[0.01, 0.0, 0, 2.0, -1.0, 0]] * 2)
    tr2 = rolling_trajectory(pair, [0.1, 0.3, 0.4, 0.0, 0.3], slide, 0.01)
    assert abs(tr2.arc_length[-1, 0] - tr2.arc_length[-1, 1]) > 1e-3  # sliding breaks it


def test_trajectory_stops_at_a_chart_singularity_and_keeps_what_it_reached():
    # rolling about the chart's y axis drives u_f towards the sphere chart's pole at π/2
    prof = Profile([0.0, 2.0], [[0, 0, 0, 0, -1.0, 0]] * 2)
    tr = rolling_trajectory(PAIR, [1.0, 0.0, 0.0, 0.0, 0.0], prof, 0.01, estimate_error=False)
    assert tr.stopped is not None and "t = " in tr.stopped
    assert 0.5 < tr.times[-1] < 0.58 and np.all(np.isfinite(tr.eta))


def test_trajectory_stops_where_the_object_chart_ends():
    pair = SurfacePair(right_handed(SphereChart(0.01)), CylinderChart(0.05, 0.04))
    prof = Profile([0.0, 3.0], [[0, 0, 0, 1.0, 0, 0]] * 2)  # the finger rolls round its equator, along the axis
    tr = rolling_trajectory(pair, [0.0, 0.0, 0.0, 0.0, 0.0], prof, 0.01, estimate_error=False)
    assert tr.stopped is not None and "leaves the object's chart" in tr.stopped
    assert abs(tr.eta[-1, 3]) <= 0.02


def test_profiles_hold_or_interpolate_and_steps_land_on_knots():
    prof = Profile([0.0, 1.0, 1.5], [[0.0], [2.0], [4.0]], "linear")
    assert prof.at(0.5)[0] == pytest.approx(1.0) and prof.at(1.25)[0] == pytest.approx(3.0) and prof.at(9)[0] == 4.0
    hold = Profile([0.0, 1.0, 1.5], [[0.0], [2.0], [4.0]], "hold")
    assert hold.at(0.99)[0] == 0.0 and hold.at(1.0)[0] == 2.0 and hold.on_segment(0, 1.0)[0] == 0.0
    assert step_counts(prof, 0.3) == [4, 2] and step_counts(prof, 0.25) == [4, 2]
    # ∫ u dt of a held profile is exact on the grid for every method: no stage sees the next segment
    for method in METHODS:
        run = integrate(lambda t, y, u: u, [0.0], hold, 0.3, method)
        assert run.states[-1, 0] == pytest.approx(2.0 * 0.5) and run.times[-1] == 1.5
    with pytest.raises(ValueError, match="steps"):
        step_counts(Profile([0.0, 10.0], [[0.0], [0.0]]), 10.0 / (MAX_STEPS + 1))
    with pytest.raises(ValueError, match="increasing"):
        Profile([0.0, 0.0], [[0.0], [1.0]])
