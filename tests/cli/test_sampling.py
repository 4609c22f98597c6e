"""``graspcli analyze`` on sampling specs: ranking, counts, certificates, seeds and --jobs."""
from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
import trimesh
import yaml
from typer.testing import CliRunner

from graspcli.cli.app import app
from graspcli.closure import verify_internal_force
from graspcli.contact.models import Contact
from graspcli.wrench.system import WrenchSystem

ROOT = Path(__file__).resolve().parents[2]
MESHES = ROOT / "meshes"


def _spec(tmp: Path, name: str, **over) -> Path:
    doc = {
        "name": name,
        "object": {"mesh": str(MESHES / "mug.ply"), "mass": 0.3},
        "defaults": {"model": "soft", "mu": 0.6, "mu_torsion": 0.004},
        "sampling": {"method": "antipodal", "fingers": 2, "candidates": 60, "keep": 5, "seed": 3, "finger_radius": 0.008},
        "task": {"gravity": [0, 0, -9.81]},
        "analysis": {"quality": ["min_singular", "isotropy", "epsilon_l1"]},
        "forces": {"objective": "min_normal_sum"},
    }
    for key, val in over.items():
        if isinstance(val, dict) and isinstance(doc.get(key), dict):
            doc[key] = {**doc[key], **val}
        elif val is None:
            doc.pop(key, None)
        else:
            doc[key] = val
    path = tmp / f"{name}.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


def _analyze(*args):
    res = CliRunner().invoke(app, ["analyze", *map(str, args)])
    return res


@pytest.fixture(scope="module")
def mug_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("mug")
    spec = _spec(tmp, "mug")
    res = _analyze(spec, "-o", tmp / "out", "--format", "both", "-q")
    assert res.exit_code == 0, res.output
    return json.loads((tmp / "out" / "mug.report.json").read_text()), tmp / "out"


def test_counts_add_up_and_keep_is_honoured(mug_run):
    report, _ = mug_run
    c = report["sampling"]["counts"]
    assert c["tried"] == 60
    assert c["tried"] == c["rejected_collision"] + c["not_force_closure"] + c["force_closure"]
    assert c["kept"] == min(5, c["force_closure"]) == len(report["grasps"])
    assert c["draws"] == c["tried"] + c["rejected_antipodal"]
    assert [g["id"] for g in report["grasps"]] == list(range(c["kept"]))
    assert len({g["candidate"] for g in report["grasps"]}) == c["kept"]


def test_ranked_by_first_metric_with_certificates(mug_run):
    report, _ = mug_run
    scores = [g["quality"]["min_singular"] for g in report["grasps"]]
    assert scores == sorted(scores, reverse=True)
    assert scores == [g["rank_score"] for g in report["grasps"]]
    for g in report["grasps"]:
        assert g["force_closure"] and g["certificate"]["verified"]
        contacts = tuple(Contact(np.array(c["position"]), np.array(c["normal"]), c["model"], c["mu"], c["mu_torsion"])
                         for c in g["contacts"])
        system = WrenchSystem(contacts, np.array(report["external_wrench"]), np.array(report["center_of_mass"]),
                              report["torque_length"])
        assert verify_internal_force(system, g["certificate"]["internal_force"]).ok
        assert g["forces"]["status"] == "optimal" and g["forces"]["residual"] < 1e-8


def test_kept_contacts_on_surface_and_fingertips_clear(mug_run):
    report, _ = mug_run
    mesh = trimesh.load(MESHES / "mug.ply", force="mesh")
    P = np.array([c["position"] for g in report["grasps"] for c in g["contacts"]])
    N = np.array([c["normal"] for g in report["grasps"] for c in g["contacts"]])
    _, dist, face = trimesh.proximity.closest_point(mesh, P)
    assert dist.max() <= 1e-6 * np.linalg.norm(mesh.extents)
    assert np.all(np.einsum("ij,ij->i", N, -mesh.face_normals[face]) > 1 - 1e-6)
    r = report["sampling"]["finger_radius"]
    clearance = -trimesh.proximity.signed_distance(mesh, P - r * N)
    assert clearance.min() >= r * (1 - 2e-3)


def test_summary_has_one_row_per_kept_grasp(mug_run):
    report, out = mug_run
    rows = list(csv.DictReader((out / "summary.csv").open()))
    assert len(rows) == len(report["grasps"])
    assert [int(r["grasp"]) for r in rows] == [g["id"] for g in report["grasps"]]
    assert all(r["force_closure"] == "true" for r in rows)


def test_seed_option_overrides_the_spec(tmp_path):
    spec = _spec(tmp_path, "s")
    a = _analyze(spec, "-o", tmp_path / "a", "-q")
    b = _analyze(spec, "-o", tmp_path / "b", "-q", "--seed", "99")
    spec99 = _spec(tmp_path, "s99", sampling={"seed": 99})
    c = _analyze(spec99, "-o", tmp_path / "c", "-q")
    assert a.exit_code == b.exit_code == c.exit_code == 0
    ra, rb, rc = (json.loads((tmp_path / d / f"{n}.report.json").read_text()) for d, n in (("a", "s"), ("b", "s"), ("c", "s99")))
    assert rb["sampling"]["seed"] == 99 and ra["sampling"]["seed"] == 3
    assert ra["grasps"][0]["contacts"] != rb["grasps"][0]["contacts"]
    assert rb["grasps"] == rc["grasps"]


def test_reports_identical_whatever_jobs(tmp_path):
    specs = [_spec(tmp_path, "j1"), _spec(tmp_path, "j2", sampling={"method": "surface", "fingers": 3, "candidates": 25},
                                          defaults={"model": "point", "mu": 0.8, "mu_torsion": 0.0})]
    for jobs in ("1", "2"):
        res = _analyze(*specs, "-o", tmp_path / f"o{jobs}", "-q", "--jobs", jobs, "--format", "both")
        assert res.exit_code == 0, res.output
    for f in ("j1.report.json", "j2.report.json", "j1.report.csv", "summary.csv"):
        assert (tmp_path / "o1" / f).read_bytes() == (tmp_path / "o2" / f).read_bytes()


def test_surface_sampler_on_a_primitive_uses_the_conic_test(tmp_path):
    spec = _spec(tmp_path, "box", object={"mesh": None, "shape": {"box": [0.1, 0.06, 0.04]}, "mass": 0.2},
                 defaults={"model": "point", "mu": 0.8, "mu_torsion": 0.0},
                 sampling={"method": "surface", "fingers": 3, "candidates": 30, "keep": 3, "finger_radius": 0.005})
    doc = yaml.safe_load(spec.read_text())
    doc["object"].pop("mesh")
    spec.write_text(yaml.safe_dump(doc))
    res = _analyze(spec, "-o", tmp_path / "o", "-q")
    assert res.exit_code == 0, res.output
    r = json.loads((tmp_path / "o" / "box.report.json").read_text())
    c = r["sampling"]["counts"]
    assert c["screened"] < c["tried"] - c["rejected_collision"]  # three point contacts need the conic program
    assert c["force_closure"] > 0
    for g in r["grasps"]:
        assert g["force_closure"]


@pytest.mark.parametrize(
    "over, field, words",
    [
        ({"defaults": {"model": "frictionless"}}, "defaults.model", "friction"),
        ({"defaults": {"model": "soft", "mu_torsion": 0.0}}, "defaults.mu_torsion", "positive length"),
        ({"sampling": {"fingers": 1}}, "sampling.fingers", "fingers >= 2"),
        ({"sampling": {"method": "grid"}}, "sampling.method", "expected one of"),
        ({"sampling": {"smooth_normals": "yes"}}, "sampling.smooth_normals", "true or false"),
        ({"contacts": [{"position": [0.04, 0, 0.05], "normal": [-1, 0, 0]}]}, "sampling", "not contacts and sampling"),
    ],
)
def test_invalid_sampling_specs(tmp_path, over, field, words):
    spec = _spec(tmp_path, "bad", **over)
    res = CliRunner().invoke(app, ["validate", str(spec)])
    assert res.exit_code == 2
    assert f"{field}:" in res.output and words in res.output, res.output


def test_planar_sampling_is_rejected(tmp_path):
    spec = tmp_path / "planar.yaml"
    spec.write_text(yaml.safe_dump({"planar": True, "object": {"shape": {"box": [0.1, 0.1]}},
                                    "sampling": {"method": "surface"}}))
    res = CliRunner().invoke(app, ["validate", str(spec)])
    assert res.exit_code == 2 and "sampling: contact sampling and synthesis are spatial" in res.output


def test_shipped_sampling_specs(tmp_path):
    specs = sorted((ROOT / "specs" / "sampling").glob("*.yaml"))
    assert len(specs) >= 6
    res = _analyze(*specs, "-o", tmp_path, "-q")
    assert res.exit_code == 0, res.output
    for spec in specs:
        r = json.loads((tmp_path / f"{spec.stem}.report.json").read_text())
        assert r["status"] == "ok" and r["grasps"], spec.name
        assert all(g["certificate"]["verified"] for g in r["grasps"])
        if "sampling" in r:
            assert all(g["force_closure"] for g in r["grasps"]), spec.name
            c = r["sampling"]["counts"]
            assert c["kept"] == len(r["grasps"]) == min(r["sampling"]["keep"], c["force_closure"])
        else:
            assert [g["role"] for g in r["grasps"]] == ["start", "synthesized"]
            assert r["grasps"][1]["force_closure"] and r["synthesis"]["psi"] < r["synthesis"]["psi_start"]
        assert r["warnings"] == [], (spec.name, r["warnings"])
