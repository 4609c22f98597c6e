"""Meshes: the shipped objects, every format, scale, and the warnings for defective meshes."""
from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh

from graspcli.errors import MeshError
from graspcli.spec.meshes import load_mesh

ROOT = Path(__file__).resolve().parents[2]
MESHES = ROOT / "meshes"
SHIPPED = ["box.stl", "cylinder.obj", "mug.ply", "torus.off", "polyhedron.glb", "bracket_mm.stl"]


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_meshes_load_watertight_without_warnings(name):
    body = load_mesh(MESHES / name, 0.001 if name.endswith("_mm.stl") else 1.0)
    assert body.watertight and body.volume > 0
    assert body.warnings == ()
    assert 0.02 < body.diagonal < 0.2  # metres, after scale


def test_formats_cover_the_contract():
    assert {Path(n).suffix for n in SHIPPED} >= {".stl", ".obj", ".ply", ".off", ".glb"}


def test_box_mesh_matches_its_closed_form():
    body = load_mesh(MESHES / "box.stl", 1.0)
    np.testing.assert_allclose(body.volume, 0.10 * 0.06 * 0.04, rtol=1e-6)
    np.testing.assert_allclose(body.centroid, 0.0, atol=1e-9)


def test_millimetre_file_with_scale():
    mm = load_mesh(MESHES / "bracket_mm.stl", 1.0)
    m = load_mesh(MESHES / "bracket_mm.stl", 0.001)
    np.testing.assert_allclose(m.mesh.extents, mm.mesh.extents * 0.001, rtol=1e-12)
    np.testing.assert_allclose(m.volume, mm.volume * 1e-9, rtol=1e-9)


def test_open_mesh_warns_that_volume_and_com_cannot_be_trusted(tmp_path):
    box = trimesh.creation.box((1, 1, 1))
    open_box = trimesh.Trimesh(box.vertices, box.faces[:-2], process=False)
    f = tmp_path / "open.obj"
    open_box.export(f)
    body = load_mesh(f, 1.0)
    assert not body.watertight
    assert any("not watertight" in w and "cannot be trusted" in w for w in body.warnings)
    assert np.isnan(body.volume)


def test_inward_wound_mesh_is_flipped_with_a_warning(tmp_path):
    box = trimesh.creation.box((0.1, 0.1, 0.1))
    box.invert()
    f = tmp_path / "inverted.stl"
    box.export(f)
    body = load_mesh(f, 1.0)
    assert body.volume > 0
    assert any("wound inward" in w for w in body.warnings)
    # inward normals really point inside: a step along them from a face centre stays in the box
    c = body.mesh.triangles_center
    assert np.all(body.contains(c + 1e-3 * body.inward_face_normals))


def test_degenerate_faces_are_dropped_with_a_warning(tmp_path):
    box = trimesh.creation.box((0.1, 0.1, 0.1))
    v = np.vstack((box.vertices, [[0.2, 0.2, 0.2], [0.3, 0.3, 0.3], [0.4, 0.4, 0.4]]))  # collinear
    f = np.vstack((box.faces, [[8, 9, 10]]))
    path = tmp_path / "sliver.ply"
    trimesh.Trimesh(v, f, process=False).export(path)
    body = load_mesh(path, 1.0)
    assert len(body.mesh.faces) == 12
    assert any("degenerate" in w for w in body.warnings)
    assert body.watertight


@pytest.mark.parametrize("content, message", [(b"", "empty"), (b"solid nothing\nendsolid nothing\n", "no triangles")])
def test_empty_meshes_are_errors(tmp_path, content, message):
    f = tmp_path / "bad.stl"
    f.write_bytes(content)
    with pytest.raises(MeshError, match=message):
        load_mesh(f, 1.0)


def test_missing_mesh_is_an_error(tmp_path):
    with pytest.raises(MeshError, match="not found"):
        load_mesh(tmp_path / "nope.stl", 1.0)


@pytest.mark.skipif(importlib.util.find_spec("manifold3d") is None, reason="manifold3d (extra 'meshes') not installed")
def test_generator_script_rebuilds_the_shipped_meshes(tmp_path):
    sys.path.insert(0, str(ROOT / "scripts"))
    try:
        import make_meshes
    finally:
        sys.path.pop(0)
    made = make_meshes.build(tmp_path)
    assert sorted(made) == sorted(SHIPPED)
    for name in SHIPPED:
        shipped = trimesh.load(MESHES / name, force="mesh")
        np.testing.assert_allclose(shipped.volume, made[name].volume, rtol=1e-5)
        np.testing.assert_allclose(shipped.bounds, made[name].bounds, atol=1e-6 * max(1.0, np.abs(shipped.bounds).max()))


def test_a_urdf_object_that_does_not_parse_is_one_located_problem(tmp_path):
    from graspcli.spec.meshes import load_urdf_object

    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='r'><link name='a'></robot>\n")
    with pytest.raises(MeshError) as exc:
        load_urdf_object(bad, 1.0, spec_path="s.yaml")
    (problem,) = exc.value.problems
    assert problem.line() == f"s.yaml: object.urdf: URDF {bad} does not parse: line 1, column 34"
