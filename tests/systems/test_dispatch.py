"""The dispatcher: one module per spec, imported on use; run_many batches per module and keeps errors per spec."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from graspcli import systems
from graspcli.errors import SpecError
from graspcli.spec import load_spec
from graspcli.systems import dispatch
from graspcli.systems import grasp as grasp_system
from graspcli.systems.result import SystemResult

ROOT = Path(__file__).resolve().parents[2]
SPECS = ROOT / "specs"


def _specs(*names):
    return [load_spec(str(SPECS / n)) for n in names]


def test_each_spec_goes_to_the_module_of_its_system():
    cube, legged, sampled = _specs("cube-four-point.yaml", "quadruped-stand.yaml", "sampling/box-antipodal.yaml")
    assert [dispatch.module_name(s) for s in (cube, legged, sampled)] == [
        "graspcli.systems.grasp", "graspcli.systems.legged", "graspcli.systems.sampled"]
    assert dispatch.runner(cube) is grasp_system.run


def test_importing_the_dispatcher_loads_no_system_module():
    code = ("import sys, graspcli.systems.dispatch; "
            "print(sorted(m for m in sys.modules if m.startswith('graspcli.systems.') and m.rsplit('.', 1)[1] in "
            "('grasp', 'sampled', 'synthesized', 'legged', 'cable', 'kinematics')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env={"PYTHONPATH": str(ROOT), "PATH": ""}).stdout
    assert out.strip() == "[]"


def test_run_many_gives_the_results_of_run_in_input_order():
    specs = _specs("cube-four-point.yaml", "quadruped-stand.yaml", "mls-soft-box.yaml")
    many = systems.run_many(specs, command="analyze")
    assert [r.report for r in many] == [systems.run(s, command="analyze").report for s in specs]


def test_a_module_run_many_gets_its_whole_group_once(monkeypatch):
    specs = _specs("cube-four-point.yaml", "quadruped-stand.yaml", "mls-soft-box.yaml", "antipodal-point.yaml")
    calls = []

    def run_many(group, *, command, seeds):
        calls.append(([s.name for s in group], command, list(seeds)))
        return [grasp_system.run(s, command=command, seed=seed) for s, seed in zip(group, seeds)]

    monkeypatch.setattr(grasp_system, "run_many", run_many, raising=False)
    out = systems.run_many(specs, command="optimize", seeds=[1, 2, 3, 4])
    assert calls == [(["cube-four-point", "mls-soft-box", "antipodal-point"], "optimize", [1, 3, 4])]
    assert [r.report["name"] for r in out] == [s.name for s in specs]


def test_a_failing_batched_call_is_rerun_one_spec_at_a_time(monkeypatch):
    specs = _specs("cube-four-point.yaml", "mls-soft-box.yaml", "antipodal-point.yaml")
    real = grasp_system.run

    def run_many(group, *, command, seeds):
        raise RuntimeError("the batched path broke")

    def run(spec, *, command="analyze", seed=None):
        if spec.name == "mls-soft-box":
            raise ValueError("this spec alone is bad")
        return real(spec, command=command, seed=seed)

    monkeypatch.setattr(grasp_system, "run_many", run_many, raising=False)
    monkeypatch.setattr(grasp_system, "run", run)
    out = systems.run_many(specs, command="analyze")
    assert isinstance(out[0], SystemResult) and isinstance(out[2], SystemResult)
    assert isinstance(out[1], ValueError) and str(out[1]) == "this spec alone is bad"
    assert out[0].report == real(specs[0], command="analyze").report


def test_a_batched_call_with_the_wrong_count_is_rerun_one_by_one(monkeypatch):
    specs = _specs("cube-four-point.yaml", "mls-soft-box.yaml")
    monkeypatch.setattr(grasp_system, "run_many", lambda group, **kw: [], raising=False)
    out = systems.run_many(specs, command="analyze")
    assert [r.report["name"] for r in out] == ["cube-four-point", "mls-soft-box"]


def test_a_spec_of_another_command_gets_its_own_error():
    specs = [load_spec(str(SPECS / "cube-four-point.yaml")), load_spec(str(sorted((SPECS / "kinematics").glob("*.yaml"))[0]))]
    out = systems.run_many(specs, command="analyze")
    assert isinstance(out[0], SystemResult)
    assert isinstance(out[1], SpecError) and "graspcli kinematics" in str(out[1])


def test_seeds_must_match_the_specs():
    with pytest.raises(ValueError, match="2 specs but 1 seeds"):
        systems.run_many(_specs("cube-four-point.yaml", "mls-soft-box.yaml"), seeds=[0])
