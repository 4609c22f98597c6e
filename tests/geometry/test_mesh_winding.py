"""Faces wound against their neighbours are flipped to agree (closed pieces outward), and said to be.

trimesh's ``is_watertight`` counts faces per edge only; a closed box with one
face wound the other way passes it, and that face's "inward" normal points
out of the box. Such a mesh is rewound on load; a surface whose winding can
never agree (one-sided) is not called watertight and is warned about.
"""
from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import pytest
import trimesh
import yaml
from typer.testing import CliRunner

from graspcli.geometry.mesh import clean_mesh, diagnose
from graspcli.sampling.surfaces import sampling_surface
from graspcli.spec.meshes import load_mesh

MESHES = Path(__file__).resolve().parents[2] / "meshes"
EXTENTS = np.array([0.1, 0.06, 0.04])


def _box_with_flipped_faces(select) -> trimesh.Trimesh:
    """A 100x60x40 mm box whose faces ``select(face_normals)`` are wound the other way."""
    m = trimesh.creation.box(EXTENTS)
    F = m.faces.copy()
    sel = select(m.face_normals)
    F[sel] = F[sel][:, ::-1]
    return trimesh.Trimesh(m.vertices, F, process=False)


def _plus_x(n):
    return n[:, 0] > 0.9


def _load(mesh: trimesh.Trimesh, tmp_path: Path, name: str = "flipface.stl"):
    f = tmp_path / name
    mesh.export(f)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no RuntimeWarning of trimesh's (a division by a zero volume) escapes
        return load_mesh(f, 1.0)


def _expected_inward(p):
    """The box's inward normals at surface points p (n, 3): minus the sign of the dominant axis."""
    ax = np.argmax(np.abs(p) / (EXTENTS / 2), axis=1)
    ref = np.zeros_like(p)
    ref[np.arange(len(p)), ax] = -np.sign(p[np.arange(len(p)), ax])
    return ref


def test_a_box_with_one_face_wound_the_other_way_is_rewound_with_a_warning(tmp_path):
    body = _load(_box_with_flipped_faces(_plus_x), tmp_path)
    assert any("mesh" in w and "2 faces were wound against their neighbours and were flipped" in w
               and "inconsistent" in w for w in body.warnings), body.warnings
    assert not any("encloses no volume" in w for w in body.warnings)
    assert body.mesh.is_winding_consistent and body.watertight and body.describe()["watertight"] is True
    np.testing.assert_allclose(body.volume, np.prod(EXTENTS), rtol=1e-6)  # float32 vertices (STL)
    np.testing.assert_allclose(body.centroid, 0.0, atol=1e-12)


def test_every_sampled_and_ray_hit_normal_of_the_rewound_box_points_inward(tmp_path):
    body = _load(_box_with_flipped_faces(_plus_x), tmp_path)
    surface = sampling_surface(body)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        p, n, tips = surface.sample(np.random.default_rng(2), 400)
        assert np.all(np.einsum("ij,ij->i", n, _expected_inward(p)) > 0.999)
        assert np.all(np.einsum("ij,ij->i", tips, _expected_inward(p)) > 0.999)
        assert np.any(p[:, 0] > 0.05 - 1e-9)  # the face that was flipped is sampled too
        # rays from the centre leave through every face, +x included, across a face whose inward normal faces back
        d = np.random.default_rng(3).normal(size=(300, 3))
        hit, q, hn, _ = surface.exit_hits(np.zeros((300, 3)), d)
    assert hit.all()
    assert np.all(np.einsum("ij,ij->i", hn, _expected_inward(q)) > 0.999)
    assert np.any(q[:, 0] > 0.05 - 1e-9)


@pytest.mark.parametrize("select, flipped", [
    (lambda n: ~_plus_x(n), 10),  # all but +x wound inward: the box is wound outward, like its +x face
    (lambda n: np.arange(len(n)) % 3 == 0, 4),  # 4 of 12 triangles scattered over the faces
])
def test_the_closed_piece_ends_up_outward_whichever_side_had_more_faces(tmp_path, select, flipped):
    body = _load(_box_with_flipped_faces(select), tmp_path)
    n = body.inward_face_normals
    np.testing.assert_allclose(n, -trimesh.creation.box(EXTENTS).face_normals, atol=1e-12)
    assert body.volume > 0
    assert any(f"{flipped} faces were wound against their neighbours" in w for w in body.warnings), body.warnings


def test_each_piece_of_a_multi_piece_mesh_is_rewound_alone(tmp_path):
    a = _box_with_flipped_faces(_plus_x)
    b = trimesh.creation.box(EXTENTS)
    b.invert()  # consistently wound, but inward: turned outward as a closed piece
    b.apply_translation([0.3, 0.0, 0.0])  # apart from the first: left as two pieces
    body = _load(trimesh.util.concatenate([a, b]), tmp_path, "two.ply")
    assert body.mesh.is_winding_consistent
    c = body.mesh.triangles_center
    assert np.all(body.contains(c + 1e-3 * body.inward_face_normals))
    assert any("2 faces were wound against their neighbours" in w for w in body.warnings), body.warnings
    assert any("1 closed piece" in w and "wound inward" in w for w in body.warnings), body.warnings
    np.testing.assert_allclose(body.volume, 2 * np.prod(EXTENTS), rtol=1e-6)  # float32 vertices


def test_an_open_surface_keeps_the_winding_of_most_of_its_area():
    m = trimesh.creation.box(EXTENTS)
    keep = ~(m.face_normals[:, 2] > 0.9)  # no lid
    F = m.faces[keep].copy()
    F[0] = F[0][::-1]
    open_box = trimesh.Trimesh(m.vertices, F, process=False)
    mesh, dropped, flipped = clean_mesh(open_box)
    assert mesh.is_winding_consistent and not mesh.is_watertight
    np.testing.assert_array_equal(mesh.faces, m.faces[keep])
    d = diagnose(mesh, label="mesh lidless", flipped=flipped)
    assert "mesh lidless: 1 faces were wound against their neighbours and were flipped" in d.warnings[0]
    assert any("not watertight" in w for w in d.warnings)


def _projective_plane() -> trimesh.Trimesh:
    """The 6-vertex triangulation of the projective plane: closed (two faces per edge), one-sided."""
    F = [[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 5], [0, 5, 1], [1, 2, 4], [2, 3, 5], [3, 4, 1], [4, 5, 2], [5, 1, 3]]
    V = np.random.default_rng(0).normal(scale=0.03, size=(6, 3))
    return trimesh.Trimesh(V, F, process=False)


def _moebius(n: int = 24) -> trimesh.Trimesh:
    t = 2 * np.pi * np.arange(n) / n
    radial = np.stack((np.cos(t), np.sin(t), 0 * t), axis=1)
    across = np.cos(t / 2)[:, None] * radial + np.sin(t / 2)[:, None] * [0, 0, 1]
    V = np.vstack((0.05 * radial + 0.01 * across, 0.05 * radial - 0.01 * across))
    a, b = np.arange(n), n + np.arange(n)
    a1, b1 = np.roll(a, -1), np.roll(b, -1)
    a1[-1], b1[-1] = b[0], a[0]  # the half twist: the top rim joins the bottom one
    F = np.vstack((np.stack((a, b, b1), axis=1), np.stack((a, b1, a1), axis=1)))
    return trimesh.Trimesh(V, F, process=False)


@pytest.mark.parametrize("make", [_projective_plane, _moebius])
def test_a_one_sided_surface_is_left_as_it_is_and_not_called_watertight(make):
    m = make()
    faces = m.faces.copy()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        mesh, _, flipped = clean_mesh(m)
        d = diagnose(mesh, label="mesh odd", flipped=flipped)
    np.testing.assert_array_equal(mesh.faces, faces)
    assert not d.watertight and not d.volume_trusted and not d.com_trusted
    (w,) = [w for w in d.warnings if "cannot be made consistent" in w]
    assert w.startswith("mesh odd: ") and "normals may point out of the object" in w
    assert not any("were flipped" in w for w in d.warnings)


def test_a_closed_surface_enclosing_no_volume_raises_no_runtime_warning(tmp_path):
    V = np.array([[0, 0, 0], [0.1, 0, 0], [0.1, 0.06, 0], [0, 0.06, 0.0]])
    sheet = trimesh.Trimesh(V, [[0, 1, 2], [0, 2, 3], [1, 0, 3], [1, 3, 2]], process=False)  # two sides, split apart
    body = _load(sheet, tmp_path, "sheet.stl")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert body.watertight and body.volume == 0.0
        np.testing.assert_allclose(body.centroid, [0.05, 0.03, 0.0], atol=1e-9)  # the area centroid
    assert body.warnings == (f"mesh {tmp_path / 'sheet.stl'} encloses no volume: its volume and centre of mass "
                             "cannot be trusted",)


def test_diagnosis_of_an_unrepaired_inconsistent_box_is_not_watertight():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        d = diagnose(_box_with_flipped_faces(_plus_x), label="mesh raw")
    assert not d.watertight and not d.volume_trusted
    assert any(w.startswith("mesh raw: its faces are wound inconsistently") for w in d.warnings), d.warnings


@pytest.mark.parametrize("name", ["box.stl", "cylinder.obj", "mug.ply", "torus.off", "polyhedron.glb", "bracket_mm.stl"])
def test_consistently_wound_meshes_are_not_touched(name):
    m = trimesh.load(MESHES / name, force="mesh")
    faces = m.faces.copy()
    mesh, dropped, flipped = clean_mesh(m)
    assert not flipped and dropped == 0
    np.testing.assert_array_equal(mesh.faces, faces)


def test_analyze_reports_no_outward_contact_on_the_rewound_box(tmp_path):
    from graspcli.cli.app import app

    _box_with_flipped_faces(_plus_x).export(tmp_path / "flipface.stl")
    spec = tmp_path / "flip.yaml"
    spec.write_text(yaml.safe_dump({
        "name": "flip", "object": {"mesh": "flipface.stl", "mass": 0.2}, "defaults": {"model": "point", "mu": 0.5},
        "sampling": {"method": "surface", "fingers": 4, "candidates": 400, "keep": 50, "seed": 2, "finger_radius": 0.0},
        "analysis": {"quality": ["min_singular"]},
    }))
    res = CliRunner().invoke(app, ["analyze", str(spec), "-o", str(tmp_path / "out")])
    assert res.exit_code == 0, res.output
    assert "RuntimeWarning" not in res.output
    assert "2 faces were wound against their neighbours and were flipped" in res.output
    r = json.loads((tmp_path / "out" / "flip.report.json").read_text())
    assert r["object"]["watertight"] is True
    p = np.array([c["position"] for g in r["grasps"] for c in g["contacts"]])
    n = np.array([c["normal"] for g in r["grasps"] for c in g["contacts"]])
    assert len(p) == 200 and np.any(p[:, 0] > 0.05 - 1e-9)
    assert np.all(np.einsum("ij,ij->i", n, _expected_inward(p)) > 0.99)
