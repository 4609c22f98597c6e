"""Bad mesh and contact input: outward normals, upside-down feet, wrong units, NaN vertices.

Each is answered the way the README's limits say: an outward normal or a foot
that cannot carry weight is exit 2 with one located line; a mesh whose size or
density is implausible for a graspable object is a warning in the report and
one stderr line; NaN or infinite vertices are an input error naming the file.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import trimesh
import yaml
from typer.testing import CliRunner

from graspcli.cli.app import app
from graspcli.geometry.normals import inward_normal_deviation
from graspcli.geometry.primitives import Box, Cylinder, Ellipsoid, Sphere
from graspcli.spec.meshes import load_mesh

from conftest import ROOT

MESHES = ROOT / "meshes"


def _write(tmp_path: Path, doc: dict, name: str = "s") -> Path:
    p = tmp_path / f"{name}.yaml"
    p.write_text(yaml.safe_dump(doc))
    return p


def _run(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def _problem_lines(output: str, field: str) -> list[str]:
    return [ln for ln in output.splitlines() if f": {field}: " in ln]


# -- normals pointing out of the object --------------------------------------------------

def _box_grasp(thumb_normal, **obj) -> dict:
    return {
        "object": {"shape": {"box": [0.1, 0.06, 0.04]}, "mass": 0.3, **obj},
        "defaults": {"model": "point", "mu": 0.5},
        "contacts": [{"position": [0, -0.03, 0], "normal": [0, 1, 0]},
                     {"position": [0, 0.03, 0], "normal": thumb_normal}],
    }


def test_box_thumb_pointing_out_is_refused(tmp_path):
    res = _run("validate", _write(tmp_path, _box_grasp([0, 1, 0])))  # on the +y face, pointing out
    assert res.exit_code == 2, res.output
    lines = _problem_lines(res.output, "contacts[1].normal")
    assert len(lines) == 1 and "180° from the surface's inward normal [0.0, -1.0, 0.0]" in lines[0], res.output
    assert "tolerance 30°" in lines[0] and "object.normal_tolerance" in lines[0]
    assert not _problem_lines(res.output, "contacts[0].normal")


def test_normal_tolerance_is_stated_and_settable(tmp_path):
    tilted = [0.0, -float(np.cos(np.radians(40))), float(np.sin(np.radians(40)))]  # 40° off the -y inward normal
    res = _run("validate", _write(tmp_path, _box_grasp(tilted)))
    assert res.exit_code == 2 and "is 40° from" in _problem_lines(res.output, "contacts[1].normal")[0], res.output
    res = _run("validate", _write(tmp_path, _box_grasp(tilted, normal_tolerance=45)))
    assert res.exit_code == 0, res.output


def test_outward_normal_was_a_confident_negative_verdict(tmp_path):
    """What the user met before: the same grasp with the thumb's normal right is force closure."""
    spec = _box_grasp([0, -1, 0])
    spec["defaults"] = {"model": "soft", "mu": 0.5, "mu_torsion": 0.005}
    res = _run("analyze", _write(tmp_path, spec), "-o", tmp_path / "out")
    assert res.exit_code == 0, res.output
    r = json.loads((tmp_path / "out" / "s.report.json").read_text())
    assert r["grasps"][0]["force_closure"] is True and r["warnings"] == []


@pytest.mark.parametrize("body, point, normal, angle", [
    (Box((0.1, 0.06, 0.04)), [0.05, 0.03, 0.0], [-1, -1, 0], 0.0),     # an edge: the bisector
    (Box((0.1, 0.06, 0.04)), [0.05, 0.03, 0.0], [-1, 0, 0], 0.0),      # an edge: either face
    (Box((0.1, 0.06, 0.04)), [0.05, 0.03, 0.02], [-1, -1, -1], 0.0),   # a corner: the diagonal
    (Box((0.1, 0.06, 0.04)), [0.05, 0.0, 0.0], [1, 0, 0], 180.0),
    (Box((0.1, 0.06)), [0.0, 0.03], [0, 1], 180.0),                    # planar rectangle
    (Sphere(0.05), [0.0, 0.0, 0.05], [0, 0, 1], 180.0),
    (Sphere(0.05, dim=2), [0.05, 0.0], [-1, 0], 0.0),                  # planar disk
    (Sphere(0.05, dim=2), [0.05, 0.0], [-1, 1], 45.0),
    (Ellipsoid((0.1, 0.05, 0.03)), [0.1, 0.0, 0.0], [-np.cos(0.5), np.sin(0.5), 0], np.degrees(0.5)),
    (Cylinder(0.03, 0.12), [0.03, 0.0, 0.0], [1, 0, 0], 180.0),
    (Cylinder(0.03, 0.12), [0.0, 0.03, 0.06], [0, -1, -1], 0.0),      # the rim: the bisector
    (Cylinder(0.03, 0.12), [0.0, 0.0, -0.06], [0, 0, 1], 0.0),
])
def test_primitive_inward_normals_in_closed_form(body, point, normal, angle):
    a, _ = inward_normal_deviation(body, [point], [normal], 1e-6)
    assert np.degrees(a[0]) == pytest.approx(angle, abs=1e-6)


def test_mesh_normals_from_faces_edges_and_vertices():
    body = load_mesh(MESHES / "box.stl", 1.0)  # 0.10 x 0.06 x 0.04, two triangles per face
    pts = [[0.0, 0.0, 0.02], [0.05, 0.03, 0.0], [0.05, 0.03, 0.02], [0.01, 0.0, 0.02]]
    nrm = [[0, 0, -1], [-1, -1, 0], [-1, -1, -1], [0, 0, 1]]
    a, nearest = inward_normal_deviation(body, pts, nrm, 1e-4)
    assert np.degrees(a) == pytest.approx([0, 0, 0, 180], abs=1e-6)
    assert np.allclose(nearest[3], [0, 0, -1])
    # a tessellated cylinder: the exact radial normal is within half a facet angle (2.8°) of a face
    cyl = load_mesh(MESHES / "cylinder.obj", 1.0)
    th = np.linspace(0, 2 * np.pi, 7)[:-1]
    P = np.stack((0.03 * np.cos(th), 0.03 * np.sin(th), np.zeros_like(th)), axis=1)
    a, _ = inward_normal_deviation(cyl, P, -P, 1.2e-4)
    assert np.degrees(a).max() < 2.9


def test_normal_problems_come_with_other_problems(tmp_path):
    doc = _box_grasp([0, 1, 0])
    doc["analysis"] = {"quality": ["epsilon_l3"]}
    doc["contacts"].append({"position": [0, 0, 0.5], "normal": [0, 0, 1]})  # off the surface: no normal verdict
    res = _run("validate", _write(tmp_path, doc))
    assert res.exit_code == 2
    assert len(_problem_lines(res.output, "contacts[1].normal")) == 1
    assert len(_problem_lines(res.output, "contacts[2].position")) == 1 and not _problem_lines(res.output, "contacts[2].normal")
    assert len(_problem_lines(res.output, "analysis.quality[0]")) == 1


def test_mesh_contact_pointing_out_is_refused(tmp_path):
    doc = {"object": {"mesh": str(MESHES / "box-100x60x40mm.stl"), "scale": 0.001, "mass": 0.25},
           "defaults": {"model": "point", "mu": 0.5},
           "contacts": [{"position": [-0.05, 0, 0], "normal": [1, 0, 0]},
                        {"position": [0.05, 0, 0], "normal": [1, 0, 0]}]}
    res = _run("validate", _write(tmp_path, doc))
    assert res.exit_code == 2
    lines = _problem_lines(res.output, "contacts[1].normal")
    assert len(lines) == 1 and "180°" in lines[0], res.output
    assert not _problem_lines(res.output, "contacts[0].normal")


# -- feet -------------------------------------------------------------------------------

def _stance(normals, gravity=None) -> dict:
    feet = [{"name": n, "position": p, "normal": nn, "mu": 0.6}
            for n, p, nn in zip(["FL", "FR", "HL", "HR"], [[0.2, 0.15, 0], [0.2, -0.15, 0], [-0.2, 0.15, 0], [-0.2, -0.15, 0]], normals)]
    doc = {"system": "legged", "body": {"mass": 12.0, "center_of_mass": [0, 0, 0.3]}, "feet": feet}
    if gravity is not None:
        doc["task"] = {"gravity": gravity}
    return doc


def test_feet_pointing_down_are_refused(tmp_path):
    res = _run("validate", _write(tmp_path, _stance([[0, 0, 1]] * 3 + [[0, 0, -1]])))
    assert res.exit_code == 2
    lines = _problem_lines(res.output, "feet[3].normal")
    assert len(lines) == 1 and "180°" in lines[0] and "support direction [0.0, 0.0, 1.0]" in lines[0], res.output
    assert "n·(−g) ≥ 0" in lines[0]
    assert len([ln for ln in res.output.splitlines() if ".normal: " in ln]) == 1


def test_feet_follow_the_gravity_they_are_given(tmp_path):
    assert _run("validate", _write(tmp_path, _stance([[0, 0, -1]] * 4, gravity=[0, 0, 9.81]))).exit_code == 0
    assert _run("validate", _write(tmp_path, _stance([[0.3, 0, 1]] * 4))).exit_code == 0  # on a slope
    # feet on walls (a chimney stance) carry load by friction: sideways normals are valid, downward ones not
    assert _run("validate", _write(tmp_path, _stance([[1, 0, 0]] * 2 + [[-1, 0, 0]] * 2))).exit_code == 0
    res = _run("validate", _write(tmp_path, _stance([[1, 0, -0.2]] * 4)))
    assert res.exit_code == 2 and "makes 101°" in res.output, res.output
    assert _run("validate", _write(tmp_path, _stance([[0, 0, -1]] * 4, gravity=[0, 0, 0]))).exit_code == 0
    res = _run("validate", _write(tmp_path, _stance([[0, 0, 1]] * 4, gravity=[0, -9.81])))  # wrong length: one line
    assert res.exit_code == 2 and len(_problem_lines(res.output, "task.gravity")) == 1, res.output


# -- units --------------------------------------------------------------------------------

def _mesh_grasp(mesh: Path, **obj) -> dict:
    return {"object": {"mesh": str(mesh), **obj}, "defaults": {"model": "soft", "mu": 0.6, "mu_torsion": 0.004},
            "sampling": {"method": "antipodal", "candidates": 20, "keep": 2, "finger_radius": 0.005},
            "analysis": {"quality": ["min_singular"]}}


def test_millimetre_mesh_without_scale_is_warned(tmp_path):
    res = _run("analyze", _write(tmp_path, _mesh_grasp(MESHES / "box-100x60x40mm.stl", mass=0.3)), "-o", tmp_path / "out")
    assert res.exit_code == 0, res.output
    r = json.loads((tmp_path / "out" / "s.report.json").read_text())
    size = [w for w in r["warnings"] if "across" in w]
    assert len(size) == 1 and "100 m across" in size[0] and "object.scale: 0.001" in size[0]
    dens = [w for w in r["warnings"] if "density" in w]
    assert len(dens) == 1 and "1.25e-06 kg/m^3" in dens[0]
    err = [ln for ln in res.output.splitlines() if ": warning: " in ln and "across" in ln]
    assert len(err) == 1


def test_plausible_meshes_get_no_units_warning(tmp_path):
    for mesh, obj in [("box-100x60x40mm.stl", {"scale": 0.001, "mass": 0.3}), ("mug.ply", {"mass": 0.35}),
                      ("bracket_mm.stl", {"scale": 0.001, "mass": 0.14})]:
        body = load_mesh(MESHES / mesh, obj.get("scale", 1.0), mass=obj["mass"])
        assert body.warnings == (), (mesh, body.warnings)


def test_density_alone_is_warned():
    body = load_mesh(MESHES / "box.stl", 1.0, mass=500.0)  # 2.4e-4 m^3: 2.1e6 kg/m^3
    assert [w for w in body.warnings if "density of 2.083e+06 kg/m^3" in w]
    tiny = load_mesh(MESHES / "box.stl", 1e-3)
    assert [w for w in tiny.warnings if "0.0001 m across" in w]


# -- non-finite vertices ------------------------------------------------------------------

@pytest.mark.parametrize("bad", ["nan", "inf", "-inf"])
def test_non_finite_vertices_are_an_input_error(tmp_path, bad):
    text = (MESHES / "cylinder.obj").read_text().splitlines()
    first = next(i for i, ln in enumerate(text) if ln.startswith("v "))
    text[first + 3] = f"v {bad} 0.0 0.01"
    mesh = tmp_path / "broken.obj"
    mesh.write_text("\n".join(text) + "\n")
    res = _run("validate", _write(tmp_path, _mesh_grasp(mesh)))
    assert res.exit_code == 2
    lines = _problem_lines(res.output, "object.mesh")
    assert len(lines) == 1 and str(mesh) in lines[0] and "1 vertices with NaN or infinite coordinates" in lines[0], res.output
    assert "vertex 3" in lines[0]


def test_raw_read_then_process_is_trimesh_own_processing():
    """The loader reads raw, checks, then processes: the same arrays as trimesh.load(process=True)."""
    from graspcli.spec.meshes import read_trimesh

    for f in sorted(MESHES.iterdir()):
        if f.suffix in (".md", ".urdf"):
            continue
        ours = read_trimesh(f, ValueError)
        theirs = trimesh.load(str(f), force="mesh", process=True)
        assert np.array_equal(ours.vertices, theirs.vertices) and np.array_equal(ours.faces, theirs.faces), f.name
