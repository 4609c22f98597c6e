"""``graspcli merge`` validates shard manifests like specs: exit 2 and one located line per problem."""
from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from graspcli.batch import RunOptions, run_batch
from graspcli.batch.shards import merge
from graspcli.batch.units import Shard

from conftest import shard_specs

MANIFEST = "manifest.shard-1-of-2.json"


@pytest.fixture(scope="module")
def shards(tmp_path_factory) -> Path:
    """Four specs run as two shards into a/ and b/."""
    d = tmp_path_factory.mktemp("shards")
    paths = shard_specs(d / "specs", 4)
    for i, sub in ((1, "a"), (2, "b")):
        assert run_batch(paths, RunOptions(out_dir=d / sub, shard=Shard(i, 2))).exit_code == 0
    return d


@pytest.fixture
def copy(shards, tmp_path) -> tuple[Path, Path, dict]:
    """A fresh copy of both shard folders and shard 1's manifest, parsed."""
    a, b = tmp_path / "a", tmp_path / "b"
    shutil.copytree(shards / "a", a)
    shutil.copytree(shards / "b", b)
    return a, b, json.loads((a / MANIFEST).read_text())


def _write(a: Path, doc) -> None:
    (a / MANIFEST).write_text(json.dumps(doc))


def test_sound_shards_merge(copy):
    a, b, doc = copy
    res = merge([a, b])
    assert res.problems == () and res.exit_code == 0 and len(res.rows) == 4
    assert [u["report"] for u in doc["units"]] == [f"{u['name']}.report.json" for u in doc["units"]]


def _problems(a, b, doc) -> list[str]:
    _write(a, doc)
    res = merge([a, b])
    assert res.exit_code == 2
    return list(res.problems)


def test_report_pointing_at_another_units_report(copy):
    a, b, doc = copy
    doc["units"][1]["report"] = doc["units"][0]["report"]
    (p,) = _problems(a, b, doc)
    assert p.startswith(f"{a / MANIFEST}: units[1].report: ") and "not this unit's report" in p


def test_report_outside_the_folder(copy, tmp_path):
    a, b, doc = copy
    evil = tmp_path / "evil"
    evil.mkdir()
    (evil / "x.report.json").write_text((a / doc["units"][0]["report"]).read_text())
    doc["units"][0]["report"] = "../evil/x.report.json"
    (p,) = _problems(a, b, doc)
    assert p.startswith(f"{a / MANIFEST}: units[0].report: ") and "not a path" in p


def test_report_renamed_to_another_units_content(copy):
    """The file name is right but holds another spec's report: the report's own name gives it away."""
    a, b, doc = copy
    u0, u1 = doc["units"][0], doc["units"][1]
    shutil.copy(a / u0["report"], a / u1["report"])
    (p,) = _problems(a, b, doc)
    assert p.startswith(f"{a / MANIFEST}: units[1].report: ") and f"not the report of {u1['name']!r}" in p


def test_symlinked_report_leading_out(copy, tmp_path):
    a, b, doc = copy
    u0 = doc["units"][0]
    target = tmp_path / "elsewhere.json"
    shutil.move(a / u0["report"], target)
    (a / u0["report"]).symlink_to(target)
    (p,) = _problems(a, b, doc)
    assert p.startswith(f"{a / MANIFEST}: units[0].report: ") and "is a symbolic link" in p


def test_null_report_of_a_spec_that_ran_is_an_error(copy):
    a, b, doc = copy
    doc["units"][0]["report"] = None
    (p,) = _problems(a, b, doc)
    assert p.startswith(f"{a / MANIFEST}: units[0].report: null for a spec that ran")


@pytest.mark.parametrize("edit, field", [
    (lambda d: d.pop("batch"), "batch"),
    (lambda d: d.pop("units"), "units"),
    (lambda d: d["units"][0].__setitem__("index", "0"), "units[0].index"),
    (lambda d: d["units"][0].__setitem__("index", 1.5), "units[0].index"),
    (lambda d: d["units"][0].__setitem__("index", True), "units[0].index"),
    (lambda d: d["units"][0].__setitem__("index", 99), "units[0].index"),
    (lambda d: d["units"][0].__setitem__("report", ["a", "b"]), "units[0].report"),
    (lambda d: d["units"][0].__setitem__("state", "done"), "units[0].state"),
    (lambda d: d["units"].__setitem__(0, 7), "units[0]"),
    (lambda d: d["batch"].__setitem__("count", "4"), "batch.count"),
    (lambda d: d.__setitem__("shard", [2, 2]), "shard"),
    (lambda d: d.__setitem__("format", "other/1"), "format"),
])
def test_malformed_manifests_get_a_located_line(copy, edit, field):
    a, b, doc = copy
    edit(doc)
    problems = _problems(a, b, doc)
    assert any(p.startswith(f"{a / MANIFEST}: {field}: ") for p in problems), problems


def test_a_manifest_that_is_not_an_object(copy):
    a, b, doc = copy
    problems = _problems(a, b, [doc])
    assert problems == [f"{a / MANIFEST}: expected a manifest (a JSON object), got a list"]


def test_cli_exit_2_with_one_line_per_problem_and_no_traceback(copy, tmp_path):
    a, b, doc = copy
    doc["units"][0]["report"] = "../evil/x.report.json"
    del doc["batch"]
    _write(a, doc)
    run = subprocess.run([sys.executable, "-m", "graspcli", "merge", str(a), str(b), "-o", str(tmp_path / "m")],
                         capture_output=True, text=True)
    assert run.returncode == 2
    lines = run.stderr.strip().splitlines()
    assert "Traceback" not in run.stderr and len(lines) == 2
    assert all(line.startswith(f"graspcli merge: {a / MANIFEST}: ") for line in lines)
    assert not (tmp_path / "m" / "summary.csv").exists()
