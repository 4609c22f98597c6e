"""The contract's reference cases (tests/data/reference, copied from the shared set)."""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from conftest import DATA, load_report

REF = DATA / "reference"

# Values to 1e-6 from tests/data/reference/README.md (worked out independently).
GRASPS = {
    "r-cube4-point": dict(force_closure=True, epsilon_l1=0.132234, volume_l1=0.0038032, min_singular=0.902671,
                          isotropy=0.451335, psi=0.0, value=9.81),
    "r-mls-soft-box": dict(force_closure=True, epsilon_l1=0.188130, value=3.27),
    "r-antipodal-point": dict(force_closure=False, value=3.27),
}


@pytest.fixture(scope="module")
def reports(tmp_path_factory):
    out = tmp_path_factory.mktemp("ref")
    specs = [str(REF / f"{n}.yaml") for n in GRASPS]
    r = subprocess.run([sys.executable, "-m", "graspcli", "analyze", *specs, "-o", str(out), "-q"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return {n: load_report(out / f"{n}.report.json") for n in GRASPS}


@pytest.mark.parametrize("name", list(GRASPS))
def test_reference_grasp(reports, name):
    exp, rep = GRASPS[name], reports[name]
    g = rep["grasps"][0]
    assert g["force_closure"] is exp["force_closure"]
    assert g["certificate"]["verified"] is True
    assert ("internal_force" if exp["force_closure"] else "separating_wrench") in g["certificate"]
    for key in ("epsilon_l1", "volume_l1", "min_singular", "isotropy", "psi"):
        if key in exp:
            assert g["quality"][key] == pytest.approx(exp[key], rel=2e-6, abs=1e-6), key
    f = g["forces"]
    assert f["status"] == "optimal"
    assert f["value"] == pytest.approx(exp["value"], rel=1e-8)
    total = np.sum(f["contact_forces"], axis=0)
    np.testing.assert_allclose(total + np.array(rep["external_wrench"][:3]), 0.0, atol=1e-9)
    assert f["residual"] <= 1e-9 * np.linalg.norm(rep["external_wrench"])


def test_mls_soft_box_scaled_map_is_isotropic(reports):
    """With λ the half-width, the scaled grasp map has all six singular values √2."""
    from graspcli.quality.algebraic import isotropy, min_singular, singular_values
    from graspcli.spec import load_spec
    from graspcli.systems.contacts import wrench_system

    spec = load_spec(REF / "r-mls-soft-box.yaml")
    system = wrench_system(spec, tuple(spec.contacts))
    assert system.torque_length == 0.05
    sv = singular_values(system)
    assert sv.shape == (6,)
    np.testing.assert_allclose(sv, np.sqrt(2.0), rtol=1e-12)
    assert min_singular(system) == pytest.approx(1.414214, abs=1e-6)
    assert isotropy(system) == pytest.approx(1.0, abs=1e-12)
    # the report agrees with the system it was made from
    g = reports["r-mls-soft-box"]["grasps"][0]
    assert reports["r-mls-soft-box"]["torque_length"] == 0.05
    assert g["quality"]["epsilon_l1"] == pytest.approx(0.188130, abs=1e-6)


@pytest.fixture(scope="module")
def system_reports(tmp_path_factory):
    """The shared legged and cable reference cases, optimised (as the shared reference check runs them)."""
    out = tmp_path_factory.mktemp("ref-systems")
    names = ("r-quadruped-centered", "r-cable-point-mass")
    r = subprocess.run([sys.executable, "-m", "graspcli", "optimize", *(str(REF / f"{n}.yaml") for n in names),
                        "-o", str(out), "-q"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return {n: load_report(out / f"{n}.report.json") for n in names}


def test_reference_quadruped_centered(system_reports):
    """12 kg, COM above the middle of four feet, min_norm: every foot [0, 0, 29.43] N, Σ‖f‖² = 3464.4996."""
    f = system_reports["r-quadruped-centered"]["forces"]
    assert f["status"] == "optimal"
    feet = np.array(f["foot_forces"])
    assert feet.shape == (4, 3)
    np.testing.assert_allclose(feet[:, :2], 0.0, atol=1e-6)
    np.testing.assert_allclose(feet[:, 2], 12.0 * 9.81 / 4, rtol=1e-9)
    assert feet[0, 2] == pytest.approx(29.43, abs=1e-6)
    assert f["value"] == pytest.approx(3464.4996, abs=1e-6)
    assert f["residual"] <= 1e-9 * 12.0 * 9.81


def test_reference_cable_point_mass(system_reports):
    """2 kg hung from four top corners of a cube frame, min_norm: every cable m·g/(4 cos θ), cos θ = 1/√3."""
    rep = system_reports["r-cable-point-mass"]
    f = rep["forces"]
    assert f["status"] == "optimal"
    t = np.array(f["tensions"])
    assert t.shape == (4,)
    np.testing.assert_allclose(t, 2.0 * 9.81 * np.sqrt(3.0) / 4, rtol=1e-9)
    assert t[0] == pytest.approx(8.495709, abs=1e-6)
    assert f["value"] == pytest.approx(float(t @ t), rel=1e-9)  # tensions are written to 12 digits
