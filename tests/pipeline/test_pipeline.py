"""The per-spec pipeline: SystemResult records, stack-shaped core calls, one spec from file to files."""
from __future__ import annotations

import ast
import json
from dataclasses import FrozenInstanceError
from pathlib import Path

import numpy as np
import pytest

from graspcli import pipeline, systems
from graspcli.closure import force_closure
from graspcli.closure.stack import force_closure_stack
from graspcli.quality import evaluate
from graspcli.quality.stack import evaluate_stack
from graspcli.spec import load_spec
from graspcli.systems.contacts import analyze_contacts, analyze_stack, quality_context, wrench_system
from graspcli.systems.result import SystemResult, Table

ROOT = Path(__file__).resolve().parents[2]
SPECS = ROOT / "specs"


def test_a_system_returns_a_frozen_result_without_magic_keys():
    res = systems.run(load_spec(str(SPECS / "eight-cable-crossed.yaml")), command="optimize")
    assert isinstance(res, SystemResult)
    assert not any(k.startswith("_") for k in res.report)
    table = res.tables["workspace"]
    assert isinstance(table, Table) and table.columns[:3] == ("x", "y", "z") and len(table.rows) == res.report["workspace"]["total"]
    with pytest.raises(FrozenInstanceError):
        res.profile = {}
    with pytest.raises(TypeError):
        res.tables["other"] = table


def test_a_hand_grasp_carries_its_profile_beside_the_report():
    res = systems.run(load_spec(str(SPECS / "mls-scara-box.yaml")), command="optimize")
    assert res.profile["format"] == "graspcli-profile/1" and res.profile["name"] == res.report["name"]
    assert "_profile" not in res.report


def test_stacks_give_the_numbers_of_single_calls():
    spec = load_spec(str(SPECS / "cube-four-point.yaml"))
    base = wrench_system(spec, spec.contacts)
    shifted = wrench_system(spec, spec.contacts[::-1])
    stack = [base, shifted, base]
    closures = force_closure_stack(stack)
    for s, fc in zip(stack, closures):
        one = force_closure(s)
        assert fc.force_closure == one.force_closure and fc.margin == one.margin
        np.testing.assert_array_equal(fc.internal_force, one.internal_force)
    contexts = [quality_context(spec, s, fc) for s, fc in zip(stack, closures)]
    values = evaluate_stack(spec.quality, contexts)
    assert values == [evaluate(spec.quality, quality_context(spec, s, force_closure(s))) for s in stack]
    entries = analyze_stack(spec, stack, command="analyze", first_id=3)
    assert [e["id"] for e in entries] == [3, 4, 5]
    assert entries[0] == analyze_contacts(spec, base, command="analyze", grasp_id=3)
    assert entries[2] == analyze_contacts(spec, base, command="analyze", grasp_id=5)


def test_process_spec_writes_the_report_and_its_run_record(tmp_path):
    out = pipeline.process_spec(str(SPECS / "mls-soft-box.yaml"), pipeline.SpecOptions(out_dir=tmp_path))
    assert out.state == "ok" and out.exit_code == 0
    assert sorted(Path(f).name for f in out.files) == ["mls-soft-box.report.json", "mls-soft-box.run.json"]
    report = json.loads((tmp_path / "mls-soft-box.report.json").read_text())
    assert report["status"] == "ok" and out.rows[0]["name"] == "mls-soft-box"


def test_peek_unit_reads_name_and_candidates_only():
    assert pipeline.peek_unit(str(SPECS / "mls-soft-box.yaml")) == ("mls-soft-box", 0)
    name, cand = pipeline.peek_unit(str(SPECS / "sampling" / "box-antipodal.yaml"))
    assert name == "box-antipodal" and cand > 0


def _imports(path: Path) -> set[str]:
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module:
            out.add(node.module)
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
    return out


@pytest.mark.parametrize("package", ["systems", "closure", "quality"])
def test_the_core_and_systems_never_import_the_run_layers(package):
    for f in (ROOT / "graspcli" / package).glob("*.py"):
        bad = {m for m in _imports(f) if m.split(".")[:2] in (["graspcli", "batch"], ["graspcli", "cli"],
                                                               ["graspcli", "pipeline"])}
        assert not bad, f"{f.name} imports {sorted(bad)}"


def test_batch_never_opens_a_spec():
    for f in (ROOT / "graspcli" / "batch").glob("*.py"):
        bad = {m for m in _imports(f) if m == "graspcli.systems" or m.startswith(("graspcli.systems.", "graspcli.spec"))}
        assert not bad, f"{f.name} imports {sorted(bad)}"
