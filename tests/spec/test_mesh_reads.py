"""Mesh files are read once: the digest a run records is of the bytes it parsed, and every format parses as from its path.

A mesh file replaced while a spec is loaded (an export finishing, a sync tool) must not leave the run record
with the new file's digest over results computed on the old bytes: ``--resume`` would then keep them. The tests
replace a file right after trimesh parsed it (``trimesh.load`` wrapped) and check what is recorded.
"""
from __future__ import annotations

import hashlib
import io
import json
import os
import shutil
from pathlib import Path

import numpy as np
import pytest
import trimesh
import yaml
from typer.testing import CliRunner

from graspcli.cli.app import app
from graspcli.errors import MeshError, SpecError
from graspcli.spec import load_spec
from graspcli.spec.meshes import file_sha256, load_mesh, load_urdf_object, read_trimesh

ROOT = Path(__file__).resolve().parents[2]
MESHES = ROOT / "meshes"
runner = CliRunner()


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _replace(path: Path, data: bytes) -> None:
    """Replace ``path`` by a file of ``data`` the way an exporter does (write aside, rename over)."""
    tmp = path.with_name(path.name + ".part")
    tmp.write_bytes(data)
    os.replace(tmp, path)


def _replace_after_parse(monkeypatch, swaps: dict[Path, bytes], after: int = 1) -> list:
    """Wrap trimesh.load: after its ``after``-th call returns, each file of ``swaps`` gets its new bytes."""
    real = trimesh.load
    calls: list = []

    def load(*args, **kwargs):
        out = real(*args, **kwargs)
        calls.append(args[0] if args else kwargs.get("file_obj"))
        if len(calls) == after:
            for path, data in swaps.items():
                _replace(path, data)
        return out

    monkeypatch.setattr(trimesh, "load", load)
    return calls


def _ball_and_box(tmp_path: Path) -> tuple[Path, bytes, bytes]:
    """obj.stl holding a ball; the bytes of the ball and of the box that replaces it."""
    ball = trimesh.creation.icosphere(subdivisions=3, radius=0.04).export(file_type="stl")
    box = trimesh.creation.box(extents=[0.1, 0.06, 0.04]).export(file_type="stl")
    mesh = tmp_path / "obj.stl"
    mesh.write_bytes(ball)
    return mesh, ball, box


def _grasp(tmp_path: Path, obj: dict) -> Path:
    spec = tmp_path / "swap.yaml"
    spec.write_text(yaml.safe_dump({
        "object": {**obj, "mass": 0.2},
        "defaults": {"model": "soft", "mu": 0.5, "mu_torsion": 0.005},
        "sampling": {"method": "antipodal", "fingers": 2, "candidates": 20, "keep": 2, "seed": 0, "finger_radius": 0.005},
        "forces": {"objective": "min_normal_sum"},
    }))
    return spec


# -- the digest recorded is of the bytes parsed -------------------------------------------

def test_a_mesh_replaced_after_it_was_parsed_records_the_parsed_bytes(tmp_path, monkeypatch):
    mesh, ball, box = _ball_and_box(tmp_path)
    spec = _grasp(tmp_path, {"mesh": "obj.stl"})
    _replace_after_parse(monkeypatch, {mesh: box})
    loaded = load_spec(spec)
    assert mesh.read_bytes() == box  # the file was replaced while the spec was read
    assert loaded.source.files == ((str(mesh), hashlib.sha256(ball).hexdigest()),)
    assert len(loaded.body.mesh.faces) == 1280  # the ball's icosphere, the bytes that were parsed


def test_resume_recomputes_after_a_mesh_was_replaced_during_the_run(tmp_path, monkeypatch):
    mesh, ball, box = _ball_and_box(tmp_path)
    spec = _grasp(tmp_path, {"mesh": "obj.stl"})
    out, fresh = tmp_path / "out", tmp_path / "fresh"
    _replace_after_parse(monkeypatch, {mesh: box})
    r = runner.invoke(app, ["analyze", str(spec), "-o", str(out), "-q"])
    assert r.exit_code == 0, r.output
    assert json.loads((out / "swap.report.json").read_text())["object"]["faces"] == 1280
    monkeypatch.undo()
    r = runner.invoke(app, ["analyze", str(spec), "-o", str(out), "--resume"])
    assert r.exit_code == 0 and ": reused" not in r.output and ": ok" in r.output, r.output
    assert runner.invoke(app, ["analyze", str(spec), "-o", str(fresh), "-q"]).exit_code == 0
    assert (out / "swap.report.json").read_text() == (fresh / "swap.report.json").read_text()
    assert json.loads((out / "swap.report.json").read_text())["object"]["faces"] == 12
    run = json.loads((out / "swap.run.json").read_text())
    assert run["files"] == [{"path": str(mesh), "sha256": hashlib.sha256(box).hexdigest()}]


def _urdf_copy(tmp_path: Path) -> tuple[Path, Path]:
    for name in ("pieces.urdf", "pieces_mm.obj"):
        shutil.copy(MESHES / name, tmp_path / name)
    return tmp_path / "pieces.urdf", tmp_path / "pieces_mm.obj"


def test_a_urdf_object_records_the_bytes_of_the_urdf_and_mesh_it_parsed(tmp_path, monkeypatch):
    urdf, obj = _urdf_copy(tmp_path)
    old_urdf, old_obj = urdf.read_bytes(), obj.read_bytes()
    spec = _grasp(tmp_path, {"urdf": "pieces.urdf"})
    # the URDF (read before its mesh) and the mesh are both replaced once the mesh is parsed
    new_urdf = old_urdf.replace(b'scale="0.001 0.001 0.001"', b'scale="0.002 0.002 0.002"')
    assert new_urdf != old_urdf
    box = trimesh.creation.box(extents=[100, 60, 40]).export(file_type="obj").encode()
    _replace_after_parse(monkeypatch, {urdf: new_urdf, obj: box})
    loaded = load_spec(spec)
    assert urdf.read_bytes() == new_urdf and obj.read_bytes() == box
    assert loaded.source.files == ((str(urdf), hashlib.sha256(old_urdf).hexdigest()),
                                   (str(obj), hashlib.sha256(old_obj).hexdigest()))


CABLE = "cable-eight-interference"  # its 'casting' obstacle is meshes/mug.ply, scaled ×3
CASTING = "    - {name: casting, mesh: ../meshes/mug.ply, scale: 3.0, pose: {position: [-1.4, 1.0, 0.0], rpy: [0, 0, 0.5]}}\n"


def _cable_copy(tmp_path: Path, twice: bool = False) -> tuple[Path, Path]:
    (tmp_path / "specs").mkdir()
    (tmp_path / "meshes").mkdir()
    mesh = tmp_path / "meshes" / "mug.ply"
    shutil.copy(MESHES / "mug.ply", mesh)
    spec = tmp_path / "specs" / f"{CABLE}.yaml"
    text = (ROOT / "specs" / f"{CABLE}.yaml").read_text()
    assert CASTING in text
    if twice:  # a second obstacle of the same mesh
        text = text.replace(CASTING, CASTING + CASTING.replace("casting", "casting2").replace("-1.4, 1.0", "1.4, 1.0"))
    spec.write_text(text)
    return spec, mesh


def _box_bytes(extents, file_type: str) -> bytes:
    data = trimesh.creation.box(extents=extents).export(file_type=file_type)
    return data.encode() if isinstance(data, str) else data


def test_a_cable_obstacle_mesh_records_the_bytes_parsed(tmp_path, monkeypatch):
    spec, mesh = _cable_copy(tmp_path)
    old = mesh.read_bytes()
    _replace_after_parse(monkeypatch, {mesh: _box_bytes([0.5, 0.5, 0.5], "ply")})
    files = load_spec(spec).source.files
    assert mesh.read_bytes() != old
    assert files == ((str(tmp_path / "specs" / ".." / "meshes" / "mug.ply"), hashlib.sha256(old).hexdigest()),)


def test_two_obstacles_of_a_mesh_that_changed_between_their_reads_are_refused(tmp_path, monkeypatch):
    spec, mesh = _cable_copy(tmp_path, twice=True)
    _replace_after_parse(monkeypatch, {mesh: _box_bytes([0.5, 0.5, 0.5], "ply")})
    with pytest.raises(SpecError) as exc:
        load_spec(spec)
    (problem,) = exc.value.problems
    path = tmp_path / "specs" / ".." / "meshes" / "mug.ply"
    assert problem.field == "workspace.obstacles[2].mesh"  # [0] is the floor, [1] the first casting
    assert problem.message == f"mesh file {path} changed while it was read; run again"


def test_a_urdf_mesh_two_links_read_that_changed_between_the_reads_is_refused(tmp_path, monkeypatch):
    mesh = tmp_path / "block.stl"
    mesh.write_bytes(_box_bytes([0.05, 0.05, 0.05], "stl"))
    urdf = tmp_path / "two.urdf"
    collision = '<collision><geometry><mesh filename="block.stl"/></geometry></collision>'
    urdf.write_text(
        f'<robot name="two"><link name="a">{collision}</link><link name="b">{collision}</link>'
        '<joint name="j" type="fixed"><parent link="a"/><child link="b"/><origin xyz="0.1 0 0"/></joint></robot>\n')
    _replace_after_parse(monkeypatch, {mesh: _box_bytes([0.05, 0.05, 0.08], "stl")})
    with pytest.raises(MeshError) as exc:
        load_urdf_object(urdf, 1.0, spec_path="s.yaml")
    (problem,) = exc.value.problems
    assert problem.line() == (f"s.yaml: object.urdf: URDF {urdf}: link 'b' collision[0].mesh: "
                              f"mesh file {mesh} changed while it was read; run again")


@pytest.mark.parametrize("spec", ["specs/sampling/mug-antipodal.yaml", "specs/objects/pieces-antipodal.yaml",
                                  "specs/cable-eight-interference.yaml", "specs/mesh-box-frictionless.yaml"])
def test_an_unchanged_file_records_its_file_digest(spec):
    files = load_spec(ROOT / spec).source.files
    assert files and all(h == file_sha256(f) for f, h in files)


# -- every format parses from memory as from its path ----------------------------------------

def _formats(tmp_path: Path) -> list[Path]:
    """A watertight mesh in each format trimesh reads and writes here (with its side files)."""
    from PIL import Image

    ball = trimesh.creation.icosphere(subdivisions=3, radius=0.05)
    out = []

    def put(name: str, data) -> None:
        p = tmp_path / name
        p.write_bytes(data.encode() if isinstance(data, str) else data)
        out.append(p)

    put("binary.stl", ball.export(file_type="stl"))
    put("ascii.stl", ball.export(file_type="stl_ascii"))
    put("binary.ply", trimesh.exchange.ply.export_ply(ball, encoding="binary"))
    put("ascii.ply", trimesh.exchange.ply.export_ply(ball, encoding="ascii"))
    put("ball.off", ball.export(file_type="off"))
    put("ball.glb", ball.export(file_type="glb"))
    put("ball.obj", ball.export(file_type="obj"))
    for name in ("ball.gltf", "ball.3mf", "ball.dae"):  # external buffers; zip + xml; xml (when the writers import)
        try:
            ball.export(tmp_path / name)
        except Exception:  # pragma: no cover - an optional writer missing
            continue
        out.append(tmp_path / name)
    textured = tmp_path / "textured"  # an OBJ with mtllib, uv and a texture beside it
    textured.mkdir()
    box = trimesh.creation.box(extents=[0.1, 0.06, 0.04])
    box.visual = trimesh.visual.TextureVisuals(uv=np.random.default_rng(0).random((8, 2)), image=Image.new("RGB", (4, 4)))
    box.export(textured / "box.obj")
    out.append(textured / "box.obj")
    (tmp_path / "alone").mkdir()  # the same OBJ without its .mtl
    shutil.copy(textured / "box.obj", tmp_path / "alone" / "box.obj")
    out.append(tmp_path / "alone" / "box.obj")
    scene = trimesh.Scene()  # two materials: two geometries
    for i, (ext, x) in enumerate((([0.1, 0.06, 0.04], 0.0), ([0.05, 0.05, 0.05], 0.2))):
        b = trimesh.creation.box(extents=ext)
        b.apply_translation([x, 0, 0])
        b.visual = trimesh.visual.TextureVisuals(uv=np.full((8, 2), 0.3 * i), image=Image.new("RGB", (4, 4), (255 * i, 0, 0)))
        scene.add_geometry(b, f"part{i}")
    (tmp_path / "two").mkdir()
    scene.export(tmp_path / "two" / "two.obj")
    out.append(tmp_path / "two" / "two.obj")
    return out


def test_every_format_parses_from_memory_as_from_its_path(tmp_path):
    files = _formats(tmp_path) + [f for f in sorted(MESHES.iterdir()) if f.suffix not in (".md", ".urdf")]
    assert {f.suffix for f in files} >= {".stl", ".obj", ".ply", ".off", ".glb", ".gltf"}
    for f in files:
        ours = read_trimesh(f, ValueError)
        theirs = trimesh.load(str(f), force="mesh", process=True)
        assert ours.vertices.dtype == theirs.vertices.dtype and ours.faces.dtype == theirs.faces.dtype, f
        assert ours.vertices.tobytes() == theirs.vertices.tobytes(), f
        assert ours.faces.tobytes() == theirs.faces.tobytes(), f


def test_a_mesh_file_is_read_once(tmp_path, monkeypatch):
    mesh, ball, _ = _ball_and_box(tmp_path)
    calls = _replace_after_parse(monkeypatch, {})
    body = load_mesh(mesh, 1.0)
    assert len(calls) == 1 and isinstance(calls[0], io.BytesIO)  # parsed from the bytes read, not from the path
    assert body.digests == ((str(mesh), hashlib.sha256(ball).hexdigest()),)


def test_a_mesh_file_larger_than_the_limit_is_refused_before_it_is_read(tmp_path, monkeypatch):
    import graspcli.spec.meshes as meshes

    mesh, ball, _ = _ball_and_box(tmp_path)
    monkeypatch.setattr(meshes, "MAX_MESH_BYTES", len(ball) - 1)
    with pytest.raises(MeshError) as exc:
        load_mesh(mesh, 1.0)
    assert exc.value.problems[0].message == (f"mesh file of {len(ball)} bytes exceeds the limit of {len(ball) - 1} "
                                             f"bytes: {mesh}")


def test_a_fifo_named_as_a_mesh_is_refused_without_blocking(tmp_path):
    fifo = tmp_path / "pipe.stl"
    os.mkfifo(fifo)
    with pytest.raises(MeshError, match="not a regular file"):
        load_mesh(fifo, 1.0)


# -- malformed files say what is wrong ---------------------------------------------------

def _box_file(tmp_path: Path, name: str, data: bytes) -> Path:
    p = tmp_path / name
    p.write_bytes(data)
    return p


def _refused(path: Path) -> str:
    with pytest.raises(MeshError) as exc:
        load_mesh(path, 1.0)
    (problem,) = exc.value.problems
    return problem.message


def test_a_binary_stl_whose_header_count_is_wrong_says_so(tmp_path):
    data = bytearray(_box_bytes([0.1, 0.06, 0.04], "stl"))
    assert len(data) == 84 + 12 * 50
    data[80:84] = (6).to_bytes(4, "little")
    p = _box_file(tmp_path, "count.stl", bytes(data))
    assert _refused(p) == (f"mesh {p}: its binary STL header gives 6 triangles (384 bytes), but the file has "
                           "684 bytes (12 triangles): the file is cut short or its header's count is wrong")
    cut = _box_file(tmp_path, "cut.stl", bytes(_box_bytes([0.1, 0.06, 0.04], "stl")[:-20]))
    assert _refused(cut) == (f"mesh {cut}: its binary STL header gives 12 triangles (684 bytes), but the file has "
                             "664 bytes: the file is cut short or its header's count is wrong")


def test_a_broken_ascii_stl_still_says_it_has_no_triangles(tmp_path):
    p = _box_file(tmp_path, "ascii.stl", b"solid x\n" + b"facet normal 0 0 1\n" * 10)
    assert _refused(p) == f"mesh {p} has no triangles (unreadable or empty)"


def test_an_obj_face_of_vertex_zero_is_refused_at_its_line(tmp_path):
    text = _box_bytes([0.1, 0.06, 0.04], "obj").decode()
    lines = text.rstrip("\n").split("\n")
    p = _box_file(tmp_path, "zero.obj", ("\n".join(lines) + "\nf 0 1 2\n").encode())
    assert _refused(p) == (f"mesh {p}: line {len(lines) + 1}: 'f 0 1 2' refers to vertex 0, but OBJ numbers vertices "
                           "from 1 (and back from -1)")
    p = _box_file(tmp_path, "zero2.obj", ("\n".join(lines) + "\nf 3//1 2//1 00//1\n").encode())
    assert f"line {len(lines) + 1}: 'f 3//1 2//1 00//1' refers to vertex 0" in _refused(p)
    # an index that only ends in 0, texture and normal indices, a vertex coordinate of 0: all fine
    ok = _box_file(tmp_path, "ok.obj", ("v 0 0 0\nv 0 0 1\n" + "\n".join(lines) + "\nvt 0 0\nf 10 2 3\nf 4/1 5/1 6/1\n").encode())
    load_mesh(ok, 1.0)


def test_a_ply_with_fewer_elements_than_its_header_declares_is_refused_as_truncated(tmp_path):
    text = trimesh.exchange.ply.export_ply(trimesh.creation.box(extents=[0.1, 0.06, 0.04]), encoding="ascii")
    assert b"element face 12\n" in text
    p = _box_file(tmp_path, "faces.ply", text.replace(b"element face 12\n", b"element face 40\n"))
    assert _refused(p) == (f"mesh {p} is truncated: its PLY header declares 8 vertices and 40 faces, one line each "
                           "(48 lines), but the file has 20 lines after the header")
    p = _box_file(tmp_path, "cut.ply", text[:text.rindex(b"\n", 0, len(text) - 1) + 1])  # the last face cut off
    assert "but the file has 19 lines after the header" in _refused(p)
    p = _box_file(tmp_path, "vertices.ply", text.replace(b"element vertex 8\n", b"element vertex 9\n"))
    assert "declares 9 vertices and 12 faces, one line each (21 lines), but the file has 20 lines" in _refused(p)
    # data lines ended by CR alone count as trimesh counts them
    head = text.index(b"end_header\n") + len(b"end_header\n")
    mac = _box_file(tmp_path, "mac.ply", text[:head] + text[head:].replace(b"\n", b"\r"))
    assert len(load_mesh(mac, 1.0).mesh.faces) == 12
    body = load_mesh(_box_file(tmp_path, "ok.ply", text), 1.0)
    assert len(body.mesh.faces) == 12 and body.warnings == ()


# -- a mesh too small for trimesh's normals ------------------------------------------------

def test_a_mesh_scaled_below_the_size_of_a_normal_is_refused(tmp_path):
    mm = MESHES / "box-100x60x40mm.stl"
    with pytest.raises(MeshError) as exc:
        load_mesh(mm, 1e-9)
    (problem,) = exc.value.problems
    assert problem.message == (f"mesh {mm} is 1e-07 m across after scale 1e-09: its faces are too small for trimesh to "
                               "give them normals (each face's area is below 5e-14 m^2), so no contact can be placed "
                               "on it; check its units (if the file is in millimetres, set object.scale: 0.001)")
    body = load_mesh(mm, 1e-8)  # 1 µm across: tiny, yet its faces have normals (and a units warning)
    assert np.all(np.linalg.norm(body.mesh.face_normals, axis=1) > 0.99)


def test_analyze_of_a_mesh_too_small_for_normals_is_an_input_error(tmp_path):
    shutil.copy(MESHES / "box-100x60x40mm.stl", tmp_path / "box_mm.stl")
    spec = _grasp(tmp_path, {"mesh": "box_mm.stl", "scale": 1.0e-9})
    r = runner.invoke(app, ["analyze", str(spec), "-o", str(tmp_path / "out")])
    assert r.exit_code == 2, r.output
    assert "RuntimeWarning" not in r.output
    lines = [ln for ln in r.output.splitlines() if ": object.mesh: " in ln]
    assert len(lines) == 1 and "too small for trimesh to give them normals" in lines[0], r.output
