"""--resume sees every file a spec reads: a cable robot's obstacle meshes, a URDF hand's collision meshes.

The inputs key of NAME.run.json covers the bytes of the spec and of every file it names. Each test runs
a shipped spec from a copy in tmp_path, replaces the bytes of one mesh it reads, and checks that
``--resume`` recomputes the spec (it does not say ``reused``) and writes what a fresh run writes.
"""
from __future__ import annotations

import hashlib
import json
import shutil
from pathlib import Path

import trimesh
from typer.testing import CliRunner

from graspcli.cli.app import app
from graspcli.spec import load_spec
from graspcli.spec.hand import load_hand

ROOT = Path(__file__).resolve().parents[2]
runner = CliRunner()

CABLE = "cable-eight-interference"  # its 'casting' obstacle is meshes/mug.ply, scaled ×3
JAW = "mug-mimic-jaw"  # hands/mimic-jaw.yaml, a URDF hand (its collisions are boxes as shipped)


def _analyze(*args: str | Path):
    r = runner.invoke(app, ["analyze", *map(str, args)])
    assert r.exit_code == 0, r.output
    return r


def _box_mesh(path: Path, extents, z0: float = 0.0) -> None:
    """Write a box mesh of ``extents`` [m], centred in x and y, from z0 + [-e/2, e/2] in z."""
    m = trimesh.creation.box(extents=extents)
    m.apply_translation([0.0, 0.0, z0])
    m.export(path)


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _resumed_equals_fresh(tmp_path: Path, spec: Path, name: str, change) -> tuple[dict, dict]:
    """Run ``spec``, ``change()`` a mesh, run again with --resume and fresh; the two reports (before, after)."""
    out, fresh = tmp_path / "out", tmp_path / "fresh"
    _analyze(spec, "-o", out, "-q")
    before = json.loads((out / f"{name}.report.json").read_text())
    r = _analyze(spec, "-o", out, "--resume")
    assert ": reused" in r.output, r.output  # unchanged inputs: the key is stable
    change()
    r = _analyze(spec, "-o", out, "--resume")
    assert ": reused" not in r.output and ": ok" in r.output, r.output
    _analyze(spec, "-o", fresh, "-q")
    after = (out / f"{name}.report.json").read_text()
    assert after == (fresh / f"{name}.report.json").read_text()
    run, run_fresh = (json.loads((d / f"{name}.run.json").read_text()) for d in (out, fresh))
    assert run["inputs"] == run_fresh["inputs"] and run["files"] == run_fresh["files"]
    return before, json.loads(after)


def _cable_copy(tmp_path: Path) -> Path:
    (tmp_path / "specs").mkdir()
    (tmp_path / "meshes").mkdir()
    shutil.copy(ROOT / "meshes" / "mug.ply", tmp_path / "meshes" / "mug.ply")
    spec = tmp_path / "specs" / f"{CABLE}.yaml"
    shutil.copy(ROOT / "specs" / f"{CABLE}.yaml", spec)
    return spec


def test_resume_recomputes_a_cable_spec_whose_obstacle_mesh_changed(tmp_path):
    spec = _cable_copy(tmp_path)
    mesh = tmp_path / "meshes" / "mug.ply"
    # a 1.5 m block in place of the mug casting (×3) blocks cables at many more poses
    before, after = _resumed_equals_fresh(tmp_path, spec, CABLE, lambda: _box_mesh(mesh, [0.5, 0.5, 0.5], 0.25))
    assert after != before
    run = json.loads((tmp_path / "out" / f"{CABLE}.run.json").read_text())
    assert run["files"] == [{"path": str(tmp_path / "specs" / ".." / "meshes" / "mug.ply"), "sha256": _sha(mesh)}]


def test_a_mesh_two_obstacles_name_is_recorded_once(tmp_path):
    spec = _cable_copy(tmp_path)
    text = spec.read_text()
    casting = "    - {name: casting, mesh: ../meshes/mug.ply, scale: 3.0, pose: {position: [-1.4, 1.0, 0.0], rpy: [0, 0, 0.5]}}\n"
    assert casting in text
    spec.write_text(text.replace(casting, casting + casting.replace("casting", "casting2").replace("-1.4, 1.0", "1.4, 1.0")))
    files = load_spec(spec).source.files
    assert files == ((str(tmp_path / "specs" / ".." / "meshes" / "mug.ply"), _sha(tmp_path / "meshes" / "mug.ply")),)


HOUSING = '<box size="0.06 0.2 0.06"/>'  # the hand link's collision in hands/mimic-jaw.urdf
PAD = '<box size="0.02 0.012 0.054"/>'  # each finger link's


def _jaw_copy(tmp_path: Path, pads: bool = False) -> Path:
    """The sampling spec, its mug and the mimic-jaw hand, with the housing (and the finger pads) as mesh files."""
    for d in ("specs/sampling", "meshes", "hands"):
        (tmp_path / d).mkdir(parents=True)
    shutil.copy(ROOT / "meshes" / "mug.ply", tmp_path / "meshes" / "mug.ply")
    shutil.copy(ROOT / "hands" / "mimic-jaw.yaml", tmp_path / "hands" / "mimic-jaw.yaml")
    urdf = (ROOT / "hands" / "mimic-jaw.urdf").read_text()
    assert urdf.count(HOUSING) == 1 and urdf.count(PAD) == 2
    urdf = urdf.replace(HOUSING, '<mesh filename="housing.stl"/>')
    _box_mesh(tmp_path / "hands" / "housing.stl", [0.06, 0.2, 0.06])  # the same box, as a mesh
    if pads:
        urdf = urdf.replace(PAD, '<mesh filename="pad.stl"/>')
        _box_mesh(tmp_path / "hands" / "pad.stl", [0.02, 0.012, 0.054])
    (tmp_path / "hands" / "mimic-jaw.urdf").write_text(urdf)
    spec = tmp_path / "specs" / "sampling" / f"{JAW}.yaml"
    shutil.copy(ROOT / "specs" / "sampling" / f"{JAW}.yaml", spec)
    return spec


def test_resume_recomputes_a_grasp_whose_urdf_hand_mesh_changed(tmp_path):
    spec = _jaw_copy(tmp_path)
    housing = tmp_path / "hands" / "housing.stl"
    # a housing 0.6 m wide bumps into the mug on more approaches
    before, after = _resumed_equals_fresh(tmp_path, spec, JAW, lambda: _box_mesh(housing, [0.6, 0.6, 0.3]))
    assert after["sampling"]["counts"]["rejected_approach"] > before["sampling"]["counts"]["rejected_approach"]
    run = json.loads((tmp_path / "out" / f"{JAW}.run.json").read_text())
    recorded = {Path(f["path"]).resolve(): f["sha256"] for f in run["files"]}
    assert recorded[housing.resolve()] == _sha(housing)


def test_a_urdf_hand_lists_each_collision_mesh_once_in_the_order_read(tmp_path):
    _jaw_copy(tmp_path, pads=True)  # both fingers' collisions are pad.stl
    hands = tmp_path / "hands"
    _, files = load_hand(hands / "mimic-jaw.yaml")
    assert files == [str(hands / "mimic-jaw.urdf"), str(hands / "housing.stl"), str(hands / "pad.stl")]
