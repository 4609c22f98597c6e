"""A hand's files are read once: the digests a run records are of the bytes the hand was built from.

The hand file, its URDF, the URDF's collision meshes and a kinematics spec's posture file are each read once,
parsed from those bytes and recorded with their digest. Each test replaces a file right after it was parsed
(the parser wrapped, as in test_mesh_reads.py) and checks what the spec records: the digest of the bytes
parsed, never that of the file that replaced them (``--resume`` would then keep results of other bytes).
"""
from __future__ import annotations

import csv
import hashlib
import io
import json
import os
import shutil
from pathlib import Path

import pytest
import trimesh
import yourdfpy
from typer.testing import CliRunner

import graspcli.spec.hand as hand_module
from graspcli.cli.app import app
from graspcli.errors import SpecError
from graspcli.spec import load_spec
from graspcli.spec.hand import load_hand
from graspcli.spec.meshes import file_sha256

ROOT = Path(__file__).resolve().parents[2]
runner = CliRunner()

JAW = "mug-mimic-jaw"  # hands/mimic-jaw.yaml, a URDF hand whose collisions are boxes as shipped
HOUSING = '<box size="0.06 0.2 0.06"/>'  # the hand link's collision in hands/mimic-jaw.urdf
PAD = '<box size="0.02 0.012 0.054"/>'  # each finger link's
SYNERGIES = "anthropomorphic-synergies"  # hands/anthropomorphic.yaml (a URDF hand) and its posture CSV


def _sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _replace(path: Path, data: bytes) -> None:
    """Replace ``path`` by a file of ``data`` the way an exporter does (write aside, rename over)."""
    tmp = path.with_name(path.name + ".part")
    tmp.write_bytes(data)
    os.replace(tmp, path)


def _after_call(monkeypatch, owner, name: str, swaps: dict[Path, bytes], after: int = 1, static: bool = False) -> list:
    """Wrap ``owner.name``: once its ``after``-th call returns, each file of ``swaps`` gets its new bytes."""
    real = getattr(owner, name)
    calls: list = []

    def wrapped(*args, **kwargs):
        out = real(*args, **kwargs)
        calls.append(args[0] if args else next(iter(kwargs.values()), None))
        if len(calls) == after:
            for path, data in swaps.items():
                _replace(path, data)
        return out

    monkeypatch.setattr(owner, name, staticmethod(wrapped) if static else wrapped)
    return calls


def _after_urdf_parse(monkeypatch, swaps: dict[Path, bytes]) -> list:
    return _after_call(monkeypatch, yourdfpy.URDF, "load", swaps, static=True)


def _after_mesh_parse(monkeypatch, swaps: dict[Path, bytes], after: int = 1) -> list:
    return _after_call(monkeypatch, trimesh, "load", swaps, after)


def _box_bytes(extents) -> bytes:
    return trimesh.creation.box(extents=extents).export(file_type="stl")


def _jaw_copy(tmp_path: Path, housing: bool = False, pads: bool = False) -> tuple[Path, Path]:
    """The sampling spec, its mug and the mimic-jaw hand (the housing, the pads as mesh files if asked); spec and hands folder."""
    for d in ("specs/sampling", "meshes", "hands"):
        (tmp_path / d).mkdir(parents=True)
    hands = tmp_path / "hands"
    shutil.copy(ROOT / "meshes" / "mug.ply", tmp_path / "meshes" / "mug.ply")
    shutil.copy(ROOT / "hands" / "mimic-jaw.yaml", hands / "mimic-jaw.yaml")
    urdf = (ROOT / "hands" / "mimic-jaw.urdf").read_text()
    assert urdf.count(HOUSING) == 1 and urdf.count(PAD) == 2
    if housing:
        urdf = urdf.replace(HOUSING, '<mesh filename="housing.stl"/>')
        (hands / "housing.stl").write_bytes(_box_bytes([0.06, 0.2, 0.06]))
    if pads:
        urdf = urdf.replace(PAD, '<mesh filename="pad.stl"/>')
        (hands / "pad.stl").write_bytes(_box_bytes([0.02, 0.012, 0.054]))
    (hands / "mimic-jaw.urdf").write_text(urdf)
    spec = tmp_path / "specs" / "sampling" / f"{JAW}.yaml"
    shutil.copy(ROOT / "specs" / "sampling" / f"{JAW}.yaml", spec)
    return spec, hands


def _hand_files(tmp_path: Path) -> str:
    """The hand file's path as the spec records it (``base / hand``)."""
    return str(tmp_path / "specs" / "sampling" / ".." / ".." / "hands" / "mimic-jaw.yaml")


# -- a grasp spec's hand --------------------------------------------------------------------

def test_a_urdf_replaced_after_it_was_parsed_records_the_parsed_bytes(tmp_path, monkeypatch):
    spec, hands = _jaw_copy(tmp_path)
    urdf, yaml_file = hands / "mimic-jaw.urdf", hands / "mimic-jaw.yaml"
    old = urdf.read_bytes()
    new = old.replace(b'effort="20"', b'effort="30"')
    assert new != old
    calls = _after_urdf_parse(monkeypatch, {urdf: new})
    loaded = load_spec(spec)
    assert urdf.read_bytes() == new  # the file was replaced while the spec was read
    files = dict(loaded.source.files)
    assert files[str(urdf)] == _sha(old)
    assert files[_hand_files(tmp_path)] == _sha(yaml_file.read_bytes())
    assert [j.max_torque for f in loaded.hand_grasp.hand.fingers for j in f.chain.joints][0] == 20.0  # the old bytes
    assert len(calls) == 1 and isinstance(calls[0], io.BytesIO)  # yourdfpy parsed the bytes read, not the path


def test_a_urdf_hand_mesh_replaced_after_it_was_parsed_records_the_parsed_bytes(tmp_path, monkeypatch):
    spec, hands = _jaw_copy(tmp_path, housing=True)
    housing = hands / "housing.stl"
    old = housing.read_bytes()
    calls = _after_mesh_parse(monkeypatch, {housing: _box_bytes([0.6, 0.6, 0.3])}, after=2)  # the mug, then the housing
    loaded = load_spec(spec)
    assert housing.read_bytes() != old  # the file was replaced while the spec was read
    files = loaded.source.files
    assert [f for f, _ in files] == [str(tmp_path / "specs" / "sampling" / ".." / ".." / "meshes" / "mug.ply"),
                                     _hand_files(tmp_path), str(hands / "mimic-jaw.urdf"), str(housing)]
    assert dict(files)[str(housing)] == _sha(old)
    (body,) = loaded.hand_grasp.hand.bodies
    assert body.size == pytest.approx((0.06, 0.2, 0.06))  # the housing that was parsed, not the 0.6 m one
    assert len(calls) == 2 and isinstance(calls[1], io.BytesIO)  # parsed from the bytes read, not from the path


def test_a_hand_file_replaced_after_it_was_parsed_records_the_parsed_bytes(tmp_path, monkeypatch):
    spec, hands = _jaw_copy(tmp_path)
    yaml_file = hands / "mimic-jaw.yaml"
    old = yaml_file.read_bytes()
    new = old.replace(b"max_force: 70", b"max_force: 90")
    assert new != old
    _after_call(monkeypatch, hand_module, "build_hand", {yaml_file: new})  # the hand file is parsed before build_hand
    loaded = load_spec(spec)
    assert yaml_file.read_bytes() == new
    assert dict(loaded.source.files)[_hand_files(tmp_path)] == _sha(old)
    assert {f.max_force for f in loaded.hand_grasp.hand.fingers} == {70.0}


def test_a_hand_mesh_two_links_read_that_changed_between_the_reads_is_refused(tmp_path, monkeypatch):
    spec, hands = _jaw_copy(tmp_path, pads=True)  # both fingers' collisions are pad.stl
    pad = hands / "pad.stl"
    _after_mesh_parse(monkeypatch, {pad: _box_bytes([0.02, 0.012, 0.06])}, after=2)  # the mug, then the first pad
    with pytest.raises(SpecError) as exc:
        load_spec(spec)
    (problem,) = exc.value.problems
    assert problem.line() == (f"{hands / 'mimic-jaw.yaml'}: fingers[1].bodies: link 'rightfinger' collision[0] in "
                              f"{hands / 'mimic-jaw.urdf'}: mesh file {pad} changed while it was read; run again"
                              f" (the hand file of {spec})")


def test_a_hand_mesh_two_links_read_is_read_for_each_and_recorded_once(tmp_path, monkeypatch):
    _, hands = _jaw_copy(tmp_path, housing=True, pads=True)
    calls = _after_mesh_parse(monkeypatch, {})
    digests: dict[str, str] = {}
    _, files = load_hand(hands / "mimic-jaw.yaml", digests)
    assert len(calls) == 3 and all(isinstance(c, io.BytesIO) for c in calls)
    assert files == [str(hands / "mimic-jaw.urdf"), str(hands / "housing.stl"), str(hands / "pad.stl")]
    assert digests == {str(hands / name): file_sha256(hands / name)
                       for name in ("mimic-jaw.yaml", "mimic-jaw.urdf", "housing.stl", "pad.stl")}


def test_resume_recomputes_after_a_hand_mesh_was_replaced_during_the_run(tmp_path, monkeypatch):
    spec, hands = _jaw_copy(tmp_path, housing=True)
    housing = hands / "housing.stl"
    out, fresh = tmp_path / "out", tmp_path / "fresh"
    _after_mesh_parse(monkeypatch, {housing: _box_bytes([0.6, 0.6, 0.3])}, after=2)
    r = runner.invoke(app, ["analyze", str(spec), "-o", str(out), "-q"])
    assert r.exit_code == 0, r.output
    monkeypatch.undo()
    r = runner.invoke(app, ["analyze", str(spec), "-o", str(out), "--resume"])
    assert r.exit_code == 0 and ": reused" not in r.output and ": ok" in r.output, r.output
    assert runner.invoke(app, ["analyze", str(spec), "-o", str(fresh), "-q"]).exit_code == 0
    assert (out / f"{JAW}.report.json").read_text() == (fresh / f"{JAW}.report.json").read_text()
    run = json.loads((out / f"{JAW}.run.json").read_text())
    assert {f["path"]: f["sha256"] for f in run["files"]}[str(housing)] == file_sha256(housing)


# -- a kinematics spec's hand and posture file ---------------------------------------------------

def _synergies_copy(tmp_path: Path) -> tuple[Path, Path]:
    (tmp_path / "specs" / "kinematics").mkdir(parents=True)
    hands = tmp_path / "hands"
    hands.mkdir()
    for name in ("anthropomorphic.yaml", "anthropomorphic.urdf", "anthropomorphic-postures.csv"):
        shutil.copy(ROOT / "hands" / name, hands / name)
    spec = tmp_path / "specs" / "kinematics" / f"{SYNERGIES}.yaml"
    shutil.copy(ROOT / "specs" / "kinematics" / f"{SYNERGIES}.yaml", spec)
    return spec, hands


@pytest.mark.parametrize("which", ["hand", "urdf", "postures"])
def test_a_kinematics_spec_records_the_bytes_its_hand_and_postures_were_read_from(tmp_path, monkeypatch, which):
    spec, hands = _synergies_copy(tmp_path)
    yaml_file, urdf, postures = (hands / n for n in ("anthropomorphic.yaml", "anthropomorphic.urdf",
                                                     "anthropomorphic-postures.csv"))
    old = {p: p.read_bytes() for p in (yaml_file, urdf, postures)}
    lines = old[postures].splitlines(keepends=True)
    if which == "hand":  # replaced once the hand file is parsed (build_hand comes after)
        _after_call(monkeypatch, hand_module, "build_hand", {yaml_file: old[yaml_file] + b"# edited\n"})
    elif which == "urdf":
        _after_urdf_parse(monkeypatch, {urdf: old[urdf].replace(b'<robot name="', b'<robot name="edited-')})
    else:  # the last posture dropped once the file's text is split into rows
        _after_call(monkeypatch, csv, "reader", {postures: b"".join(lines[:-1])})
    loaded = load_spec(spec)
    changed = {"hand": yaml_file, "urdf": urdf, "postures": postures}[which]
    assert changed.read_bytes() != old[changed]  # replaced while the spec was read
    assert loaded.source.files == tuple((str(p), _sha(data)) for p, data in old.items())
    assert len(loaded.synergies.names) == len(lines) - 1  # every posture of the file that was parsed


def test_a_kinematics_spec_whose_posture_file_changed_after_the_run_is_recomputed_on_resume(tmp_path):
    spec, hands = _synergies_copy(tmp_path)
    postures = hands / "anthropomorphic-postures.csv"
    out = tmp_path / "out"
    assert runner.invoke(app, ["kinematics", str(spec), "-o", str(out), "-q"]).exit_code == 0
    r = runner.invoke(app, ["kinematics", str(spec), "-o", str(out), "--resume"])
    assert r.exit_code == 0 and ": reused" in r.output, r.output
    _replace(postures, b"".join(postures.read_bytes().splitlines(keepends=True)[:-1]))
    r = runner.invoke(app, ["kinematics", str(spec), "-o", str(out), "--resume"])
    assert r.exit_code == 0 and ": reused" not in r.output, r.output
    run = json.loads((out / f"{SYNERGIES}.run.json").read_text())
    assert run["files"][-1] == {"path": str(postures), "sha256": file_sha256(postures)}


def test_a_posture_file_with_other_line_ends_reads_as_before(tmp_path):
    from graspcli.spec.kinematics import read_postures

    hand, _ = load_hand(ROOT / "hands" / "anthropomorphic.yaml")
    text = (ROOT / "hands" / "anthropomorphic-postures.csv").read_bytes()
    want = read_postures(ROOT / "hands" / "anthropomorphic-postures.csv", hand.joint_names)
    for end in (b"\r\n", b"\r"):
        p = tmp_path / f"p{len(end)}.csv"
        p.write_bytes(text.replace(b"\n", end))
        names, postures = read_postures(p, hand.joint_names)
        assert names == want[0] and postures.tobytes() == want[1].tobytes()


def test_a_kinematics_object_given_as_a_urdf_is_refused_as_a_mesh_is(tmp_path):
    (tmp_path / "specs" / "kinematics").mkdir(parents=True)
    (tmp_path / "hands").mkdir()
    shutil.copy(ROOT / "hands" / "mls-scara.yaml", tmp_path / "hands" / "mls-scara.yaml")
    text = (ROOT / "specs" / "kinematics" / "mls-scara-box-roll.yaml").read_text()
    box = "shape: {box: [0.04, 0.06, 0.04]}"
    assert box in text
    spec = tmp_path / "specs" / "kinematics" / "roll.yaml"
    spec.write_text(text.replace(box, f"urdf: {ROOT / 'meshes' / 'pieces.urdf'}\n  surface_tolerance: 0.01"))
    with pytest.raises(SpecError) as exc:  # its files, read for no chart, would not be in the run record either
        load_spec(spec)
    (problem,) = exc.value.problems
    assert problem.line() == (f"{spec}: object.urdf: rolling contacts move on a chart of the surface: give the object "
                              "as a shape (sphere, ellipsoid, cylinder or box)")


# -- unchanged files record their file digests, as before -----------------------------------------

@pytest.mark.parametrize("spec", ["specs/sampling/mug-mimic-jaw.yaml", "specs/sampling/box-revolute-gripper.yaml",
                                  "specs/anthropomorphic-box.yaml", "specs/parallel-jaw-box.yaml",
                                  "specs/kinematics/anthropomorphic-synergies.yaml",
                                  "specs/kinematics/three-finger-sphere-turn.yaml"])
def test_an_unchanged_hand_file_records_its_file_digest(spec):
    files = load_spec(ROOT / spec).source.files
    assert files and all(h == file_sha256(f) for f, h in files)
