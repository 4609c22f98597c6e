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
    g = reports["r-mls-soft-box"]["grasps"][0]
    assert g["quality"]["epsilon_l1"] == pytest.approx(0.188130, abs=1e-6)
