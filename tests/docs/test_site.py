"""The documentation site: built strictly, then every page opened by a real headless Chromium.

The site is built with ``mkdocs build --strict`` (the ``docs`` extra) into a temporary folder and
served on the loopback (the search index is fetched over http:, which file: pages may not do).
Every page must show its pictures, link only to pages and files of the site (or anchors on the
page), log no console error and request nothing from another host: the Material theme's web
fonts are off and nothing else is loaded from outside. A screenshot of the home page is kept
(``$GRASPCLI_TEST_ARTIFACTS/docs/index.png`` when set, else pytest's temporary folder).
"""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from browser import Served, artifacts_dir, chromium_session
from conftest import ROOT

pytest.importorskip("mkdocs", reason='the docs extra is not installed: pip install -e ".[docs]"')
pytest.importorskip("material", reason='the docs extra is not installed: pip install -e ".[docs]"')
pytest.importorskip("mkdocstrings", reason='the docs extra is not installed: pip install -e ".[docs]"')

#: Longest the site may take to build [s] (about 10 s on an idle machine).
BUILD_TIMEOUT_S = 600


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("site")
    proc = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(out)],
                          cwd=ROOT, capture_output=True, text=True, timeout=BUILD_TIMEOUT_S,
                          env={**os.environ, "NO_MKDOCS_2_WARNING": "1"})
    assert proc.returncode == 0, f"mkdocs build --strict failed\n{proc.stderr}"
    return out


@pytest.fixture(scope="module")
def served(site):
    with Served(site) as s:
        yield s


@pytest.fixture(scope="module")
def visits(site, served, tmp_path_factory):
    pages = sorted(p.relative_to(site).as_posix() for p in site.rglob("*.html") if p.name != "404.html")
    shots = artifacts_dir(tmp_path_factory, "docs")
    browser = chromium_session()
    try:
        out = {}
        for page in pages:
            shot = shots / "index.png" if page == "index.html" else None
            out[page] = browser.visit(served.base + page, screenshot=shot)
        print(f"screenshot of the docs' home page: {shots / 'index.png'}")
        return out
    finally:
        browser.close()


def test_every_page_of_the_nav_is_built(site):
    import yaml

    def pages(nav):
        for item in nav:
            for v in (item.values() if isinstance(item, dict) else [item]):
                yield from (pages(v) if isinstance(v, list) else [v])

    nav = yaml.safe_load((ROOT / "mkdocs.yml").read_text(encoding="utf-8"))["nav"]
    listed = sorted(pages(nav))
    assert listed == sorted(p.relative_to(ROOT / "docs").as_posix() for p in (ROOT / "docs").rglob("*.md"))
    for md in listed:
        assert (site / md.replace(".md", ".html")).is_file()


def test_every_page_passes_in_the_browser(visits, served):
    problems = {page: v.problems(exists=served.exists) for page, v in visits.items()}
    assert {p: ps for p, ps in problems.items() if ps} == {}


def test_pages_show_the_tools_pictures(visits):
    pictures = {Path(i["src"]).name for v in visits.values() for i in v.images}
    assert {"mls-soft-box.grasp.png", "quadruped-stand.legged.png", "eight-cable-crossed.cable.png"} <= pictures
    for v in visits.values():
        for img in v.images:
            assert img["width"] > 0 and img["height"] > 0


def test_the_api_page_documents_the_public_packages(visits):
    api = visits["api.html"]
    assert "Python API" in api.title
    anchors = {href.split("#", 1)[1] for href in api.links if "#" in href}
    for name in ("graspcli.forces.solve_batch", "graspcli.forces.build_force_program",
                 "graspcli.closure.force_closure.force_closure", "graspcli.quality.rank"):
        assert name in anchors, name


def test_home_page_screenshot_is_kept(visits):
    shot = visits["index.html"].screenshot
    assert shot is not None and shot.stat().st_size > 10_000
