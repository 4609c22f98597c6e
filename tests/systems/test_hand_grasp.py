"""Forces within a hand's limits: joint torques τ = Jᵀf and fingertip max_force in
every objective, infeasibility certificates that account for both."""
from __future__ import annotations

import numpy as np
import pytest
import yaml

from graspcli import systems
from graspcli.closure.certificates import farkas_margin
from graspcli.forces import build_force_program, solve
from graspcli.spec import load_spec
from graspcli.systems.contacts import wrench_system
from graspcli.systems.hand_grasp import place_hand

from hand_helpers import HANDS, SPECS


def variant(tmp_path, spec_name: str, hand_edit=None, spec_edit=None):
    """A copy of a shipped spec and its hand with edits applied; returns the loaded spec."""
    spec = yaml.safe_load((SPECS / spec_name).read_text())
    hand_file = HANDS / spec["hand"].split("/")[-1]
    hand = yaml.safe_load(hand_file.read_text())
    if hand_edit:
        hand_edit(hand)
    if spec_edit:
        spec_edit(spec)
    (tmp_path / "h.yaml").write_text(yaml.safe_dump(hand))
    spec["hand"] = "h.yaml"
    p = tmp_path / spec_name
    p.write_text(yaml.safe_dump(spec))
    return load_spec(p)


def program_of(spec, objective=None):
    system = wrench_system(spec, spec.contacts)
    hg = place_hand(spec.hand_grasp, system)
    return hg, build_force_program(system, objective or spec.forces.objective, **hg.force_limits())


def set_torque(finger: str, joint: int, value: float):
    def edit(h):
        next(f for f in h["fingers"] if f["name"] == finger)["joints"][joint]["max_torque"] = value
    return edit


@pytest.mark.parametrize("objective", ["min_normal_sum", "min_max_normal", "min_norm"])
def test_binding_torque_limit_holds_in_every_objective(tmp_path, objective):
    # F1's proximal joint may exert 0.05 N·m, where the unlimited optimum needs 0.089 N·m
    spec = variant(tmp_path, "three-finger-cylinder.yaml", set_torque("F1", 1, 0.05))
    hg, prog = program_of(spec, objective)
    free = solve(build_force_program(hg.system, objective))
    sol = solve(prog)
    assert sol.status == "optimal" and sol.residual < 1e-9
    tau = {n: t for pl in hg.placements for n, t in zip(pl.finger.joint_names, hg.setpoints(sol.x)[pl.contact].joint_torques)}
    assert abs(tau["F1_proximal"]) <= 0.05
    assert abs(tau["F1_proximal"]) == pytest.approx(0.05, rel=1e-6)  # the limit binds ...
    assert sol.value > 1.5 * free.value  # ... and costs something
    assert np.all(prog.ineq_A @ sol.x <= prog.ineq_b + 1e-12)


def test_torque_limits_that_cannot_hold_the_load_give_a_verified_certificate(tmp_path):
    # both jaws together may squeeze with 2 N, but holding 0.3 kg at mu 0.8 needs 2 × 1.84 N
    def weak(h):
        for f in h["fingers"]:
            f["joints"][0]["max_torque"] = 1.0
    spec = variant(tmp_path, "parallel-jaw-box.yaml", weak)
    hg, prog = program_of(spec)
    sol = solve(prog)
    assert sol.status == "infeasible"
    nu = np.array(sol.extra["limit_multipliers"])
    split = np.array(sol.extra["force_split"]) if "force_split" in sol.extra else None
    m = farkas_margin(hg.system, sol.certificate, prog.fn_min, prog.fn_max, prog.ineq_A, prog.ineq_b, nu,
                      prog.force_max, split)
    assert m > 1e-6 and m == pytest.approx(sol.certificate_margin)
    result = systems.run(spec, command="optimize")
    report = result.report
    g = report["grasps"][0]
    assert g["forces"]["status"] == "infeasible" and g["hand"]["status"] == "infeasible"
    prof = result.profile["grasps"][0]
    assert prof["feasible"] is False and "fingers" not in prof and "joint_torques" not in prof


def test_max_force_bounds_the_force_norm_not_only_the_normal_force(tmp_path):
    # fn = 1.84 N fits under 2 N, but with the 1.47 N of friction each pad carries ‖f‖ = 2.35 N
    def small(h):
        for f in h["fingers"]:
            f["max_force"] = 2.0
    spec = variant(tmp_path, "parallel-jaw-box.yaml", small)
    hg, prog = program_of(spec)
    sol = solve(prog)
    assert sol.status == "infeasible"
    split = np.array(sol.extra["force_split"])
    args = (hg.system, sol.certificate, prog.fn_min, prog.fn_max, prog.ineq_A, prog.ineq_b,
            np.array(sol.extra["limit_multipliers"]), prog.force_max)
    assert farkas_margin(*args, split) > 1e-6
    # the normal-force cap alone (no split) cannot prove it: the split is the evidence
    assert farkas_margin(*args, None) <= 1e-9
    _check_certificate_bounds_every_admissible_force(hg.system, prog, sol, split)

    roomy = variant(tmp_path, "parallel-jaw-box.yaml", lambda h: [f.update(max_force=2.4) for f in h["fingers"]])
    hg2, prog2 = program_of(roomy)
    sol2 = solve(prog2)
    assert sol2.status == "optimal"
    norms = np.linalg.norm(hg2.system.contact_forces(sol2.x), axis=1)
    assert np.all(norms <= 2.4) and norms.min() > 2.35  # the 2.355 N the load needs fit


def _check_certificate_bounds_every_admissible_force(system, prog, sol, split, samples=3000):
    """y·(G x + w_ext) ≥ margin > 0 on random admissible x: no such x balances the load."""
    rng = np.random.default_rng(0)
    y, nu = sol.certificate, np.array(sol.extra["limit_multipliers"])
    worst = np.inf
    for _ in range(samples):
        xs = []
        for c, F in zip(system.contacts, prog.force_max):
            while True:  # soft contacts: uniform in the elliptic cone, rejected outside the ball
                fn = rng.uniform(0, F)
                d = rng.normal(size=3)
                d *= rng.uniform() ** (1 / 3) / np.linalg.norm(d)
                x = np.array([c.mu * fn * d[0], c.mu * fn * d[1], fn, c.mu_torsion * fn * d[2]])
                if np.linalg.norm(x[:3]) <= F:
                    break
            xs.append(x)
        x = np.concatenate(xs)
        if np.all(prog.ineq_A @ x <= prog.ineq_b):
            worst = min(worst, float(y @ (system.grasp_map @ x + system.external_wrench)))
    assert worst >= sol.certificate_margin - 1e-9 > 0


def test_unlimited_hand_matches_the_object_level_optimum(tmp_path):
    """Generous limits change nothing: same value as the force program without a hand."""
    spec = load_spec(SPECS / "three-finger-cylinder.yaml")
    hg, prog = program_of(spec)
    free = solve(build_force_program(hg.system, spec.forces.objective))
    assert solve(prog).value == pytest.approx(free.value, rel=1e-7)


def test_force_program_rejects_inconsistent_force_bounds():
    spec = load_spec(SPECS / "parallel-jaw-box.yaml")
    system = wrench_system(spec, spec.contacts)
    with pytest.raises(ValueError, match="force_max"):
        build_force_program(system, force_max=0.0)
    with pytest.raises(ValueError, match="fn_min exceeds force_max"):
        build_force_program(system, fn_min=3.0, force_max=2.0)
