"""Bad legged specs: one clear ``PATH: field.path: message`` line each, exit 2, nothing written."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parent.parent
GOOD = yaml.safe_load((ROOT / "specs" / "quadruped-stand.yaml").read_text())


def variant(foot=None, **top):
    doc = yaml.safe_load(yaml.safe_dump(GOOD))
    if foot is not None:
        i, key, value = foot
        if value is None:
            del doc["feet"][i][key]
        else:
            doc["feet"][i][key] = value
    doc.update(top)
    return doc


CASES = {
    "no-normal": (variant(foot=(1, "normal", None)), "feet[1].normal: required key is missing"),
    "zero-normal": (variant(foot=(2, "normal", [0, 0, 0])), "feet[2].normal: expected a non-zero 3-vector, got [0, 0, 0]"),
    "no-mass": (variant(body={"center_of_mass": [0, 0, 0.3]}), "body.mass: required key is missing"),
    "jacobian-shape": (variant(foot=(0, "jacobian", [[1, 0], [0, 1]])), "feet[0].jacobian: expected a 3 x n or 6 x n matrix"),
    "limits-count": (variant(foot=(0, "torque_limits", [[-1, 1]])), "feet[0].torque_limits: expected 3 [lo, hi] pairs"),
    "limits-order": (variant(foot=(3, "torque_limits", [[-1, 1], [2, 1], [-1, 1]])), "feet[3].torque_limits[1]: expected lo <= hi, got [2, 1]"),
    "cable-objective": (variant(forces={"objective": "closed_form"}), "forces.objective: objective 'closed_form' is for cable robots"),
    "pyramid-soft": (variant(foot=(0, "model", "soft"), defaults={"model": "point", "mu": 0.6, "mu_torsion": 0.01}, forces={"cone": "pyramid"}),
                     "feet[0].model: cone 'pyramid' is defined for point feet, not 'soft'"),
    "duplicate-name": (variant(foot=(1, "name", "FL")), "feet[1].name: name 'FL' is already used by feet[0]"),
    "bounds": (variant(forces={"min_normal_force": 50, "max_normal_force": 10}), "forces.min_normal_force: expected at most max_normal_force (10), got 50"),
    "unknown-key": (variant(foot=(0, "mue", 0.3)), "feet[0].mue: unknown key 'mue'; did you mean 'mu'?"),
}


@pytest.fixture(scope="module")
def validated(tmp_path_factory):
    d = tmp_path_factory.mktemp("bad-legs")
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
def test_bad_legged_spec_gives_one_located_line(validated, name):
    paths, r, out = validated
    assert r.returncode == 2
    lines = [ln for ln in r.stderr.splitlines() if ln.startswith(f"{paths[name]}: ")]
    assert len(lines) == 1, lines
    assert lines[0].startswith(f"{paths[name]}: {CASES[name][1]}"), lines[0]
    assert not (out / f"{paths[name].stem}.report.json").exists()
    assert "Traceback" not in r.stderr


def test_shipped_legged_specs_validate():
    r = subprocess.run([sys.executable, "-m", "graspcli", "validate", *map(str, sorted((ROOT / "specs").glob("*.yaml")))],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
