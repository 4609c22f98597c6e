"""Sampling with a hand from the command line: the shipped spec, determinism whatever --jobs and
chunking, and the spec errors of unsupported combinations (one line each, exit 2)."""
from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from graspcli.batch.runner import RunOptions, run_batch
from graspcli.cli.app import app

from hand_helpers import gripper_spec

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = ROOT / "specs" / "sampling" / "mug-parallel-jaw.yaml"
runner = CliRunner()


def _files(out: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(out.iterdir()) if not p.name.endswith(".run.json")}


def test_shipped_spec_reports_grasps_the_gripper_can_take(tmp_path):
    r = runner.invoke(app, ["analyze", str(SHIPPED), "-o", str(tmp_path), "-q"])
    assert r.exit_code == 0, r.output
    report = json.loads((tmp_path / "mug-parallel-jaw.report.json").read_text())
    profile = yaml.safe_load((tmp_path / "mug-parallel-jaw.profile.yaml").read_text())
    c = report["sampling"]["counts"]
    assert c["kept"] == len(report["grasps"]) == 10 and c["rejected_approach"] > 0 and c["rejected_reach"] > 0
    assert report["sampling"]["gripper"]["hand"] == "parallel-jaw" and report["warnings"] == []
    assert all(g["hand"]["status"] == "feasible" and g["approach"]["clearance"]["distance"] > 0 for g in report["grasps"])
    assert profile["format"] == "graspcli-profile/1"
    assert [g["id"] for g in profile["grasps"]] == list(range(10))
    assert all(g["feasible"] and "object_pose" in g and "approach" in g for g in profile["grasps"])
    from graspcli.render.sampled import funnel

    stages = dict(funnel(report))  # the picture's funnel has the gripper's stage
    assert stages["approach-free"] == stages["collision-free"] - c["rejected_reach"] - c["rejected_approach"]
    assert stages["approach-free"] == c["force_closure"] + c["not_force_closure"]


def test_identical_outputs_whatever_jobs_and_chunks(tmp_path):
    spec = str(gripper_spec(tmp_path, "det", sampling={"candidates": 120, "keep": 4}))
    outs = []
    for tag, opts in {"plain": {"chunk_candidates": 0}, "c37": {"chunk_candidates": 37},
                      "j2": {"jobs": 2, "chunk_candidates": 50}}.items():
        res = run_batch([spec], RunOptions(out_dir=tmp_path / tag, formats=("json", "csv"), **opts))
        assert res.exit_code == 0
        outs.append(_files(tmp_path / tag))
    assert set(outs[0]) == {"det.report.json", "det.report.csv", "det.profile.yaml", "summary.csv",
                            "summary.grasp.csv", "contacts.csv", "hand_joints.csv"}
    assert outs[0] == outs[1] == outs[2]


def test_seed_changes_the_candidates_not_the_hand(tmp_path):
    spec = gripper_spec(tmp_path, "seed", sampling={"candidates": 40, "keep": 2})
    for tag, extra in (("a", []), ("b", ["--seed", "11"])):
        assert runner.invoke(app, ["analyze", str(spec), "-o", str(tmp_path / tag), "-q", *extra]).exit_code == 0
    a, b = (json.loads((tmp_path / t / "seed.report.json").read_text()) for t in "ab")
    assert a["sampling"]["seed"] == 7 and b["sampling"]["seed"] == 11
    assert a["grasps"][0]["contacts"] != b["grasps"][0]["contacts"]
    assert a["sampling"]["gripper"] == b["sampling"]["gripper"]


@pytest.mark.parametrize("hand, over, field, words", [
    ("three-finger", {}, "hand", "sampling with a hand supports two-finger hands (grippers) only; hand 'three-finger' has 3 fingers (F1, F2, F3)"),
    ("anthropomorphic", {}, "hand", "hand 'anthropomorphic' has 4 fingers"),
    ("parallel-jaw", {"sampling": {"fingers": 3}}, "sampling.fingers", "a two-finger hand makes 2 contacts; got 3"),
    ("parallel-jaw", {"sampling": {"finger_radius": 0.01}}, "sampling.finger_radius", "comes from hand 'parallel-jaw' (0.008 m); got 0.01"),
    ("parallel-jaw", {"object_pose": {"position": [0, 0, 0.1]}}, "object_pose", "comes from each sampled grasp"),
    ("parallel-jaw", {"sampling": {"approaches": 0}}, "sampling.approaches", "expected a positive whole number, got 0"),
    ("parallel-jaw", {"sampling": {"approach_distance": -0.01}}, "sampling.approach_distance", "expected a non-negative number"),
    ("mls-scara", {}, "palm.approach", "the palm origin lies on the closing axis"),
])
def test_unsupported_combinations_are_one_line(tmp_path, hand, over, field, words):
    if hand == "mls-scara":  # opened at its lower limits, as given: its widest opening has an approach axis
        doc = yaml.safe_load((ROOT / "hands" / "mls-scara.yaml").read_text())
        for f in doc["fingers"]:
            f["open"] = [j["limits"][0] for j in f["joints"]]
        (tmp_path / "mls-scara.yaml").write_text(yaml.safe_dump(doc))
        hand = str(tmp_path / "mls-scara")
    spec = gripper_spec(tmp_path, "bad", hand=hand, **over)
    out = tmp_path / "out"
    r = runner.invoke(app, ["analyze", str(spec), "-o", str(out), "-q"])
    assert r.exit_code == 2, r.output
    lines = [ln for ln in r.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and f": {field}: " in lines[0] and words in lines[0], lines
    assert not (out / "bad.report.json").exists() and not (out / "bad.profile.yaml").exists()


def test_approach_keys_need_a_hand(tmp_path):
    doc = yaml.safe_load(SHIPPED.read_text())
    doc.pop("hand")
    doc["object"]["mesh"] = str(ROOT / "meshes" / "mug.ply")
    path = tmp_path / "nohand.yaml"
    path.write_text(yaml.safe_dump(doc))
    r = runner.invoke(app, ["validate", str(path), "-q"])
    assert r.exit_code == 2
    lines = [ln for ln in r.output.splitlines() if ln.strip()]
    assert lines == [f"{path}: sampling.{k}: the approach check needs a two-finger hand (set 'hand:')"
                     for k in ("approaches", "approach_distance", "approach_steps")]


def test_synthesis_with_a_hand_is_refused(tmp_path):
    doc = yaml.safe_load((ROOT / "specs" / "sampling" / "ellipsoid-synthesis.yaml").read_text())
    doc["hand"] = str(ROOT / "hands" / "parallel-jaw.yaml")
    path = tmp_path / "syn.yaml"
    path.write_text(yaml.safe_dump(doc))
    r = runner.invoke(app, ["validate", str(path)])
    assert r.exit_code == 2 and "hand: a hand needs explicit contacts, each with 'finger:', or a 'sampling:' section" in r.output


def test_defaults_that_the_fingertips_override_are_a_warning(tmp_path):
    spec = gripper_spec(tmp_path, "warn", defaults={"model": "point", "mu": 0.3})
    r = runner.invoke(app, ["validate", str(spec)])
    assert r.exit_code == 0
    assert "warning: defaults.model, defaults.mu: sampled contacts take the model of hand 'parallel-jaw'" in r.output
