"""``graspcli render`` writes ``index.html`` only into a folder where it drew a report."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

pytest.importorskip("matplotlib")

from typer.testing import CliRunner

from graspcli.cli.app import app
from graspcli.render import RenderOptions, render_paths

from render_fixtures import sampled_report, write_report

OWN_PAGE = "<h1>my own page</h1>\n"


def run(args):
    return CliRunner().invoke(app, [str(a) for a in args])


def test_a_file_that_is_not_a_report_leaves_the_folder_page_alone(tmp_path):
    (tmp_path / "index.html").write_text(OWN_PAGE)
    (tmp_path / "notes.txt").write_text("hello\n")
    r = run(["render", tmp_path / "notes.txt"])
    assert r.exit_code == 2
    assert "1 not drawn" in r.output and "pages:" not in r.output
    assert (tmp_path / "index.html").read_text() == OWN_PAGE


def test_a_file_that_is_not_a_report_copied_with_o_is_said_to_be_no_report(tmp_path):
    web = tmp_path / "web"
    web.mkdir()
    (web / "notes.txt").write_text("hello\n")
    (web / ".hidden").write_text("the user's\n")
    out = tmp_path / "pictures"
    r = run(["render", web / "notes.txt", "-o", out])
    assert r.exit_code == 2
    assert "not a graspcli report" in r.output and "no such file" not in r.output
    assert not (out / ".hidden").exists()  # the folder's other files are not the report's


def test_a_spec_given_by_mistake_writes_no_page(tmp_path):
    spec = tmp_path / "s" / "box.yaml"
    spec.parent.mkdir()
    spec.write_text("name: box\nobject: {shape: {box: [0.1, 0.1, 0.1]}}\n")
    r = run(["render", spec])
    assert r.exit_code == 2
    assert sorted(p.name for p in spec.parent.iterdir()) == ["box.yaml"]


def test_a_folder_of_unreadable_reports_writes_no_page(tmp_path):
    (tmp_path / "garbage.report.json").write_text("{not json")
    result = render_paths([tmp_path], RenderOptions())
    assert result.exit_code == 2 and result.indexes == ()
    assert not (tmp_path / "index.html").exists()


def test_only_the_folders_with_a_drawn_report_get_a_page(tmp_path):
    good, other = tmp_path / "good", tmp_path / "other"
    path = write_report(good, sampled_report(1))
    other.mkdir()
    (other / "index.html").write_text(OWN_PAGE)
    (other / "notes.json").write_text(json.dumps({"hello": 1}))
    result = render_paths([path, other / "notes.json"], RenderOptions())
    assert result.exit_code == 2
    assert result.indexes == (str(good / "index.html"),)
    assert "cube-sampled.grasp.png" in (good / "index.html").read_text()
    assert (other / "index.html").read_text() == OWN_PAGE


def test_a_drawn_report_not_named_report_json_writes_no_empty_page(tmp_path):
    """The page lists ``*.report.json`` only: a report under another name would leave it empty."""
    path = write_report(tmp_path, sampled_report(1))
    renamed = path.rename(tmp_path / "cube.json")
    (tmp_path / "index.html").write_text(OWN_PAGE)
    result = render_paths([renamed], RenderOptions())
    assert [o.state for o in result.outcomes] == ["ok"] and result.indexes == ()
    assert (tmp_path / "index.html").read_text() == OWN_PAGE


def test_a_path_that_does_not_exist_says_so(tmp_path):
    missing = tmp_path / "nonexistent"
    r = run(["render", missing])
    assert r.exit_code == 2
    assert f"{missing}: no such file or folder" in r.output
    assert not missing.exists()


def test_an_existing_folder_without_reports_says_it_holds_none(tmp_path: Path):
    r = run(["render", tmp_path])
    assert r.exit_code == 2
    assert f"{tmp_path}: no *.report.json in this folder" in r.output
    assert not (tmp_path / "index.html").exists()
