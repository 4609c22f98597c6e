"""Bad cable specs: one clear ``PATH: field.path: message`` line each, exit 2, nothing written."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parent.parent
GOOD = yaml.safe_load((ROOT / "specs" / "eight-cable-crossed.yaml").read_text())
DELETE = object()


def variant(**changes):
    doc = yaml.safe_load(yaml.safe_dump(GOOD))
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
CASES = {
    "min-above-max": (variant(cables__2__min_tension=500), "cables[2].min_tension: expected at most max_tension (400 N), got 500 N"),
    "too-few-cables": (variant(cables=GOOD["cables"][:5]), "cables: expected at least 6 cables for a platform with 6 degrees of freedom"),
    "too-few-point-mass": (variant(cables=[{"anchor": [0, 0, 3], "attachment": [0, 0, 0]}, {"anchor": [1, 0, 3], "attachment": [0, 0, 0]}]),
                           "cables: expected at least 3 cables for a platform with 3 degrees of freedom"),
    "closed-form-unbounded": (variant(defaults={"min_tension": 10}, forces={"objective": "closed_form"}),
                              "defaults.max_tension: required by objective 'closed_form'"),
    "unknown-objective": (variant(forces={"objective": "min_summ"}), "forces.objective: unknown objective 'min_summ'; expected one of"),
    "negative-tension": (variant(cables__0__min_tension=-1), "cables[0].min_tension: expected a non-negative number, got -1"),
    "zero-length": (variant(pose={"position": [2.12, 1.38, 2.44], "rpy": [0, 0, 0]}), "cables[0]: zero length at the pose"),
    "planar-anchor": (PLANAR_3D_ANCHOR, "cables[1].anchor: expected a 2-vector (the spec is planar), got 3 numbers"),
    "rpy-length": (variant(pose={"position": [0, 0, 1], "rpy": [0, 0]}), "pose.rpy: expected [roll, pitch, yaw]"),
    "bad-grid": (variant(workspace={"grid": {"x": [1, 0, 3]}}), "workspace.grid.x: expected lo <= hi, got [1, 0, 3]"),
    "huge-grid": (variant(workspace={"grid": {"x": [0, 1, 1000], "y": [0, 1, 1000], "z": [0, 1, 10]}}), "workspace.grid: 10000000 positions exceed the limit"),
    "no-anchor": (variant(cables__1__anchor=DELETE), "cables[1].anchor: required key is missing"),
}


@pytest.fixture(scope="module")
def validated(tmp_path_factory):
    d = tmp_path_factory.mktemp("bad-cables")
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
def test_bad_cable_spec_gives_one_located_line(validated, name):
    paths, r, out = validated
    assert r.returncode == 2
    lines = [ln for ln in r.stderr.splitlines() if ln.startswith(f"{paths[name]}: ")]
    assert len(lines) == 1, lines
    assert lines[0].startswith(f"{paths[name]}: {CASES[name][1]}"), lines[0]
    assert not (out / f"{paths[name].stem}.report.json").exists()
    assert "Traceback" not in r.stderr
