"""Bad legged and cable specs: one clear ``PATH: field.path: message`` line each, exit 2, nothing written."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]

# -- legged -------------------------------------------------------------------
LEGGED = yaml.safe_load((ROOT / "specs" / "quadruped-stand.yaml").read_text())


def legged_variant(foot=None, **top):
    doc = yaml.safe_load(yaml.safe_dump(LEGGED))
    if foot is not None:
        i, key, value = foot
        if value is None:
            del doc["feet"][i][key]
        else:
            doc["feet"][i][key] = value
    doc.update(top)
    return doc


LEGGED_CASES = {
    "no-normal": (legged_variant(foot=(1, "normal", None)), "feet[1].normal: required key is missing"),
    "zero-normal": (legged_variant(foot=(2, "normal", [0, 0, 0])), "feet[2].normal: expected a non-zero 3-vector, got [0, 0, 0]"),
    "no-mass": (legged_variant(body={"center_of_mass": [0, 0, 0.3]}), "body.mass: required key is missing"),
    "jacobian-shape": (legged_variant(foot=(0, "jacobian", [[1, 0], [0, 1]])), "feet[0].jacobian: expected a 3 x n or 6 x n matrix"),
    "limits-count": (legged_variant(foot=(0, "torque_limits", [[-1, 1]])), "feet[0].torque_limits: expected 3 [lo, hi] pairs"),
    "limits-order": (legged_variant(foot=(3, "torque_limits", [[-1, 1], [2, 1], [-1, 1]])), "feet[3].torque_limits[1]: expected lo <= hi, got [2, 1]"),
    "cable-objective": (legged_variant(forces={"objective": "closed_form"}), "forces.objective: objective 'closed_form' is for cable robots"),
    "pyramid-soft": (legged_variant(foot=(0, "model", "soft"), defaults={"model": "point", "mu": 0.6, "mu_torsion": 0.01}, forces={"cone": "pyramid"}),
                     "feet[0].model: cone 'pyramid' is defined for point feet, not 'soft'"),
    "duplicate-name": (legged_variant(foot=(1, "name", "FL")), "feet[1].name: name 'FL' is already used by feet[0]"),
    "duplicate-joint": (legged_variant(foot=(0, "joints", ["hip", "knee", "hip"])),
                        "feet[0].joints[2]: joint name 'hip' is already used by feet[0].joints[0]"),
    "bounds": (legged_variant(forces={"min_normal_force": 50, "max_normal_force": 10}), "forces.min_normal_force: expected at most max_normal_force (10), got 50"),
    "unknown-key": (legged_variant(foot=(0, "mue", 0.3)), "feet[0].mue: unknown key 'mue'; did you mean 'mu'?"),
}


# -- cable --------------------------------------------------------------------
CABLE = yaml.safe_load((ROOT / "specs" / "eight-cable-crossed.yaml").read_text())
DELETE = object()


def cable_variant(**changes):
    doc = yaml.safe_load(yaml.safe_dump(CABLE))
    doc.pop("workspace")
    for path, value in changes.items():
        node, keys = doc, path.split("__")
        for k in keys[:-1]:
            node = node[int(k)] if k.isdigit() else node[k]
        last = keys[-1]
        if value is DELETE:
            del node[int(last) if last.isdigit() else last]
        else:
            node[int(last) if last.isdigit() else last] = value
    return doc


PLANAR_3D_ANCHOR = yaml.safe_load((ROOT / "specs" / "planar-four-cable.yaml").read_text())
PLANAR_3D_ANCHOR["cables"][1]["anchor"] = [1.0, 1.0, 0.0]

#: name → (spec document, expected "field: message" start)
CABLE_CASES = {
    "min-above-max": (cable_variant(cables__2__min_tension=500), "cables[2].min_tension: expected at most max_tension (400 N), got 500 N"),
    "too-few-cables": (cable_variant(cables=CABLE["cables"][:5]), "cables: expected at least 6 cables for a platform with 6 degrees of freedom"),
    "too-few-point-mass": (cable_variant(cables=[{"anchor": [0, 0, 3], "attachment": [0, 0, 0]}, {"anchor": [1, 0, 3], "attachment": [0, 0, 0]}]),
                           "cables: expected at least 3 cables for a platform with 3 degrees of freedom"),
    "closed-form-unbounded": (cable_variant(defaults={"min_tension": 10}, forces={"objective": "closed_form"}),
                              "defaults.max_tension: required by objective 'closed_form'"),
    "unknown-objective": (cable_variant(forces={"objective": "min_summ"}), "forces.objective: unknown objective 'min_summ'; expected one of"),
    "negative-tension": (cable_variant(cables__0__min_tension=-1), "cables[0].min_tension: expected a non-negative number, got -1"),
    "zero-length": (cable_variant(pose={"position": [2.12, 1.38, 2.44], "rpy": [0, 0, 0]}), "cables[0]: zero length at the pose"),
    "planar-anchor": (PLANAR_3D_ANCHOR, "cables[1].anchor: expected a 2-vector (the spec is planar), got 3 numbers"),
    "rpy-length": (cable_variant(pose={"position": [0, 0, 1], "rpy": [0, 0]}), "pose.rpy: expected [roll, pitch, yaw]"),
    "bad-grid": (cable_variant(workspace={"grid": {"x": [1, 0, 3]}}), "workspace.grid.x: expected lo <= hi, got [1, 0, 3]"),
    "huge-grid": (cable_variant(workspace={"grid": {"x": [0, 1, 1000], "y": [0, 1, 1000], "z": [0, 1, 10]}}), "workspace.grid: 10000000 positions exceed the limit"),
    "no-anchor": (cable_variant(cables__1__anchor=DELETE), "cables[1].anchor: required key is missing"),
}


#: A grasp cannot take the cable-only objective either.
GRASP_CLOSED_FORM = {
    "object": {"shape": {"box": [0.06, 0.06, 0.06]}, "mass": 0.3},
    "contacts": [{"position": [0.03, 0, 0], "normal": [-1, 0, 0]}, {"position": [-0.03, 0, 0], "normal": [1, 0, 0]}],
    "forces": {"objective": "closed_form"},
}

CASES = {
    **{f"legged-{k}": v for k, v in LEGGED_CASES.items()},
    **{f"cable-{k}": v for k, v in CABLE_CASES.items()},
    "grasp-closed-form": (GRASP_CLOSED_FORM, "forces.objective: objective 'closed_form' is for cable robots"),
}


@pytest.fixture(scope="module")
def optimized(tmp_path_factory):
    """All bad specs in one run: each must be rejected on its own, with its own lines."""
    d = tmp_path_factory.mktemp("bad-specs")
    paths = {}
    for name, (doc, _) in CASES.items():
        p = d / f"{name}.yaml"
        p.write_text(yaml.safe_dump({**doc, "name": name}))
        paths[name] = p
    out = d / "out"
    r = subprocess.run([sys.executable, "-m", "graspcli", "optimize", *map(str, paths.values()), "-o", str(out), "-q"],
                       capture_output=True, text=True)
    return paths, r, out


@pytest.mark.parametrize("name", sorted(CASES))
def test_bad_spec_gives_one_located_line(optimized, name):
    paths, r, out = optimized
    assert r.returncode == 2
    lines = [ln for ln in r.stderr.splitlines() if ln.startswith(f"{paths[name]}: ")]
    assert len(lines) == 1, lines
    assert lines[0].startswith(f"{paths[name]}: {CASES[name][1]}"), lines[0]
    assert not (out / f"{name}.report.json").exists()
    assert "Traceback" not in r.stderr


def test_shipped_specs_validate():
    r = subprocess.run([sys.executable, "-m", "graspcli", "validate", *map(str, sorted((ROOT / "specs").glob("*.yaml")))],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
