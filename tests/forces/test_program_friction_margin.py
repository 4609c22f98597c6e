"""forces.friction_margin: solve on cones of s·mu, report friction use against mu; margin_load_scale."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from graspcli.contact.models import Contact
from graspcli.contact.patch import patch_frame
from graspcli.errors import SpecError
from graspcli.forces import build_force_program, forces_block, solve
from graspcli.forces.patches import surface_forces
from graspcli.quality.friction_margin import margin_load_scale
from graspcli.spec import load_spec
from graspcli.systems.dispatch import run
from graspcli.wrench.system import WrenchSystem

SPECS = Path(__file__).resolve().parents[2] / "specs"
USE_TOL = 1e-7  # friction use of a solution on the boundary of the s·mu cone, to the solvers' accuracy


def _grasp(contacts=None, wrench=(0.5, 0.0, -4.905, 0.0, 0.0, 0.01)):
    contacts = contacts or (Contact([0.01, -0.03, 0], [0, 1, 0], "soft", 0.5, 0.005),
                            Contact([-0.01, 0.03, 0], [0, -1, 0], "soft", 0.5, 0.005))
    return WrenchSystem(tuple(contacts), np.array(wrench), np.zeros(3), 0.05)


@pytest.mark.parametrize("objective", ["min_normal_sum", "min_norm", "min_max_normal"])
@pytest.mark.parametrize("s", [0.5, 0.7, 0.8, 1.0])
def test_optimum_equals_solving_with_scaled_mu_and_use_stays_below_s(objective, s):
    system = _grasp()
    with_margin = solve(build_force_program(system, objective, friction_margin=s))
    scaled = WrenchSystem(tuple(Contact(c.position, c.normal, c.model, s * c.mu, s * c.mu_torsion)
                                for c in system.contacts), system.external_wrench, system.reference_point, 0.05)
    direct = solve(build_force_program(scaled, objective))
    assert with_margin.status == direct.status
    if s < 1 / 3 / 0.5 + 0.01:  # below tan θ = 1/3 (the contacts' offset) the grasp cannot hold this load
        assert direct.status == "infeasible"
        return
    assert direct.status == "optimal"
    assert with_margin.value == pytest.approx(direct.value, rel=1e-8)
    assert np.allclose(with_margin.x, direct.x, atol=1e-6)
    block = forces_block(system, with_margin)  # measured against the full mu
    assert max(block["friction_use"]) <= s + USE_TOL
    if objective == "min_normal_sum":
        assert max(block["friction_use"]) == pytest.approx(s, abs=1e-6)  # the minimum-force solution sits at s


def test_margin_can_make_a_load_infeasible():
    system = _grasp(wrench=(0.0, 0.0, -4.905, 0.0, 0.0, 0.0))
    program = build_force_program(system, "min_normal_sum", fn_max=10.0, friction_margin=0.8)
    assert solve(build_force_program(system, "min_normal_sum", fn_max=10.0)).status == "optimal"
    sol = solve(program)
    assert sol.status == "infeasible" and sol.certificate is not None


@pytest.mark.parametrize("s", [0.0, -0.1, 1.5, float("nan")])
def test_factor_outside_0_1_is_refused(s):
    with pytest.raises(ValueError, match="friction_margin"):
        build_force_program(_grasp(), "min_normal_sum", friction_margin=s)


def test_patch_corners_keep_the_margin():
    pad = dict(model="patch", size=(0.02, 0.01))
    pads = (Contact([0, -0.025, 0], [0, 1, 0], mu=0.6, frame=patch_frame([0, 1, 0], [0, 0, 1]), **pad),
            Contact([0, 0.025, 0], [0, -1, 0], mu=0.6, frame=patch_frame([0, -1, 0], [0, 0, 1]), **pad))
    system = _grasp(pads, wrench=(0.3, 0.0, -3.9, 0.0, -0.04, 0.01))
    sol = solve(build_force_program(system, "min_normal_sum", friction_margin=0.6))
    extra = surface_forces(system, sol, 0.6)
    assert extra["friction_margin"] == 0.6
    for p in extra["patches"]:
        assert max(p["corner_friction_use"]) <= 0.6 + USE_TOL and p["friction_use"] <= 0.6 + USE_TOL
    assert max(forces_block(system, sol)["friction_use"]) == pytest.approx(0.6, abs=1e-6)


def _with(raw: dict, tmp_path: Path, name: str, **forces) -> Path:
    raw = dict(raw, name=name, forces=dict(raw["forces"], **forces))
    out = tmp_path / f"{name}.yaml"
    out.write_text(yaml.safe_dump(raw))
    return out


def test_stance_margin_equals_the_stance_on_scaled_mu(tmp_path):
    path = SPECS / "quadruped-friction-margin.yaml"
    raw = yaml.safe_load(path.read_text())
    s = raw["forces"]["friction_margin"]
    margin = run(load_spec(path), command="optimize").report["forces"]
    scaled_raw = dict(raw, defaults=dict(raw["defaults"], mu=s * raw["defaults"]["mu"]))
    scaled_raw["forces"] = {k: v for k, v in raw["forces"].items() if k != "friction_margin"}
    direct = run(load_spec(_with(scaled_raw, tmp_path, "scaled")), command="optimize").report["forces"]
    full = run(load_spec(_with(scaled_raw | {"defaults": raw["defaults"]}, tmp_path, "full")), command="optimize").report["forces"]
    assert margin["friction_margin"] == s and "friction_margin" not in direct
    assert margin["value"] == pytest.approx(direct["value"], rel=1e-8)
    assert np.allclose(margin["foot_forces"], direct["foot_forces"], atol=1e-6)
    assert max(margin["friction_use"]) <= s + USE_TOL
    assert max(full["friction_use"]) > s  # the margin is what keeps the reserve
    assert np.allclose(np.array(direct["friction_use"]) * s, margin["friction_use"], atol=1e-7)


def test_stance_margin_with_pyramid_cones(tmp_path):
    path = SPECS / "quadruped-friction-margin.yaml"
    raw = yaml.safe_load(path.read_text())
    rep = run(load_spec(_with(raw, tmp_path, "pyr", cone="pyramid")), command="optimize").report["forces"]
    assert rep["status"] == "optimal"
    assert max(rep["tangential_ratio"]) <= np.sqrt(2) * 0.7 + USE_TOL


@pytest.mark.parametrize("bad", [0, 1.2, -1])
def test_spec_refuses_a_margin_outside_0_1(tmp_path, bad):
    raw = yaml.safe_load((SPECS / "box-friction-margin.yaml").read_text())
    with pytest.raises(SpecError, match="forces.friction_margin"):
        load_spec(_with(raw, tmp_path, "bad", friction_margin=bad))


def test_spec_needs_a_normal_force_bound_for_margin_load_scale(tmp_path):
    raw = yaml.safe_load((SPECS / "box-friction-margin.yaml").read_text())
    raw["forces"].pop("max_normal_force")
    with pytest.raises(SpecError, match="max_normal_force"):
        load_spec(_with(raw, tmp_path, "unbounded"))


def test_margin_load_scale_is_the_feasibility_boundary_of_the_scaled_load():
    system = _grasp()
    s, fmax = 0.8, 30.0
    ev: dict = {}
    t = margin_load_scale(system, s, fmax, ev)
    assert t is not None and t > 1 and ev["status"] == "Solved"
    for factor, status in ((0.999, "optimal"), (1.001, "infeasible")):
        loaded = WrenchSystem(system.contacts, factor * t * system.external_wrench, system.reference_point, 0.05)
        assert solve(build_force_program(loaded, "min_normal_sum", fn_max=fmax, friction_margin=s)).status == status
    assert margin_load_scale(system, 0.5, fmax) < t < margin_load_scale(system, 1.0, fmax)
    assert margin_load_scale(system, s, None) is None


def test_shipped_margin_spec_reports_use_below_s():
    rep = run(load_spec(SPECS / "box-friction-margin.yaml"), command="analyze").report
    g = rep["grasps"][0]
    assert g["forces"]["friction_margin"] == 0.8
    assert max(g["forces"]["friction_use"]) <= 0.8 + USE_TOL
    assert g["quality"]["margin_load_scale"] > 1
