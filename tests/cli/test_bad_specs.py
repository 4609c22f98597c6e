"""The bad-input corpus: every problem is exit 2 and one located stderr line, no files."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from conftest import DATA

BAD = DATA / "bad"

# file → (field path, a fragment of the message)
CASES = {
    "malformed.yaml": ("yaml", "line 2"),
    "wrong-type.yaml": ("object.mass", "expected a number, got 'heavy'"),
    "short-vector.yaml": ("contacts[0].position", "expected a 3-vector"),
    "nan.yaml": ("contacts[0].mu", "expected a finite number, got nan"),
    "negative-mu.yaml": ("contacts[0].mu", "expected a positive number, got -0.5"),
    "negative-mass.yaml": ("object.mass", "expected a positive number, got -1"),
    "zero-normal.yaml": ("contacts[1].normal", "expected a non-zero 3-vector, got [0, 0, 0]"),
    "missing-mesh.yaml": ("object.mesh", "mesh file not found"),
    "garbage-mesh.yaml": ("object.mesh", "garbage.stl"),
    "empty-mesh.yaml": ("object.mesh", "mesh file is empty"),
    "python-tag.yaml": ("yaml", "unsupported YAML tag"),
    "unknown-key.yaml": ("contcts", "did you mean 'contacts'?"),
    "unknown-nested-key.yaml": ("contacts[0].normla", "did you mean 'normal'?"),
    "off-surface.yaml": ("contacts[1].position", "from the object's surface"),
    "soft-no-torsion.yaml": ("contacts[0].mu_torsion", "positive length for model 'soft'"),
    "unknown-model.yaml": ("contacts[0].model", "did you mean 'point'?"),
    "unknown-system.yaml": ("system", "did you mean 'grasp'?"),
    "unknown-metric.yaml": ("analysis.quality[0]", "did you mean 'epsilon_l1'?"),
    "unknown-objective.yaml": ("forces.objective", "did you mean 'min_normal_sum'?"),
    "duplicate-key.yaml": ("yaml", "duplicate key 'object'"),
    "empty.yaml": (None, "empty file"),
    "top-level-list.yaml": (None, "got list"),
    "mesh-and-shape.yaml": ("object", "exactly one of 'mesh' or 'shape'"),
    "no-contacts.yaml": ("contacts", "expected explicit contacts or a sampling section"),
}


def graspcli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "graspcli", *args], capture_output=True, text=True, cwd=cwd)


@pytest.mark.parametrize("command", ["validate", "analyze"])
def test_bad_corpus(tmp_path, command):
    out = tmp_path / "out"
    files = [str(BAD / f) for f in CASES]
    extra = ["-o", str(out)] if command == "analyze" else []
    r = graspcli(command, *files, *extra, "-q", cwd=tmp_path)
    assert r.returncode == 2
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert "Traceback" not in r.stderr
    for f, (field, fragment) in CASES.items():
        path = str(BAD / f)
        mine = [ln for ln in lines if ln.startswith(path + ":")]
        assert mine, f"no error line for {f}"
        prefix = f"{path}: {field}: " if field else f"{path}: "
        assert any(ln.startswith(prefix) and fragment in ln for ln in mine), (f, mine)
    # no file written for any invalid spec (analyze writes only the run's summary.csv)
    written = sorted(p.name for p in out.glob("*")) if out.exists() else []
    assert written in ([], ["summary.csv"])
    if written:
        assert (out / "summary.csv").read_text().count("\n") == 1  # header only
    # the YAML python tag was never executed
    assert not (tmp_path / "graspcli-python-tag-was-executed").exists()


def test_one_problem_per_line_and_all_problems_reported(tmp_path):
    spec = tmp_path / "many.yaml"
    spec.write_text(
        "object: {shape: {box: [0.1, 0.1, 0.1]}, mass: 0}\n"
        "contacts:\n"
        "  - {position: [0, -0.05, 0], normal: [0, 0, 0], mu: -1}\n"
        "  - {position: [0, 0.05], normal: [0, -1, 0], modle: point}\n"
    )
    r = graspcli("validate", str(spec), "-q")
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    fields = {ln.split(": ")[1] for ln in lines}
    assert {"object.mass", "contacts[0].normal", "contacts[0].mu", "contacts[1].modle"} <= fields


def test_valid_and_invalid_together_exit_2_and_the_valid_one_is_written(tmp_path):
    good = Path(__file__).resolve().parents[2] / "specs" / "mls-soft-box.yaml"
    r = graspcli("analyze", str(BAD / "nan.yaml"), str(good), "-o", str(tmp_path), "-q")
    assert r.returncode == 2
    assert (tmp_path / "mls-soft-box.report.json").exists()
    assert not (tmp_path / "nan.report.json").exists()


def test_debug_adds_no_traceback_to_input_errors():
    r = graspcli("validate", str(BAD / "nan.yaml"), "--debug")
    assert r.returncode == 2 and "Traceback" not in r.stderr
