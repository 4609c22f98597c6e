"""The folder page ``index.html``: every report listed, every link a file, nothing online."""
from __future__ import annotations

import json
import os
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

import pytest

pytest.importorskip("matplotlib")

from graspcli.batch import RunOptions, run_batch
from graspcli.render import RenderOptions, render_paths
from graspcli.render.html import index_html

from conftest import ROOT
from render_fixtures import legged_report, write_report


class Page(HTMLParser):
    """Tags, links and text of a page."""

    def __init__(self) -> None:
        super().__init__()
        self.tags: list[str] = []
        self.links: list[tuple[str, str]] = []  # (attribute, value)
        self.rows = 0
        self.style = ""
        self._in_style = False

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        self.rows += tag == "tr"
        self._in_style = tag == "style"
        for k, v in attrs:
            if k in ("href", "src", "srcset", "data", "action", "poster"):
                self.links.append((k, v))

    def handle_endtag(self, tag):
        self._in_style = False if tag == "style" else self._in_style

    def handle_data(self, data):
        if self._in_style:
            self.style += data


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("page")
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        run_batch(["specs/mls-soft-box.yaml", "specs/antipodal-point.yaml"], RunOptions(command="analyze", out_dir=out,
                                                                                         formats=("json", "csv")))
    finally:
        os.chdir(cwd)
    write_report(out, legged_report(name="odd name #1"))  # a name that must be quoted in links
    failed = {"format": "graspcli-report/1", "name": "broken", "spec": "specs/broken.yaml", "system": "grasp",
              "status": "failed", "error": "ValueError: <solver> & friends"}
    write_report(out, failed)
    (out / "garbage.report.json").write_text("{not json")
    os.chdir(ROOT)
    try:
        result = render_paths([out], RenderOptions())
    finally:
        os.chdir(cwd)
    assert result.exit_code == 2  # the unreadable report; every other one is still drawn
    assert [o.state for o in result.outcomes].count("ok") == 4
    return out


def _page(folder: Path) -> Page:
    p = Page()
    p.feed((folder / "index.html").read_text(encoding="utf-8"))
    return p


def test_every_report_in_the_folder_has_a_row(folder):
    page = _page(folder)
    reports = sorted(p.name for p in folder.glob("*.report.json"))
    assert len(reports) == 5
    assert page.rows == 1 + len(reports)  # the header row and one per report
    linked = [unquote(v) for k, v in page.links if k == "href" and v.endswith(".report.json")]
    assert sorted(set(linked)) == reports  # from its name and from its files


def test_every_link_resolves_to_a_file_in_the_folder(folder):
    page = _page(folder)
    assert page.links
    for attr, value in page.links:
        parts = urlsplit(value)
        assert not parts.scheme and not parts.netloc, f"{attr}={value!r} leaves the folder"
        target = folder / unquote(parts.path)
        assert target.is_file(), f"{attr}={value!r} points at nothing"
        assert target.resolve().parent == folder.resolve()


def test_pictures_are_embedded_and_linked(folder):
    page = _page(folder)
    srcs = {unquote(v) for k, v in page.links if k == "src"}
    assert {"mls-soft-box.grasp.png", "antipodal-point.grasp.png", "odd name #1.legged.png"} <= srcs
    assert srcs == {p.name for p in folder.glob("*.png")}
    files = {unquote(v) for k, v in page.links if k == "href"}
    assert {"summary.csv", "mls-soft-box.run.json", "mls-soft-box.report.csv"} <= files


def test_page_opens_offline(folder):
    page = _page(folder)
    assert "script" not in page.tags and "link" not in page.tags and "iframe" not in page.tags
    assert "url(" not in page.style and "@import" not in page.style and "@font-face" not in page.style
    text = (folder / "index.html").read_text(encoding="utf-8")
    assert "http:" not in text and "https:" not in text


def test_verdicts_metrics_and_problems_are_shown(folder):
    text = (folder / "index.html").read_text(encoding="utf-8")
    assert "force closure</span> (margin 1)" in text  # mls-soft-box
    assert "not force closure" in text  # antipodal-point
    assert "stable</span> (margin 0.14 m)" in text  # the legged stance, margin from its feet
    for metric in ("epsilon_l1", "min_singular", "isotropy", "volume_l1"):
        assert f"<th>{metric}</th>" in text
    mls = json.loads((folder / "mls-soft-box.report.json").read_text())
    assert f"{mls['grasps'][0]['quality']['min_singular']:.4g}" in text
    assert "ValueError: &lt;solver&gt; &amp; friends" in text  # escaped, never raw markup
    assert "unreadable" in text and "garbage" in text


def test_page_is_deterministic(folder):
    assert index_html(folder) == (folder / "index.html").read_text(encoding="utf-8")
