"""A real headless Chromium for the tests of pages: one session, the checks a reader's browser makes.

``chromium_session()`` starts Chromium from the system's packages (``chromium`` and
``chromium-driver``: ``/usr/bin/chromium``, ``/usr/bin/chromedriver``) through selenium, or skips
the calling tests with the reason. ``Browser.visit(url)`` opens a page, scrolls it so that lazy
pictures load, and returns what the page did: its pictures and their natural sizes, its links,
its console messages and every URL it requested (from the DevTools performance log). A page
passes ``problems(...) == []`` when every picture loads, every link resolves, the console holds
no error and no request left the machine (only ``file:``, ``data:``, ``about:``, ``blob:`` and
the loopback host). Host names other than the loopback do not resolve in this browser at all, so a
page that tries to reach out fails here rather than reaching anything.
"""
from __future__ import annotations

import base64
import json
import os
import shutil
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import unquote, urlsplit

import pytest

#: Where Debian's packages put the browser and its driver; PATH is searched first.
CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome")
DRIVER_NAMES = ("chromedriver",)
FALLBACK_DIRS = ("/usr/bin", "/usr/lib/chromium")
#: Schemes a page may load from without leaving the machine, and the loopback hosts.
LOCAL_SCHEMES = ("file", "data", "about", "blob", "chrome-error")
LOOPBACK = ("127.0.0.1", "localhost")
#: How long a page may take to load [s] (pictures of a folder page are a few MB, from disk).
PAGE_LOAD_TIMEOUT_S = 60
#: Screenshots of the pages go here when set (else the calling test's temporary folder).
ARTIFACTS_ENV = "GRASPCLI_TEST_ARTIFACTS"


def _find(names: tuple[str, ...]) -> str | None:
    for name in names:
        found = shutil.which(name)
        if found:
            return found
        for d in FALLBACK_DIRS:
            if os.access(Path(d) / name, os.X_OK):
                return str(Path(d) / name)
    return None


def chromium_paths() -> tuple[str, str] | str:
    """(browser, driver) paths, or the reason the browser tests cannot run here."""
    try:
        import selenium  # noqa: F401
    except ImportError:
        return 'selenium is not installed: pip install -e ".[test]"'
    browser, driver = _find(CHROMIUM_NAMES), _find(DRIVER_NAMES)
    if browser is None or driver is None:
        missing = " and ".join(n for n, p in (("chromium", browser), ("chromedriver", driver)) if p is None)
        return f"{missing} not found: apt-get install -y chromium chromium-driver"
    return browser, driver


@dataclass(frozen=True)
class Visit:
    """What one page did in the browser."""

    url: str
    title: str
    images: tuple[dict, ...]  # {src, complete, width, height}
    links: tuple[str, ...]  # resolved href of every <a>
    missing_fragments: tuple[str, ...]  # same-page #ids that are not on the page
    console: tuple[dict, ...]  # {level, message}
    requests: tuple[str, ...]  # every URL the page asked for
    screenshot: Path | None = None

    def problems(self, exists: Callable[[str], bool] | None = None) -> list[str]:
        """Every way the page falls short; ``exists(url) -> bool`` checks a local link's target."""
        out: list[str] = []
        for img in self.images:
            if not img["complete"] or not img["width"] or not img["height"]:
                out.append(f"picture does not load: {img['src']} (natural size {img['width']} x {img['height']})")
        for href in self.links:
            if not is_local(href):
                out.append(f"link leaves the machine: {href}")
            elif exists is not None and not exists(href):
                out.append(f"link resolves to nothing: {href}")
        out += [f"link to a missing anchor on the page: #{f}" for f in self.missing_fragments]
        out += [f"console {m['level']}: {m['message']}" for m in self.console if m["level"] in ("SEVERE", "ERROR")]
        out += [f"request leaves the machine: {u}" for u in self.requests if not is_local(u)]
        return out


def is_local(url: str) -> bool:
    """Whether loading ``url`` stays on this machine."""
    parts = urlsplit(url)
    if parts.scheme in LOCAL_SCHEMES:
        return True
    return parts.scheme in ("http", "https", "ws", "wss") and parts.hostname in LOOPBACK


def file_exists(url: str, root: Path | None = None, base: str | None = None) -> bool:
    """Whether a local link names an existing file: a ``file:`` URL, or a URL under ``base`` served from ``root``."""
    parts = urlsplit(url)
    if parts.scheme == "file":
        path = Path(unquote(parts.path))
    elif base is not None and root is not None and url.startswith(base):
        path = root / unquote(urlsplit(url[len(base):]).path).lstrip("/")
    else:
        return parts.scheme in ("data", "about", "blob")
    return path.is_file() or (path.is_dir() and (path / "index.html").is_file())


_PAGE_STATE = """
const imgs = Array.from(document.images);
const here = location.href.split('#')[0];
const frags = Array.from(document.querySelectorAll('a[href]'))
  .map(a => a.href).filter(h => h.split('#')[0] === here && h.includes('#'))
  .map(h => decodeURIComponent(h.split('#')[1])).filter(f => f && !document.getElementById(f));
return {
  title: document.title,
  images: imgs.map(i => ({src: i.currentSrc || i.src, complete: i.complete,
                          width: i.naturalWidth, height: i.naturalHeight})),
  links: Array.from(document.querySelectorAll('a[href]')).map(a => a.href),
  missing: Array.from(new Set(frags)),
};
"""

_LOAD_PICTURES = """
const done = arguments[arguments.length - 1];
const imgs = Array.from(document.images);
for (const i of imgs) { i.loading = 'eager'; i.scrollIntoView(); }
window.scrollTo(0, 0);
Promise.all(imgs.map(i => i.complete ? null : new Promise(r => { i.onload = r; i.onerror = r; })))
  .then(() => done(true));
"""


class Browser:
    """One headless Chromium session (start it once per test module)."""

    def __init__(self, browser: str, driver: str) -> None:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service

        opts = webdriver.ChromeOptions()
        opts.binary_location = browser
        for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                    "--window-size=1400,1000", "--no-first-run", "--disable-background-networking",
                    "--disable-component-update", "--disable-default-apps", "--disable-extensions",
                    "--disable-sync", "--allow-file-access-from-files",
                    # nothing but the loopback resolves: a page cannot reach another host
                    '--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1, EXCLUDE localhost'):
            opts.add_argument(arg)
        opts.set_capability("goog:loggingPrefs", {"browser": "ALL", "performance": "ALL"})
        self.driver = webdriver.Chrome(service=Service(driver), options=opts)
        self.driver.set_page_load_timeout(PAGE_LOAD_TIMEOUT_S)
        self.driver.set_script_timeout(PAGE_LOAD_TIMEOUT_S)

    def close(self) -> None:
        self.driver.quit()

    def _drain(self) -> tuple[list[dict], list[str]]:
        console = [{"level": e["level"], "message": e["message"]} for e in self.driver.get_log("browser")]
        requests = []
        for entry in self.driver.get_log("performance"):
            msg = json.loads(entry["message"])["message"]
            if msg.get("method") == "Network.requestWillBeSent":
                requests.append(msg["params"]["request"]["url"])
        return console, requests

    def visit(self, url: str, screenshot: Path | None = None) -> Visit:
        """Open ``url``, let every picture load, and record the page; save a full-page PNG to ``screenshot``."""
        self._drain()  # what earlier pages left in the logs
        self.driver.get(url)
        self.driver.execute_async_script(_LOAD_PICTURES)
        state = self.driver.execute_script(_PAGE_STATE)
        if screenshot is not None:
            shot = self.driver.execute_cdp_cmd("Page.captureScreenshot",
                                               {"format": "png", "captureBeyondViewport": True})
            screenshot.parent.mkdir(parents=True, exist_ok=True)
            screenshot.write_bytes(base64.b64decode(shot["data"]))
        console, requests = self._drain()
        return Visit(url, state["title"], tuple(state["images"]), tuple(state["links"]), tuple(state["missing"]),
                     tuple(console), tuple(requests), screenshot)


def artifacts_dir(tmp_path_factory, name: str) -> Path:
    """Where a module's screenshots go: ``$GRASPCLI_TEST_ARTIFACTS/NAME`` or a pytest temporary folder."""
    root = os.environ.get(ARTIFACTS_ENV)
    if root:
        path = Path(root) / name
        path.mkdir(parents=True, exist_ok=True)
        return path
    return tmp_path_factory.mktemp(f"{name}-screenshots", numbered=True)


def chromium_session():
    """A started :class:`Browser`, or a pytest skip that says why there is none."""
    found = chromium_paths()
    if isinstance(found, str):
        pytest.skip(f"no headless browser: {found}")
    return Browser(*found)


@dataclass
class Served:
    """A folder served over HTTP on the loopback (a built site needs http: for its search index)."""

    root: Path
    base: str = ""
    _server: object = field(default=None, repr=False)

    def __enter__(self) -> Served:
        import functools
        import threading
        from http.server import SimpleHTTPRequestHandler, ThreadingHTTPServer

        class Quiet(SimpleHTTPRequestHandler):
            def log_message(self, *args) -> None:  # the tests read the browser's logs, not the server's
                pass

        handler = functools.partial(Quiet, directory=str(self.root))
        self._server = ThreadingHTTPServer(("127.0.0.1", 0), handler)
        self.base = f"http://127.0.0.1:{self._server.server_address[1]}/"
        threading.Thread(target=self._server.serve_forever, daemon=True).start()
        return self

    def __exit__(self, *exc) -> None:
        self._server.shutdown()
        self._server.server_close()

    def exists(self, url: str) -> bool:
        return file_exists(url, self.root, self.base)
