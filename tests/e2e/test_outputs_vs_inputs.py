"""An output of a spec never replaces one of its inputs, and a run never removes one as stale.

A spec's outputs are named after it (``NAME.report.json``, ``NAME.synergies.csv``,
``NAME.profile.yaml``, ``NAME.run.json``) in ``-o DIR``, and the run writes its tables there
(``summary.csv``, ``contacts.csv``, ...). When one of those files *is* one of the spec's inputs (the
spec file, a posture table, a hand file: the same file by device and inode, whatever path names it),
the spec is invalid (exit 2, one located line): nothing of it is written and nothing removed, and the
batch's other specs go on.
"""
from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from typer.testing import CliRunner

from graspcli.cli.app import app

from conftest import ROOT, SPECS

runner = CliRunner()

HAND = ROOT / "hands" / "anthropomorphic.yaml"
POSTURES = ROOT / "hands" / "anthropomorphic-postures.csv"

SYNERGIES = """system: kinematics
name: {name}
hand: {hand}
synergies:
  postures: {postures}
  components: 3
"""

FIX = "write to another folder (-o DIR) or rename the spec"
SYN = f"syn.yaml: synergies.postures: output ./syn.synergies.csv would overwrite this input; {FIX}"


def _run(*args: str):
    return runner.invoke(app, [*args, "-q"])


def _lines(r) -> list[str]:
    return [ln for ln in r.output.splitlines() if ln.strip()]


def _synergies_spec(folder: Path, postures: str = "syn.synergies.csv", name: str = "syn") -> Path:
    p = folder / f"{name}.yaml"
    p.write_text(SYNERGIES.format(name=name, hand=HAND, postures=postures))
    return p


@pytest.mark.parametrize("named", ["syn.synergies.csv", "./syn.synergies.csv"])
def test_a_posture_table_named_as_the_spec_s_output_table_is_refused_and_kept(tmp_path, monkeypatch, named):
    """The posture table was overwritten by the run's synergy table, then removed by the next run as stale."""
    monkeypatch.chdir(tmp_path)
    data = POSTURES.read_bytes()
    Path("syn.synergies.csv").write_bytes(data)
    _synergies_spec(tmp_path, named)
    for _ in range(2):  # the second run used to fail on the overwritten table, then remove it
        r = _run("kinematics", "syn.yaml", "-o", ".")
        assert r.exit_code == 2, r.output
        assert _lines(r) == [SYN]
        assert Path("syn.synergies.csv").read_bytes() == data
        assert not list(tmp_path.glob("syn.report.*")) and not Path("syn.run.json").exists()


def test_the_same_spec_writes_its_table_to_another_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("syn.synergies.csv").write_bytes(POSTURES.read_bytes())
    _synergies_spec(tmp_path)
    r = _run("kinematics", "syn.yaml", "-o", "out")
    assert r.exit_code == 0, r.output
    assert Path("out/syn.synergies.csv").read_bytes() != Path("syn.synergies.csv").read_bytes()
    assert Path("syn.synergies.csv").read_bytes() == POSTURES.read_bytes()


@pytest.mark.parametrize("how", ["symlinked input", "symlinked output folder"])
def test_a_symlink_is_the_file_it_points_to(tmp_path, monkeypatch, how):
    """``postures: p.csv``, a symlink to ``syn.synergies.csv``; or ``-o`` a symlink to the spec's folder."""
    monkeypatch.chdir(tmp_path)
    data = POSTURES.read_bytes()
    specs = tmp_path / "specs"
    specs.mkdir()
    (specs / "syn.synergies.csv").write_bytes(data)
    if how == "symlinked input":
        os.symlink("syn.synergies.csv", specs / "p.csv")
        _synergies_spec(specs, "p.csv")
        out, shown = "specs", "specs/syn.synergies.csv"
    else:
        _synergies_spec(specs)
        os.symlink("specs", "out")
        out, shown = "out", "out/syn.synergies.csv"
    r = _run("kinematics", "specs/syn.yaml", "-o", out)
    assert r.exit_code == 2, r.output
    assert _lines(r) == [f"specs/syn.yaml: synergies.postures: output {shown} would overwrite this input; {FIX}"]
    assert (specs / "syn.synergies.csv").read_bytes() == data
    assert not (specs / "syn.report.json").exists()


def _parallel_jaw_spec(folder: Path, file: str, hand: str) -> Path:
    text = (SPECS / "parallel-jaw-box.yaml").read_text()
    assert "hand: ../hands/parallel-jaw.yaml" in text and "name: parallel-jaw-box" in text
    p = folder / file
    p.write_text(text.replace("hand: ../hands/parallel-jaw.yaml", f"hand: {hand}")
                 .replace("name: parallel-jaw-box", "name: pj"))
    return p


def test_a_hand_file_named_as_the_spec_s_profile_is_refused_and_kept(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    hand = (ROOT / "hands" / "parallel-jaw.yaml").read_bytes()
    Path("pj.profile.yaml").write_bytes(hand)
    _parallel_jaw_spec(tmp_path, "pj.yaml", "pj.profile.yaml")
    r = _run("analyze", "pj.yaml", "-o", ".")
    assert r.exit_code == 2, r.output
    assert _lines(r) == [f"pj.yaml: hand: output ./pj.profile.yaml would overwrite this input; {FIX}"]
    assert Path("pj.profile.yaml").read_bytes() == hand
    assert not Path("pj.report.json").exists() and not Path("pj.run.json").exists()


def test_a_spec_file_named_as_its_own_profile_is_refused_and_kept(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    spec = _parallel_jaw_spec(tmp_path, "pj.profile.yaml", str(ROOT / "hands" / "parallel-jaw.yaml"))
    text = spec.read_bytes()
    for _ in range(2):
        r = _run("analyze", "pj.profile.yaml", "-o", ".")
        assert r.exit_code == 2, r.output
        assert _lines(r) == [f"pj.profile.yaml: output ./pj.profile.yaml would overwrite this spec; {FIX}"]
        assert spec.read_bytes() == text
        assert not Path("pj.report.json").exists()


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_the_other_specs_of_the_batch_get_their_reports(tmp_path, monkeypatch, jobs):
    monkeypatch.chdir(tmp_path)
    Path("syn.synergies.csv").write_bytes(POSTURES.read_bytes())
    _synergies_spec(tmp_path)
    _synergies_spec(tmp_path, str(POSTURES), name="other")
    r = _run("kinematics", "syn.yaml", "other.yaml", "-o", ".", "-j", jobs)
    assert r.exit_code == 2, r.output
    assert _lines(r) == [SYN]
    assert json.loads(Path("other.report.json").read_text())["status"] == "ok"
    assert Path("other.synergies.csv").exists()
    assert [row.split(",")[1] for row in Path("summary.csv").read_text().splitlines()[1:]] == ["other"]
    assert Path("syn.synergies.csv").read_bytes() == POSTURES.read_bytes()


def test_a_run_table_that_is_an_input_is_neither_replaced_nor_removed(tmp_path, monkeypatch):
    """A posture table named ``summary.csv`` in ``-o``: the run's summary would replace it as the run ends."""
    monkeypatch.chdir(tmp_path)
    Path("summary.csv").write_bytes(POSTURES.read_bytes())
    _synergies_spec(tmp_path, "summary.csv")
    _synergies_spec(tmp_path, str(POSTURES), name="other")
    r = _run("kinematics", "syn.yaml", "other.yaml", "-o", ".")
    assert r.exit_code == 2, r.output
    assert _lines(r) == [
        "syn.yaml: synergies.postures: the run's table ./summary.csv would overwrite this input; write to another "
        "folder (-o DIR) or move the input",
        "summary.csv: not written, nor any other table of this run: it is an input of a spec of this run (see its "
        "line); write to another folder (-o DIR)"]
    assert Path("summary.csv").read_bytes() == POSTURES.read_bytes()
    assert json.loads(Path("other.report.json").read_text())["status"] == "ok"
    assert not list(tmp_path.glob("summary.*.csv")) and not list(tmp_path.glob("*.partial"))
    assert not list(tmp_path.glob(".*.partial"))


def test_an_input_an_earlier_run_overwrote_is_not_removed_as_stale(tmp_path, monkeypatch):
    """A folder an earlier version left: the record lists the posture table among the outputs (it wrote it) and
    the inputs; the table, now the synergy table, no longer loads as postures. The stale report and record go,
    the table stays."""
    monkeypatch.chdir(tmp_path)
    _synergies_spec(tmp_path)
    Path("syn.synergies.csv").write_text("posture,alpha_1,alpha_2,alpha_3\np0,0.1,0.2,0.3\n")
    Path("syn.report.json").write_text(json.dumps({"format": "graspcli-report/1", "name": "syn", "status": "ok"}))
    Path("syn.run.json").write_text(json.dumps({
        "inputs": "0" * 64, "spec": "syn.yaml", "files": [{"path": "syn.synergies.csv", "sha256": "0" * 64}],
        "outputs": ["syn.report.json", "syn.run.json", "syn.synergies.csv"]}))
    r = _run("kinematics", "syn.yaml", "-o", ".")
    assert r.exit_code == 2, r.output
    assert "syn.yaml: removed stale outputs of an earlier run: syn.report.json, syn.run.json" in _lines(r)
    assert Path("syn.synergies.csv").exists()
    assert not Path("syn.report.json").exists() and not Path("syn.run.json").exists()


def test_an_input_under_the_spec_s_earlier_name_is_not_removed(tmp_path, monkeypatch):
    """The spec was named ``old`` and wrote ``old.synergies.csv``; renamed, it reads a posture table saved under
    that name. Its earlier name's outputs go, that table stays."""
    monkeypatch.chdir(tmp_path)
    Path("old.synergies.csv").write_bytes(POSTURES.read_bytes())
    _synergies_spec(tmp_path, "old.synergies.csv")
    Path("old.report.json").write_text(json.dumps({"format": "graspcli-report/1", "name": "old", "status": "ok"}))
    Path("old.run.json").write_text(json.dumps({
        "inputs": "0" * 64, "spec": "syn.yaml", "files": [],
        "outputs": ["old.report.json", "old.run.json", "old.synergies.csv"]}))
    r = _run("kinematics", "syn.yaml", "-o", ".")
    assert r.exit_code == 0, r.output
    assert _lines(r) == ["syn.yaml: name: removed the outputs of its earlier name 'old': old.report.json, old.run.json"]
    assert Path("old.synergies.csv").read_bytes() == POSTURES.read_bytes()
    assert json.loads(Path("syn.report.json").read_text())["status"] == "ok"
