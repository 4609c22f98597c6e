"""The folder page ``index.html`` that ``render`` writes, opened by a real headless Chromium.

One browser session for the module (tests/browser.py); the page is the one a user opens from
disk after ``graspcli analyze ... --render``: every picture loads, every link names a file that
exists, the console holds no error and no request leaves the machine. A full-page screenshot is
kept as the test's artefact (``$GRASPCLI_TEST_ARTIFACTS/render/index.png`` when that is set,
else in pytest's temporary folder; the test's output names it).
"""
from __future__ import annotations

import os
from pathlib import Path
from urllib.parse import unquote, urlsplit

import pytest

pytest.importorskip("matplotlib")

from graspcli.batch import RunOptions, run_batch
from graspcli.render import RenderOptions, render_paths

from browser import artifacts_dir, chromium_session, file_exists
from conftest import ROOT

#: One report of every picture kind: a grasp, a sampled grasp (grasps, quality), a stance, a cable robot
#: with its workspace scan; the CSV format too, so the page links report tables.
SPECS = ["specs/mls-soft-box.yaml", "specs/sampling/box-antipodal.yaml", "specs/quadruped-stand.yaml",
         "specs/planar-four-cable.yaml"]


@pytest.fixture(scope="module")
def browser():
    b = chromium_session()
    yield b
    b.close()


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("browser page") / "out #1"  # a name that must be quoted in URLs
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        run_batch(SPECS, RunOptions(command="analyze", out_dir=out, formats=("json", "csv")))
        result = render_paths([out], RenderOptions())
    finally:
        os.chdir(cwd)
    assert result.exit_code == 0
    return out


@pytest.fixture(scope="module")
def visit(browser, folder, tmp_path_factory):
    shot = artifacts_dir(tmp_path_factory, "render") / "index.png"
    v = browser.visit((folder / "index.html").as_uri(), screenshot=shot)
    print(f"screenshot of {folder / 'index.html'}: {shot}")
    return v


def test_every_picture_loads(visit, folder):
    drawn = sorted(p.name for p in folder.glob("*.png"))
    assert {"mls-soft-box.grasp.png", "box-antipodal.quality.png", "box-antipodal.grasps.png",
            "quadruped-stand.legged.png", "planar-four-cable.cable.png", "planar-four-cable.workspace.png"} <= set(drawn)
    assert sorted(Path(unquote(urlsplit(i["src"]).path)).name for i in visit.images) == drawn
    assert [p for p in visit.problems() if p.startswith("picture")] == []
    for img in visit.images:
        assert img["width"] == 1200  # the pictures' fixed pixel width, as drawn


def test_every_link_resolves_to_a_file(visit):
    assert len(visit.links) > 20
    assert [p for p in visit.problems(exists=file_exists) if p.startswith("link")] == []


def test_no_console_error_and_no_request_leaves_the_machine(visit):
    assert visit.requests  # the page and its pictures were requested, from disk
    assert all(u.startswith("file://") for u in visit.requests)
    assert visit.problems(exists=file_exists) == []


def test_screenshot_is_kept(visit):
    from PIL import Image

    with Image.open(visit.screenshot) as im:
        assert im.width > 1000 and im.height > 1000  # the whole page, beyond the window's height


def test_a_missing_picture_and_an_outside_request_are_caught(browser, tmp_path):
    """The checks fail where they should: a picture that is gone, a link to nothing, a remote font."""
    page = tmp_path / "bad.html"
    page.write_text('<html><head><link rel="stylesheet" href="http://example.invalid/x.css"></head>'
                    '<body><img src="gone.png"><a href="nothing.csv">n</a><a href="#nowhere">x</a></body></html>')
    problems = browser.visit(page.as_uri()).problems(exists=file_exists)
    assert any(p.startswith("picture does not load") and "gone.png" in p for p in problems)
    assert any(p.startswith("link resolves to nothing") and "nothing.csv" in p for p in problems)
    assert "link to a missing anchor on the page: #nowhere" in problems
    assert any(p.startswith("request leaves the machine: http://example.invalid/x.css") for p in problems)
    assert any(p.startswith("console SEVERE") for p in problems)


def test_without_chromium_the_tests_skip_with_the_reason(monkeypatch):
    import browser as browser_module

    monkeypatch.setattr(browser_module, "_find", lambda names: None)
    assert browser_module.chromium_paths() == (
        "chromium and chromedriver not found: apt-get install -y chromium chromium-driver")
    with pytest.raises(pytest.skip.Exception, match="no headless browser: chromium and chromedriver not found"):
        browser_module.chromium_session()
