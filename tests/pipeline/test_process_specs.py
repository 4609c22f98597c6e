"""Several specs in one task: computed together, each outcome the one process_spec gives alone."""
from __future__ import annotations

import shutil
import warnings
from pathlib import Path

import pytest

from graspcli import pipeline
from graspcli.systems import grasp as grasp_system

ROOT = Path(__file__).resolve().parents[2]
SPECS = ROOT / "specs"


@pytest.fixture
def batch(tmp_path):
    folder = tmp_path / "specs"
    folder.mkdir()
    for name in ("cube-four-point.yaml", "mls-soft-box.yaml", "antipodal-point.yaml", "quadruped-stand.yaml"):
        shutil.copy(SPECS / name, folder / name)
    (folder / "bad-normal.yaml").write_text(
        "object: {shape: {box: [0.1, 0.1, 0.1]}}\ncontacts: [{position: [0.05, 0, 0], normal: [0, 0, 0]}]\n")
    kin = sorted((SPECS / "kinematics").glob("*.yaml"))[0]
    shutil.copy(kin, folder / kin.name)  # a kinematics spec under analyze: an input error of its own
    return sorted(str(p) for p in folder.glob("*.yaml"))


def _files(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if not p.name.endswith(".run.json")}


def _same(together, alone):
    for a, b in zip(together, alone, strict=True):
        assert (a.path, a.name, a.state, a.lines, a.rows, [Path(f).name for f in a.files]) == \
               (b.path, b.name, b.state, b.lines, b.rows, [Path(f).name for f in b.files])


def test_together_as_alone(batch, tmp_path):
    together = pipeline.process_specs(batch, pipeline.SpecOptions(out_dir=tmp_path / "a"))
    alone = [pipeline.process_spec(p, pipeline.SpecOptions(out_dir=tmp_path / "b")) for p in batch]
    _same(together, alone)
    assert {o.state for o in together} == {"ok", "invalid"}
    assert _files(tmp_path / "a") == _files(tmp_path / "b")


def test_one_failing_spec_never_fails_its_neighbours(batch, tmp_path, monkeypatch):
    real = grasp_system.run

    def run(spec, *, command="analyze", seed=None):
        if spec.name == "mls-soft-box":
            raise RuntimeError("boom")
        return real(spec, command=command, seed=seed)

    def run_many(specs, *, command, seeds):
        return [run(s, command=command, seed=seed) for s, seed in zip(specs, seeds)]  # raises for the group

    monkeypatch.setattr(grasp_system, "run", run)
    monkeypatch.setattr(grasp_system, "run_many", run_many, raising=False)
    together = pipeline.process_specs(batch, pipeline.SpecOptions(out_dir=tmp_path / "a"))
    alone = [pipeline.process_spec(p, pipeline.SpecOptions(out_dir=tmp_path / "b")) for p in batch]
    _same(together, alone)
    states = {Path(o.path).stem: o.state for o in together}
    assert states["mls-soft-box"] == "failed" and states["cube-four-point"] == "ok" and states["antipodal-point"] == "ok"
    assert _files(tmp_path / "a") == _files(tmp_path / "b")


def test_warnings_stay_with_the_spec_that_raised_them(batch, tmp_path, monkeypatch):
    real = grasp_system.run

    def run(spec, *, command="analyze", seed=None):
        if spec.name == "antipodal-point":
            warnings.warn("only this spec's", RuntimeWarning)
        return real(spec, command=command, seed=seed)

    real_many = grasp_system.run_many

    def run_many(specs, *, command="analyze", seeds=None):
        # a stack cannot say which of its specs warned: the pipeline reruns them one by one
        if any(spec.name == "antipodal-point" for spec in specs):
            warnings.warn("only this spec's", RuntimeWarning)
        return real_many(specs, command=command, seeds=seeds)

    monkeypatch.setattr(grasp_system, "run", run)
    monkeypatch.setattr(grasp_system, "run_many", run_many)
    together = pipeline.process_specs(batch, pipeline.SpecOptions(out_dir=tmp_path / "a"))
    alone = [pipeline.process_spec(p, pipeline.SpecOptions(out_dir=tmp_path / "b")) for p in batch]
    _same(together, alone)
    warned = [Path(o.path).stem for o in together if any("only this spec's" in line for line in o.lines)]
    assert warned == ["antipodal-point"]


def test_a_task_of_invalid_specs_loads_no_numerical_core(tmp_path):
    import subprocess
    import sys

    for name in ("a", "b"):
        (tmp_path / f"{name}.yaml").write_text("object: {shape: {box: [1, 1, 1]}}\ncontacts: [{position: [0.5, 0, 0], normal: [0, 0, 0]}]\n")
    code = ("import sys; from pathlib import Path; from graspcli import pipeline; "
            f"out = pipeline.process_specs([{str(tmp_path / 'a.yaml')!r}, {str(tmp_path / 'b.yaml')!r}], "
            f"pipeline.SpecOptions(out_dir=Path({str(tmp_path / 'out')!r}))); "
            "print([o.state for o in out], 'graspcli.systems.dispatch' in sys.modules)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                       env={"PYTHONPATH": str(ROOT), "PATH": ""})
    assert r.stdout.strip() == "['invalid', 'invalid'] False"
