"""``-o -`` / ``--stdout``: each report as one JSON line on stdout, logs on stderr, the same exit codes."""
from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from graspcli.cli.app import app
from graspcli.cli.run import report_line

from conftest import ROOT, load_report

runner = CliRunner()
SPECS = ["specs/cube-four-point.yaml", "specs/planar-four-cable.yaml", "specs/quadruped-stand.yaml"]


@pytest.fixture(autouse=True)
def in_root(monkeypatch):
    monkeypatch.chdir(ROOT)


def strict(line: str) -> dict:
    def bad(c):
        raise ValueError(f"non-strict JSON constant {c}")

    return json.loads(line, parse_constant=bad)


def test_each_report_is_one_json_line_equal_to_its_file(tmp_path):
    r = runner.invoke(app, ["analyze", *SPECS, "-o", str(tmp_path), "-q"])
    assert r.exit_code == 0, r.output
    r = runner.invoke(app, ["analyze", *SPECS, "-o", "-"])
    assert r.exit_code == 0, r.stderr
    lines = r.stdout.splitlines()
    assert len(lines) == len(SPECS)
    for spec, line in zip(SPECS, lines):  # input order
        report = strict(line)
        name = spec.split("/")[-1].removesuffix(".yaml")
        assert report == load_report(tmp_path / f"{name}.report.json")
    assert "{" not in r.stderr  # logs only: one line per spec and the tally
    assert "-> stdout" in r.stderr and "summary in" not in r.stderr


def test_lines_keep_input_order_with_workers():
    specs = [*SPECS, "specs/mls-soft-box.yaml", "specs/three-finger-cylinder.yaml"][::-1]
    r = runner.invoke(app, ["optimize", *specs, "-o", "-", "-q", "-j", "2"])
    assert r.exit_code == 0, r.stderr
    assert [strict(x)["spec"] for x in r.stdout.splitlines()] == specs


def test_in_order_buffer_waits_for_earlier_specs(capsys):
    from graspcli.cli.run import _InOrder

    buf = _InOrder(["a", "b", "a", "c"], None)
    buf.put("b", ["B"])
    buf.put("a", ["A1"])
    assert capsys.readouterr().out == "A1\nB\n"
    buf.put("c", ["C"])  # waits for the second "a"
    assert capsys.readouterr().out == ""
    buf.put("a", [])  # an invalid spec: no line, but the next may go
    assert capsys.readouterr().out == "C\n"


def test_stdout_flag_is_dash_o(tmp_path):
    a = runner.invoke(app, ["optimize", SPECS[0], "--stdout", "-q"])
    b = runner.invoke(app, ["optimize", SPECS[0], "-o", "-", "-q"])
    assert a.exit_code == b.exit_code == 0
    assert a.stdout == b.stdout and a.stdout.count("\n") == 1
    assert strict(a.stdout)["command"] == "optimize"


def test_stdout_flag_with_a_folder_is_refused(tmp_path, monkeypatch):
    # --stdout -o DIR wrote to stdout and dropped -o without a word
    monkeypatch.chdir(tmp_path)
    r = runner.invoke(app, ["optimize", str(ROOT / SPECS[0]), "--stdout", "-o", "mydir", "-q"])
    assert r.exit_code == 2 and "give one of them" in r.output and r.stdout.count("{") == 0, r.output
    assert list(tmp_path.iterdir()) == []


def test_exit_codes_are_unchanged(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("object: {shape: {sphere: 0.05}}\ncontacts: [{position: [0, 0, 0.05], normal: [0, 0, 0]}]\n")
    r = runner.invoke(app, ["analyze", SPECS[0], str(bad), "-o", "-", "-q"])
    assert r.exit_code == 2
    assert [strict(x)["name"] for x in r.stdout.splitlines()] == ["cube-four-point"]  # nothing for the invalid spec
    assert "bad.yaml: contacts[0].normal" in r.stderr


def test_a_spec_on_stdin_to_stdout():
    text = (ROOT / SPECS[0]).read_text()
    r = runner.invoke(app, ["analyze", "-", "-o", "-", "-q"], input=text)
    assert r.exit_code == 0, r.stderr
    report = strict(r.stdout)
    assert report["spec"] == "-" and report["name"] == "cube-four-point"


@pytest.mark.parametrize("extra", [["--format", "csv"], ["--format", "both"], ["--resume"], ["--render"]])
def test_options_that_need_a_folder_are_refused(extra):
    r = runner.invoke(app, ["analyze", SPECS[0], "-o", "-", *extra])
    assert r.exit_code == 2
    assert "needs an output folder" in r.output and r.stdout.count("{") == 0


def test_report_line_keeps_every_number():
    text = '{\n  "b": [0.1, 1e-300, -2.5],\n  "a": "π"\n}\n'
    assert report_line(text) == '{"a":"π","b":[0.1,1e-300,-2.5]}'
