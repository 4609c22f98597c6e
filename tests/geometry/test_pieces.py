"""Objects made of overlapping convex pieces: the surface is the union's boundary.

The fixture ``meshes/pieces_mm.obj`` (two boxes and a 64-sided cylinder written
as one file without a union, as convex decompositions are shipped) has a known
internal area (``scripts/make_meshes.py``). Every check of the solid below uses
the generalised winding number of the *input pieces*, independent of the union.
"""
from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest
import trimesh
import yaml
from typer.testing import CliRunner

from graspcli.cli.app import app
from graspcli.geometry.mesh import MeshBody
from graspcli.geometry.pieces import internal_face_mask, union_of_pieces, winding_numbers
from graspcli.sampling.collision import FingertipChecker
from graspcli.sampling.pipeline import ContactSpec, SamplingRequest, sample_candidates
from graspcli.sampling.surfaces import sampling_surface
from graspcli.spec.meshes import load_mesh, load_urdf_object

from conftest import ROOT

MESHES = ROOT / "meshes"
PIECES = MESHES / "pieces_mm.obj"
URDF = MESHES / "pieces.urdf"
SCALE = 1e-3


def _script():
    spec = importlib.util.spec_from_file_location("make_meshes", ROOT / "scripts" / "make_meshes.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


MK = _script()


@pytest.fixture(scope="module")
def pieces_solid():
    """The input pieces in metres, concatenated (winding number = pieces containing a point)."""
    parts = MK.pieces_parts()
    for p in parts:
        p.apply_scale(SCALE)
    return trimesh.util.concatenate(parts)


@pytest.fixture(scope="module")
def body():
    return load_mesh(PIECES, SCALE)


def _inside(solid, points):
    return winding_numbers(solid.vertices, solid.faces, points) > 0.5


def test_shipped_fixture_is_what_the_script_makes(tmp_path):
    made = MK.pieces_mm()
    shipped = trimesh.load(PIECES, force="mesh", process=False)
    assert np.array_equal(np.asarray(shipped.faces), np.asarray(made.faces))
    assert np.allclose(shipped.vertices, made.vertices, rtol=0, atol=1e-7)  # OBJ keeps 8 decimals [mm]
    assert URDF.read_text() == MK.URDF_OBJECT


def test_winding_numbers_count_the_pieces(pieces_solid):
    pts = np.array([[0.0, 0.0, 0.0],      # first box only
                    [0.02, 0.0, 0.0],     # both boxes
                    [0.02, 0.03, 0.0],    # second box only
                    [-0.025, 0.0, 0.01],  # first box and the cylinder
                    [0.0, 0.0, 0.05]])    # outside
    assert np.allclose(winding_numbers(pieces_solid.vertices, pieces_solid.faces, pts), [1, 2, 1, 2, 0], atol=1e-9)


def test_union_has_the_known_internal_area_and_volume(body, pieces_solid):
    rec = body.describe()["pieces"]
    assert rec["count"] == 3 and rec["union"] == "manifold3d" and rec["faces_in"] == 280
    known = MK.pieces_internal_area_mm2() * SCALE**2
    assert rec["internal_area"] == pytest.approx(known, rel=1e-9)
    assert rec["internal_area_fraction"] == pytest.approx(known / pieces_solid.area, rel=1e-9)
    m = body.mesh
    assert m.is_watertight and len(m.split(only_watertight=False)) == 1
    n, r = MK.PIECE_SECTIONS, 10.0
    polygon = 0.5 * n * r * r * np.sin(2 * np.pi / n)
    volume = (80 * 40 * 40 + 30 * 80 * 30 - 30 * 40 * 30 + polygon * (50 - 30)) * SCALE**3
    assert body.volume == pytest.approx(volume, rel=1e-9)
    # the raw pieces double-count their overlaps
    assert pieces_solid.volume > 1.2 * volume
    # the internal-face count: faces whose outer side lies inside another piece
    assert rec["internal_faces"] == int(internal_face_mask(MK.pieces_parts(), 1e-6).sum()) == 138


def test_face_filter_fallback_drops_the_same_faces(pieces_solid):
    merged = union_of_pieces(pieces_solid.copy(), engine="face-filter")
    assert merged.engine == "face-filter" and merged.internal_faces == 138
    assert len(merged.mesh.faces) == 280 - 138
    # no kept face is buried: a point just outside each kept face is outside every piece
    probe = merged.mesh.triangles_center + 1e-7 * merged.mesh.face_normals
    assert not _inside(pieces_solid, probe).any()
    # containment comes from the pieces, since the kept faces are not closed
    b = MeshBody(merged.mesh, solid=merged.solid)
    assert b.solid_contains([[0.02, 0.0, 0.0], [0.0, 0.0, 0.05]]).tolist() == [True, False]


def test_single_body_and_apart_pieces_are_untouched():
    box = trimesh.creation.box(extents=(0.1, 0.06, 0.04))
    r = union_of_pieces(box)
    assert not r.merged and r.mesh is box
    far = trimesh.creation.box(extents=(0.02, 0.02, 0.02))
    far.apply_translation((0.2, 0, 0))
    two = trimesh.util.concatenate([box, far])
    r = union_of_pieces(two)
    assert not r.merged and r.pieces == 2 and r.mesh is two


def _buried(solid, points, normals, delta=1e-6):
    """Sampled contacts whose outer side is inside the solid, and normals not pointing into it."""
    outside, inside = points - delta * normals, points + delta * normals
    return _inside(solid, outside), ~_inside(solid, inside)


@pytest.mark.parametrize("method", ["surface", "antipodal"])
def test_no_sampled_contact_is_buried_and_every_normal_points_in(method, body, pieces_solid):
    surface = sampling_surface(body)
    req = SamplingRequest(method, 2, 400, 10, 0, 0.0)
    c = sample_candidates(surface, req, ContactSpec(mu=0.8))
    assert c.n > 100
    P, N = c.points.reshape(-1, 3), c.normals.reshape(-1, 3)
    buried, outward = _buried(pieces_solid, P, N)
    assert not buried.any() and not outward.any()


@pytest.mark.parametrize("name, scale", [("pieces_mm.obj", SCALE), ("bracket_mm.stl", SCALE), ("torus.off", 1.0)])
@pytest.mark.parametrize("smooth", [False, True])
def test_every_sampled_normal_points_into_the_solid(name, scale, smooth):
    body = load_mesh(MESHES / name, scale)
    surface = sampling_surface(body, smooth_normals=smooth)
    c = sample_candidates(surface, SamplingRequest("antipodal", 2, 60, 10, 0, 0.0), ContactSpec(mu=0.8))
    P, N = c.points.reshape(-1, 3), c.normals.reshape(-1, 3)
    m = body.mesh
    delta = 1e-6 * body.diagonal
    w_in = winding_numbers(m.vertices, m.faces, P + delta * N)
    w_out = winding_numbers(m.vertices, m.faces, P - delta * N)
    assert np.all(w_in > 0.5) and np.all(w_out < 0.5), (name, smooth)


def test_the_raw_pieces_would_bury_contacts(pieces_solid):
    """The same test catches the bug: sampling the pieces' own triangles buries ~29 % of the contacts."""
    raw = MeshBody(pieces_solid)
    c = sample_candidates(sampling_surface(raw), SamplingRequest("surface", 2, 400, 10, 0, 0.0), ContactSpec())
    buried, _ = _buried(pieces_solid, c.points.reshape(-1, 3), c.normals.reshape(-1, 3))
    assert 0.15 < buried.mean() < 0.45


def test_fingertip_inside_the_solid_is_a_collision(body, pieces_solid):
    # a 5 mm fingertip wholly inside the first box, 10 mm from every face: fcl meets no triangle
    centre = np.array([[-0.01, 0.0, -0.005]])
    raw_bvh = sampling_surface(MeshBody(pieces_solid)).collision_geometry()
    assert not FingertipChecker(raw_bvh, 0.005).hits_object(centre)[0]
    inside = lambda p: _inside(pieces_solid, p)
    assert FingertipChecker(raw_bvh, 0.005, inside=inside).hits_object(centre)[0]
    s = sampling_surface(body)
    assert FingertipChecker(s.collision_geometry(), 0.005, inside=s.solid_contains).hits_object(centre)[0]
    assert not FingertipChecker(s.collision_geometry(), 0.005, inside=s.solid_contains).hits_object([[0, 0, 0.1]])[0]


def _spec(tmp_path: Path, obj: dict, **over) -> Path:
    doc = {
        "name": "pieces",
        "object": {"mass": 0.2, **obj},
        "defaults": {"model": "soft", "mu": 0.6, "mu_torsion": 0.004},
        "sampling": {"method": "antipodal", "fingers": 2, "candidates": 60, "keep": 5, "seed": 1, "finger_radius": 0.005},
        "analysis": {"quality": ["min_singular"]},
        **over,
    }
    path = tmp_path / "pieces.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


def test_urdf_object_end_to_end(tmp_path, pieces_solid):
    spec = _spec(tmp_path, {"urdf": str(URDF)})
    res = CliRunner().invoke(app, ["analyze", str(spec), "-o", str(tmp_path / "out")])
    assert res.exit_code == 0, res.output
    r = json.loads((tmp_path / "out" / "pieces.report.json").read_text())
    obj = r["object"]
    assert obj["urdf"] == str(URDF) and obj["geometry"] == "collision" and obj["link"] == "base_link"
    assert obj["mesh"] == str(PIECES)  # the one mesh the URDF names
    assert obj["elements"][0]["mesh_scale"] == [0.001, 0.001, 0.001]
    assert obj["pieces"]["internal_faces"] == 138
    assert [w for w in r["warnings"] if "overlapping pieces" in w]
    assert r["grasps"] and all(g["force_closure"] for g in r["grasps"])
    P = np.array([c["position"] for g in r["grasps"] for c in g["contacts"]])
    N = np.array([c["normal"] for g in r["grasps"] for c in g["contacts"]])
    buried, outward = _buried(pieces_solid, P, N)
    assert not buried.any() and not outward.any()
    tips = P - 0.005 * N  # fingertip centres clear of the solid, by the union's own distance
    assert not _inside(pieces_solid, tips).any()
    assert np.all(trimesh.proximity.signed_distance(pieces_solid, tips) < 0)  # trimesh: negative outside


def test_urdf_origin_scale_and_primitives(tmp_path):
    (tmp_path / "m.obj").write_text(PIECES.read_text())
    (tmp_path / "o.urdf").write_text("""<robot name="o">
  <link name="a">
    <collision><origin xyz="0.1 0 0" rpy="0 0 1.5707963267948966"/>
      <geometry><mesh filename="package://objects/m.obj" scale="0.001 0.002 0.001"/></geometry></collision>
  </link>
  <link name="b"><collision><geometry><box size="0.01 0.01 0.01"/></geometry></collision></link>
  <joint name="j" type="fixed"><parent link="a"/><child link="b"/><origin xyz="0.1 0.0 0.05"/></joint>
</robot>""")
    b = load_urdf_object(tmp_path / "o.urdf", 1.0)
    assert [e["link"] for e in b.describe()["elements"]] == ["a", "b"]
    lo, hi = b.mesh.bounds
    # the pieces rotated 90° about z (y scaled 2x: 160 mm → along x), shifted 0.1 m; the box at (0.1, 0, 0.05)
    assert np.allclose(lo, [0.1 - 0.08, -0.04, -0.02], atol=1e-9)
    assert np.allclose(hi, [0.1 + 0.08, 0.04, 0.055], atol=1e-9)
    assert str(tmp_path / "m.obj") in b.files


@pytest.mark.parametrize("text, words", [
    ("<robot name='o'><link name='a'/></robot>", "has no <collision> or <visual> geometry"),
    ("<robot name='o'><link name='a'><visual><geometry><mesh filename='nope.obj'/></geometry></visual></link></robot>",
     "mesh file 'nope.obj' not found"),
    ("<robot name='o'><link name='a'><collision><geometry><mesh filename='m.obj' scale='1 -1 1'/></geometry></collision></link></robot>",
     "expected scale="),
    ("<robot><link", "does not parse"),
])
def test_bad_urdf_objects_are_one_line(tmp_path, text, words):
    (tmp_path / "m.obj").write_text(PIECES.read_text())
    (tmp_path / "o.urdf").write_text(text)
    spec = _spec(tmp_path, {"urdf": "o.urdf"})
    res = CliRunner().invoke(app, ["validate", str(spec)])
    assert res.exit_code == 2
    lines = [ln for ln in res.output.splitlines() if "object.urdf:" in ln]
    assert len(lines) == 1 and words in lines[0], res.output


def test_urdf_and_mesh_together_is_refused(tmp_path):
    spec = _spec(tmp_path, {"urdf": str(URDF), "mesh": str(PIECES)})
    res = CliRunner().invoke(app, ["validate", str(spec)])
    assert res.exit_code == 2 and "object: expected exactly one of 'mesh' or 'shape' (or 'urdf')" in res.output


def test_pieces_sharing_vertices_are_kept_apart(tmp_path):
    """Two unit-cube hulls meeting on a cut plane (shared vertices), as one OBJ of two objects."""
    a = trimesh.creation.box(extents=(1, 1, 1))
    b = trimesh.creation.box(extents=(1, 1, 1))
    b.apply_translation((1, 0, 0))
    lines, off = [], 0
    for i, m in enumerate((a, b)):
        lines.append(f"o hull{i}")
        lines += [f"v {x:.17g} {y:.17g} {z:.17g}" for x, y, z in m.vertices]
        lines += [f"f {f[0] + 1 + off} {f[1] + 1 + off} {f[2] + 1 + off}" for f in m.faces]
        off += len(m.vertices)
    path = tmp_path / "hulls.obj"
    path.write_text("\n".join(lines) + "\n")
    merged = trimesh.load(path, force="mesh", process=True)
    assert not merged.is_watertight  # what trimesh alone makes of it: one non-manifold part
    body = load_mesh(path, 0.01)
    rec = body.describe()["pieces"]
    assert rec["count"] == 2 and rec["union"] == "manifold3d" and rec["internal_faces"] == 4
    assert rec["internal_area"] == pytest.approx(2 * 0.01**2, rel=1e-12)  # the shared face, once per hull
    assert body.watertight and body.volume == pytest.approx(2e-6, rel=1e-12)
    assert np.allclose(body.mesh.bounds, [[-0.005, -0.005, -0.005], [0.015, 0.005, 0.005]])
