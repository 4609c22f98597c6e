"""Legged stances: analytic foot forces, certificates, joint torques, the friction pyramid."""
from __future__ import annotations

import math

import numpy as np
import pytest
import yaml

from graspcli.closure import verify_farkas_wrench
from graspcli.contact.cones import cone_depth
from graspcli.forces import solve
from graspcli.spec import load_spec
from graspcli.systems import legged as legged_system
from graspcli.systems import run

G0 = 9.81
RECT = [(0.20, 0.15), (0.20, -0.15), (-0.20, 0.15), (-0.20, -0.15)]


def stance(tmp_path, feet, *, mass=12.0, com=(0.0, 0.0, 0.3), name="stance", **extra) -> object:
    doc = {"system": "legged", "name": name, "body": {"mass": mass, "center_of_mass": list(com)}, "feet": feet}
    doc.update(extra)
    p = tmp_path / f"{name}.yaml"
    p.write_text(yaml.safe_dump(doc))
    return load_spec(p)


def flat_feet(points, **kw):
    return [{"name": f"f{i}", "position": [x, y, 0.0], "normal": [0, 0, 1], **kw} for i, (x, y) in enumerate(points)]


def check_solution(spec, report):
    """Balance, cones and bounds of a reported optimal solution."""
    f = report["forces"]
    assert f["status"] == "optimal"
    system = legged_system.stance_system(spec)
    x = np.array(f["x"])
    assert system.residual(x) <= 1e-9 * max(1.0, np.linalg.norm(system.external_wrench))
    assert f["residual"] <= 1e-9 * max(1.0, np.linalg.norm(system.external_wrench))
    total = np.sum(f["foot_forces"], axis=0)
    np.testing.assert_allclose(total, -system.external_wrench[: total.size], atol=1e-8)
    if spec.forces.cone == "exact":
        for c, xi in zip(system.contacts, system.blocks(x)):
            assert cone_depth(c, xi) >= -1e-7 * max(1.0, float(np.mean(x[system.normal_indices])))


def test_quadruped_symmetric_stance_carries_mg_over_four(tmp_path):
    spec = stance(tmp_path, flat_feet(RECT, mu=0.6), forces={"objective": "min_norm"})
    rep = run(spec, command="optimize").report
    check_solution(spec, rep)
    np.testing.assert_allclose(rep["forces"]["foot_forces"], [[0, 0, 12 * G0 / 4]] * 4, atol=1e-7)
    assert rep["forces"]["value"] == pytest.approx(4 * (12 * G0 / 4) ** 2, rel=1e-9)
    assert rep["stability_margin"] == pytest.approx(0.15)


def test_hexapod_symmetric_stance_carries_mg_over_six(tmp_path):
    pts = [(0.25 * math.cos(a), 0.25 * math.sin(a)) for a in np.arange(6) * math.pi / 3]
    spec = stance(tmp_path, flat_feet(pts, mu=0.5), mass=3.0, com=(0, 0, 0.1))
    rep = run(spec, command="optimize").report
    check_solution(spec, rep)
    np.testing.assert_allclose(np.array(rep["forces"]["foot_forces"])[:, 2], [3.0 * G0 / 6] * 6, rtol=1e-9)
    # inradius of the regular hexagon of circumradius 0.25
    assert rep["stability_margin"] == pytest.approx(0.25 * math.cos(math.pi / 6))


@pytest.mark.parametrize("objective", ["min_normal_sum", "min_max_normal", "min_norm"])
def test_every_objective_balances_on_a_slope(tmp_path, objective):
    a = math.radians(15.0)
    n = [-math.sin(a), 0.0, math.cos(a)]
    feet = [{"name": f"f{i}", "position": [x * math.cos(a), y, x * math.sin(a)], "normal": n, "mu": 0.5} for i, (x, y) in enumerate(RECT)]
    spec = stance(tmp_path, feet, mass=5.0, com=(0.0, 0.0, 0.2), forces={"objective": objective, "max_normal_force": 40})
    rep = run(spec, command="optimize").report
    check_solution(spec, rep)
    assert max(rep["forces"]["normal_forces"]) <= 40 + 1e-7
    assert all(0.0 <= u <= 1.0 for u in rep["forces"]["friction_use"])


def test_frictionless_com_outside_support_polygon_cannot_stand(tmp_path):
    spec = stance(tmp_path, flat_feet(RECT, model="frictionless"), com=(0.35, 0.0, 0.3))
    rep = run(spec, command="optimize").report
    f = rep["forces"]
    assert f["status"] == "infeasible" and f["value"] is None and "foot_forces" not in f
    assert rep["stability_margin"] == pytest.approx(-0.15)
    system = legged_system.stance_system(spec)
    chk = verify_farkas_wrench(system, f["certificate"]["wrench"])
    assert chk.ok and chk.value > 0


def test_frictionless_com_inside_support_polygon_stands(tmp_path):
    spec = stance(tmp_path, flat_feet(RECT, model="frictionless"), com=(0.1, -0.05, 0.3))
    rep = run(spec, command="optimize").report
    check_solution(spec, rep)
    assert rep["stability_margin"] == pytest.approx(0.10)
    # the moment balance puts more load on the feet nearer the COM
    fz = np.array(rep["forces"]["foot_forces"])[:, 2]
    assert fz[1] == max(fz)


def leg_feet(jac_scale=1.0, limits=None):
    feet = flat_feet(RECT, mu=0.6)
    rng = np.random.default_rng(7)
    for i, f in enumerate(feet):
        f["jacobian"] = (jac_scale * rng.uniform(-0.3, 0.3, size=(3, 3))).round(4).tolist()
        if limits is not None:
            f["torque_limits"] = [list(limits)] * 3
    return feet


def test_joint_torques_are_jacobian_transpose_times_foot_force(tmp_path):
    spec = stance(tmp_path, leg_feet())
    rep = run(spec, command="optimize").report
    check_solution(spec, rep)
    f = rep["forces"]
    for leg, foot, ff in zip(spec.legs, spec.feet, f["foot_forces"]):
        np.testing.assert_allclose(f["torques"][foot.name], leg.jacobian.T @ np.array(ff), atol=1e-9)
        assert f["joints"][foot.name] == [f"{foot.name}.q{j}" for j in range(3)]
        assert f["torque_margins"][foot.name] == [None, None, None]


def test_torque_limits_are_kept_and_reshape_the_distribution(tmp_path):
    free = run(stance(tmp_path, leg_feet(), name="free"), command="optimize").report
    peak = max(abs(t) for ts in free["forces"]["torques"].values() for t in ts)
    lim = 0.8 * peak
    spec = stance(tmp_path, leg_feet(limits=(-lim, lim)), name="limited")
    rep = run(spec, command="optimize").report
    check_solution(spec, rep)
    taus = np.concatenate(list(rep["forces"]["torques"].values()))
    assert np.all(np.abs(taus) <= lim * (1 + 1e-7))
    assert min(m for ms in rep["forces"]["torque_margins"].values() for m in ms) == pytest.approx(0.0, abs=1e-6)
    assert rep["forces"]["value"] > free["forces"]["value"]


def test_torque_limits_too_tight_give_a_certificate_with_limit_multipliers(tmp_path):
    spec = stance(tmp_path, leg_feet(limits=(-0.5, 0.5)))
    rep = run(spec, command="optimize").report
    f = rep["forces"]
    assert f["status"] == "infeasible"
    system = legged_system.stance_system(spec)
    program = legged_system.stance_program(spec, system)
    chk = verify_farkas_wrench(system, f["certificate"]["wrench"], program.fn_min, program.fn_max,
                               program.ineq_A, program.ineq_b, f["limit_multipliers"])
    assert chk.ok
    # without the joint limits the same certificate proves nothing
    assert not verify_farkas_wrench(system, f["certificate"]["wrench"]).ok


def diagonal_push(tmp_path, cone, ratio):
    """Four point feet on flat ground and a horizontal push along x + y needing ‖ft‖ = ratio·μ·fn per foot."""
    mu, m = 0.5, 10.0
    push = ratio * mu * m * G0 / math.sqrt(2.0)
    feet = flat_feet(RECT, mu=mu)
    return stance(tmp_path, feet, mass=m, com=(0.0, 0.0, 0.0), name=f"push-{cone}",
                  task={"wrench": [push, push, 0, 0, 0, 0]}, forces={"objective": "min_norm", "cone": cone})


def test_pyramid_reaches_root_two_mu_where_the_exact_cone_cannot(tmp_path):
    exact = run(diagonal_push(tmp_path, "exact", 1.3), command="optimize").report["forces"]
    assert exact["status"] == "infeasible"
    spec = diagonal_push(tmp_path, "pyramid", 1.3)
    rep = run(spec, command="optimize").report
    f = rep["forces"]
    assert f["status"] == "optimal" and f["cone"] == "pyramid"
    np.testing.assert_allclose(f["tangential_ratio"], [1.3] * 4, rtol=1e-6)
    fn = np.array(f["normal_forces"])
    np.testing.assert_allclose(f["cone_violation"], (1.3 - 1.0) * 0.5 * fn, rtol=1e-6)
    assert f["max_cone_violation"] == pytest.approx(max(f["cone_violation"]))
    assert all(d < 0 for d in f["cone_depth"])  # measured on the exact cone
    # every facet |ft_j| <= mu fn holds
    for xi in np.array(f["x"]).reshape(4, 3):
        assert np.all(np.abs(xi[:2]) <= 0.5 * xi[2] * (1 + 1e-7))


def test_pyramid_is_infeasible_beyond_root_two_mu(tmp_path):
    f = run(diagonal_push(tmp_path, "pyramid", 1.5), command="optimize").report["forces"]
    assert f["status"] == "infeasible" and "wrench" in f["certificate"]


def test_pyramid_agrees_with_the_exact_cone_inside_it(tmp_path):
    exact = run(diagonal_push(tmp_path, "exact", 0.6), command="optimize").report["forces"]
    pyr = run(diagonal_push(tmp_path, "pyramid", 0.6), command="optimize").report["forces"]
    np.testing.assert_allclose(pyr["foot_forces"], exact["foot_forces"], atol=1e-6)
    assert pyr["max_cone_violation"] == pytest.approx(0.0, abs=1e-9)


def test_planar_biped_margin_and_forces(tmp_path):
    feet = [{"name": "L", "position": [-0.1, 0.0], "normal": [0, 1]}, {"name": "R", "position": [0.2, 0.0], "normal": [0, 1]}]
    spec = stance(tmp_path, feet, mass=2.0, com=(0.0, 0.5), planar=True, task={"gravity": [0, -G0]})
    rep = run(spec, command="optimize").report
    check_solution(spec, rep)
    assert rep["stability_margin"] == pytest.approx(0.1)
    fy = np.array(rep["forces"]["foot_forces"])[:, 1]
    np.testing.assert_allclose(fy, [2 * G0 * 2 / 3, 2 * G0 / 3], rtol=1e-7)  # lever rule


def test_analyze_adds_a_certified_closure_verdict(tmp_path):
    spec = stance(tmp_path, flat_feet(RECT, mu=0.6))
    rep = run(spec, command="analyze").report
    cl = rep["closure"]
    assert cl["force_closure"] is False and cl["certificate"]["verified"]
    # ground contacts cannot pull: the certificate is the upward direction
    np.testing.assert_allclose(cl["certificate"]["separating_wrench"][:3], [0, 0, 1], atol=1e-6)


def test_forces_solved_through_the_shared_core(tmp_path):
    spec = stance(tmp_path, flat_feet(RECT, mu=0.6), com=(0.05, 0.02, 0.3))
    system = legged_system.stance_system(spec)
    direct = solve(legged_system.stance_program(spec, system))
    rep = run(spec, command="optimize").report
    np.testing.assert_allclose(rep["forces"]["x"], direct.x, atol=1e-9)


def test_torque_convention_matches_leg_statics_with_finite_difference_jacobians(tmp_path):
    """J = −∂p_foot/∂q (by central differences) gives τ equal to the moment balance of each link."""
    l1 = l2 = 0.21

    def Ry(a):
        return np.array([[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]])

    def kinematics(hip, q):
        knee = hip + Ry(q[0]) @ [0, 0, -l1]
        return knee, knee + Ry(q[0] + q[1]) @ [0, 0, -l2]

    feet, legs = [], []
    for i, (x, y) in enumerate(RECT):
        hip = np.array([x, y, 0.3])
        q = np.array([0.6, -1.1]) if x > 0 else np.array([-0.5, 1.0])
        knee, foot = kinematics(hip, q)
        e = 1e-6
        J = np.column_stack([(kinematics(hip, q + e * d)[1] - kinematics(hip, q - e * d)[1]) / (2 * e) for d in np.eye(2)])
        feet.append({"name": f"f{i}", "position": foot.tolist(), "normal": [0, 0, 1], "mu": 0.8, "jacobian": (-J).tolist()})
        legs.append((hip, knee, foot))
    spec = stance(tmp_path, feet, com=(0.02, 0.01, 0.3))
    rep = run(spec, command="optimize").report
    check_solution(spec, rep)
    for (hip, knee, foot), name, f in zip(legs, ["f0", "f1", "f2", "f3"], rep["forces"]["foot_forces"]):
        # the joint holds the chain beyond it against the ground force on the foot
        hip_torque = -np.cross(foot - hip, f)[1]
        knee_torque = -np.cross(foot - knee, f)[1]
        np.testing.assert_allclose(rep["forces"]["torques"][name], [hip_torque, knee_torque], rtol=1e-6, atol=1e-8)
