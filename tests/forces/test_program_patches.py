"""Patch contacts in force programs: the same optimum as four explicit corner contacts, CoP and CWC checks."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from graspcli.contact.models import Contact
from graspcli.contact.patch import caron_cwc, patch_corners, patch_frame
from graspcli.forces import build_force_program, solve
from graspcli.forces.patches import patch_entries, surface_forces
from graspcli.spec import load_spec
from graspcli.systems.dispatch import run
from graspcli.wrench.system import WrenchSystem

SPECS = Path(__file__).resolve().parents[2] / "specs"


def _pads(mu: float = 0.6):
    """Two 2 cm x 1 cm pads squeezing a box along y, long edge vertical."""
    return (Contact([0, -0.025, 0], [0, 1, 0], "patch", mu, frame=patch_frame([0, 1, 0], [0, 0, 1]),
                    name="left", size=(0.02, 0.01)),
            Contact([0, 0.025, 0], [0, -1, 0], "patch", mu, frame=patch_frame([0, -1, 0], [0, 0, 1]),
                    name="right", size=(0.02, 0.01)))


WRENCH = np.array([0.3, 0.0, -3.9, 0.0, -0.04, 0.01])


@pytest.mark.parametrize("objective", ["min_normal_sum", "min_norm", "min_max_normal"])
def test_patch_equals_four_explicit_corner_contacts(objective):
    pads = _pads()
    patched = WrenchSystem(pads, WRENCH, np.zeros(3), 0.05)
    explicit = WrenchSystem(tuple(k for p in pads for k in patch_corners(p)), WRENCH, np.zeros(3), 0.05)
    assert patched.patches == ((0, 0), (1, 4)) and explicit.patches == ()
    a = solve(build_force_program(patched, objective, fn_max=40.0))
    b = solve(build_force_program(explicit, objective, fn_max=40.0))
    assert a.status == b.status == "optimal"
    assert a.value == pytest.approx(b.value, rel=1e-7)
    assert np.array_equal(patched.grasp_map, explicit.grasp_map)
    assert a.residual < 1e-8


def test_solution_keeps_the_cop_inside_and_meets_caron_cwc():
    pads = _pads()
    system = WrenchSystem(pads, WRENCH, np.zeros(3), 0.05)
    sol = solve(build_force_program(system, "min_normal_sum"))
    entries = patch_entries(system, sol.x)
    assert [e["name"] for e in entries] == ["left", "right"]
    for e, pad in zip(entries, pads):
        a, b = pad.size
        u, v = e["cop"]
        assert abs(u) <= a / 2 + 1e-9 and abs(v) <= b / 2 + 1e-9
        assert e["cop_use"] <= 1 + 1e-9 and e["cop_margin"] >= -1e-9
        assert min(e["cwc_slacks"].values()) >= -1e-7
        assert min(caron_cwc(pad.size, pad.mu, e["force"] + e["moment"]).values()) >= -1e-7
        assert e["friction_use"] <= 1 + 1e-9 and max(e["corner_friction_use"]) <= 1 + 1e-9
        lo, hi = e["yaw_limits"]
        assert lo - 1e-7 <= e["yaw_moment"] <= hi + 1e-7
        # the net force is the sum of the corners', in the patch frame
        assert np.allclose(np.sum(e["corner_forces"], axis=0), e["force"], atol=1e-9)
    # the pads' net wrench balances the load
    total = np.zeros(6)
    for e, pad in zip(entries, pads):
        f = pad.frame @ np.array(e["force"])
        m = pad.frame @ np.array(e["moment"])
        total += np.concatenate((f, m + np.cross(pad.position, f)))
    assert np.allclose(total, -WRENCH, atol=1e-7)


def test_a_twist_two_point_fingers_cannot_resist_is_held_by_pads():
    twist = np.array([0.0, 0.0, 0.0, 0.0, 0.05, 0.0])  # about the grasp axis y
    points = tuple(Contact(p.position, p.normal, "point", p.mu) for p in _pads())
    assert solve(build_force_program(WrenchSystem(points, twist, np.zeros(3), 0.05), "min_normal_sum")).status == "infeasible"
    pads = WrenchSystem(_pads(), twist, np.zeros(3), 0.05)
    assert solve(build_force_program(pads, "min_normal_sum")).status == "optimal"


def test_no_patch_and_no_margin_add_no_keys():
    system = WrenchSystem((Contact([0, 0, 0], [0, 0, 1]),), np.array([0, 0, -1.0, 0, 0, 0]), np.zeros(3))
    assert surface_forces(system, solve(build_force_program(system, "min_normal_sum"))) == {}


def _explicit_corner_stance(spec_path: Path, tmp_path: Path) -> Path:
    """The stance with each patch foot written out as its four corner point feet."""
    raw = yaml.safe_load(spec_path.read_text())
    spec = load_spec(spec_path)
    feet = []
    for foot in spec.feet:
        for k in patch_corners(foot):
            feet.append({"name": k.name, "position": k.position.tolist(), "normal": k.normal.tolist(), "mu": k.mu})
    raw["feet"], raw["name"] = feet, "corners"
    out = tmp_path / "corners.yaml"
    out.write_text(yaml.safe_dump(raw))
    return out


def test_biped_patch_feet_equal_explicit_corner_feet(tmp_path):
    path = SPECS / "legged-biped-patch.yaml"
    patched = run(load_spec(path), command="analyze").report
    explicit = run(load_spec(_explicit_corner_stance(path, tmp_path)), command="analyze").report
    fp, fe = patched["forces"], explicit["forces"]
    assert fp["status"] == fe["status"] == "optimal"
    assert fp["value"] == pytest.approx(fe["value"], rel=1e-7)
    assert np.allclose(fp["foot_forces"], fe["foot_forces"], atol=1e-5)
    assert patched["stability_margin"] == pytest.approx(explicit["stability_margin"])
    assert "patches" not in fe
    assert [p["name"] for p in fp["patches"]] == ["L", "R"]
    assert [f["name"] for f in patched["feet"]] == [f["name"] for f in explicit["feet"]]  # the corners
    for p, foot in zip(fp["patches"], load_spec(path).feet):
        assert p["size"] == list(foot.size) and p["position"] == foot.position.tolist()
        assert abs(p["cop"][0]) <= p["size"][0] / 2 and abs(p["cop"][1]) <= p["size"][1] / 2
        assert min(p["cwc_slacks"].values()) >= -1e-7


def test_a_moved_system_moves_the_patch_and_its_corners():
    from scipy.spatial.transform import Rotation

    system = WrenchSystem(_pads(), WRENCH, np.zeros(3), 0.05)
    R, t = Rotation.from_rotvec([0.4, -0.2, 0.9]).as_matrix(), np.array([0.1, -0.2, 0.3])
    moved = system.moved(R, t)
    assert moved.patches == system.patches and moved.sources[0].size == system.sources[0].size
    assert np.allclose([c.position for c in moved.contacts], [R @ c.position + t for c in system.contacts])
    assert np.allclose(moved.contacts[0].frame, R @ system.contacts[0].frame)
    a = solve(build_force_program(system, "min_normal_sum"))
    b = solve(build_force_program(moved, "min_normal_sum"))
    assert b.value == pytest.approx(a.value, rel=1e-7)
