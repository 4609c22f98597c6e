"""Every example in the README and the docs runs as shown.

The conventions (also in docs/development.md, "Examples that are tested"):

- A ```` ```console ```` block is a shell session: each ``$ `` line is a command, run by bash in a
  scratch copy of the repository's ``specs/``, ``hands/``, ``meshes/`` and ``tests/data/``, with
  ``graspcli`` running this tree's package. The lines after a command, up to the next ``$ ``, are
  its output (stdout and stderr together), compared line by line; a line ``...`` stands for any
  number of lines. Two lines that differ match when they differ only in numbers with a decimal
  point, which agree as a snapshot's floats do (:func:`snapshot_compare.close`): a solver's last
  digits are another machine's (another BLAS kernel rounds the problem data otherwise). A command shown without output has its output unchecked. Every command must
  exit 0, unless the next command is ``$ echo $?`` and the line after it gives the status.
- The console blocks of one page run in order in one scratch folder, so a later block may use the
  files an earlier one wrote. A block preceded by ``<!-- docs-test: slow -->`` runs only with
  ``pytest -m slow``, in a folder of its own (with the page's other slow blocks, in order).
- A ```` ```yaml title="specs/NAME.yaml" ```` block is a whole file: it is written to that path of
  the scratch folder (before the console blocks after it run) and every such spec of the page must
  pass ``graspcli validate``; a title naming a shipped file shows that file and must equal it. A
  titled block under ``hands/`` is written, not validated alone (a spec naming it validates it).
  An untitled ```` ```yaml ```` block is a fragment and must be YAML.
- Other blocks (```` ```bash ````, ```` ```python ````, plain ```` ``` ````) are illustrations and
  are not run.
- The pages show runs after the install steps they give, the optional ``graspcli warmup`` among
  them. The one line a run prints while numba compiles (:data:`COMPILE_NOTICE`) is set aside, and
  nothing else, so an example also passes on a cold cache; the slow examples run after the warm-up.
"""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest
import yaml

from conftest import ROOT
from snapshot_compare import close

PAGES = sorted([ROOT / "README.md", *(ROOT / "docs").rglob("*.md")])
#: Folders of the repository copied into each scratch folder: what the examples read.
COPIED = ("specs", "hands", "meshes", "tests/data")
SLOW_MARK = "<!-- docs-test: slow -->"
FENCE = re.compile(r"^(`{3,})\s*([\w+-]*)\s*(.*)$")
TITLE = re.compile(r'title="([^"]+)"')
#: Longest a single example command may run [s] (the slowest shipped example is the whole batch).
COMMAND_TIMEOUT_S = 1800


@dataclass(frozen=True)
class Block:
    """One fenced block of a page: its language, title, first line number and text."""

    page: Path
    line: int  # 1-based line of the opening fence
    lang: str
    title: str | None
    text: str
    slow: bool

    @property
    def where(self) -> str:
        return f"{self.page.relative_to(ROOT)}:{self.line}"


def blocks(page: Path) -> list[Block]:
    """The fenced blocks of ``page`` at the top level of the text (not indented)."""
    lines = page.read_text(encoding="utf-8").split("\n")
    out: list[Block] = []
    i = 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        fence, lang, rest = m.groups()
        t = TITLE.search(rest)
        j = i + 1
        while j < len(lines) and not lines[j].startswith(fence):
            j += 1
        before = next((lines[k].strip() for k in range(i - 1, -1, -1) if lines[k].strip()), "")
        out.append(Block(page, i + 1, lang, t.group(1) if t else None, "\n".join(lines[i + 1:j]),
                         before == SLOW_MARK))
        i = j + 1
    return out


@dataclass(frozen=True)
class Command:
    """One ``$`` line of a console block with the output shown for it and its expected status."""

    line: int
    cmd: str
    shown: tuple[str, ...]
    status: int


def commands(block: Block) -> list[Command]:
    """The commands of a console block; ``$ echo $?`` lines become the previous command's status."""
    raw: list[tuple[int, str, list[str]]] = []
    for n, text in enumerate(block.text.split("\n")):
        if text.startswith("$ "):
            raw.append((block.line + 1 + n, text[2:].strip(), []))
        elif raw:
            raw[-1][2].append(text.rstrip())
        elif text.strip():
            raise AssertionError(f"{block.where}: a console block starts with a '$ ' command, got {text!r}")
    out: list[Command] = []
    for line, cmd, shown in raw:
        while shown and not shown[-1]:
            shown.pop()
        if cmd == "echo $?":
            assert out and len(shown) == 1 and shown[0].strip().isdigit(), (
                f"line {line}: '$ echo $?' follows a command and shows one number")
            prev = out.pop()
            out.append(Command(prev.line, prev.cmd, prev.shown, int(shown[0])))
        else:
            out.append(Command(line, cmd, tuple(shown), 0))
    return out


#: A number with a decimal point (not a part of a version such as 0.1.0, a word or a path).
DECIMAL = re.compile(r"(?<![\w.])-?\d+\.\d+(?:[eE][+-]?\d+)?(?![\w.])")


def same_line(shown: str, actual: str) -> bool:
    """Equal, or equal but for numbers with a decimal point that agree as a snapshot's floats do."""
    if shown == actual:
        return True
    if DECIMAL.split(shown) != DECIMAL.split(actual):
        return False
    a, b = DECIMAL.findall(shown), DECIMAL.findall(actual)
    return len(a) == len(b) and all(close(float(x), float(y)) for x, y in zip(a, b))


def matches(shown: tuple[str, ...], actual: list[str]) -> bool:
    """Whether ``actual`` lines are ``shown`` lines (:func:`same_line`), a ``...`` line standing for any run of lines."""
    def at(i: int, j: int) -> bool:
        if i == len(shown):
            return j == len(actual)
        if shown[i] == "...":
            return any(at(i + 1, k) for k in range(j, len(actual) + 1))
        return j < len(actual) and same_line(shown[i], actual[j]) and at(i + 1, j + 1)

    return at(0, 0)


def scratch(tmp: Path) -> Path:
    """A scratch folder holding the copied inputs and a ``graspcli`` that runs this tree."""
    for name in COPIED:
        shutil.copytree(ROOT / name, tmp / name)
    bin_dir = tmp / ".bin"
    bin_dir.mkdir()
    shim = bin_dir / "graspcli"
    shim.write_text(f'#!/bin/sh\nexec "{sys.executable}" -m graspcli "$@"\n')
    shim.chmod(0o755)
    return tmp


def environment(tmp: Path) -> dict[str, str]:
    env = dict(os.environ)
    env["PATH"] = f"{tmp / '.bin'}{os.pathsep}{env.get('PATH', '')}"
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), *filter(None, [env.get("PYTHONPATH")])])
    env["COLUMNS"] = "100"
    return env


#: The one line a run prints while numba compiles (graspcli.batch.kernels.notice_text).
COMPILE_NOTICE = re.compile(r"compiling solver kernels, once, ≈ \d+ s \(graspcli warmup does it ahead\)")


def run_console(block: Block, cwd: Path, env: dict[str, str]) -> None:
    for c in commands(block):
        proc = subprocess.run(["bash", "-c", c.cmd], cwd=cwd, env=env, stdout=subprocess.PIPE,
                              stderr=subprocess.STDOUT, text=True, timeout=COMMAND_TIMEOUT_S)
        actual = proc.stdout.rstrip("\n").split("\n") if proc.stdout.strip() else []
        # the pages show runs after the optional `graspcli warmup`; without it the first run that
        # compiles a kernel adds exactly this one line, which is all that is set aside
        actual = [a for a in actual if not COMPILE_NOTICE.fullmatch(a.rstrip())]
        where = f"{block.page.relative_to(ROOT)}:{c.line}: $ {c.cmd}"
        assert proc.returncode == c.status, (
            f"{where}: exit status {proc.returncode}, the page shows {c.status}\n{proc.stdout}")
        if c.shown:
            assert matches(c.shown, [a.rstrip() for a in actual]), (
                f"{where}: output differs from the page\n--- shown\n" + "\n".join(c.shown)
                + "\n--- actual\n" + "\n".join(actual))


def run_page(page: Path, tmp: Path, slow: bool) -> int:
    """Run the page's examples (the slow console blocks when ``slow``); returns how many ran."""
    cwd = scratch(tmp)
    env = environment(cwd)
    specs: list[str] = []
    ran = 0
    for b in blocks(page):
        if b.lang == "yaml" and b.title is None:
            yaml.safe_load(b.text)  # a fragment: YAML at least
            ran += not slow
        elif b.lang == "yaml":
            target = cwd / b.title
            assert b.title.endswith((".yaml", ".yml")), f"{b.where}: a titled YAML block names a .yaml file"
            if target.exists():  # a shipped file, shown as it is
                assert target.read_text(encoding="utf-8").rstrip("\n") == b.text, (
                    f"{b.where}: the block differs from the shipped {b.title}")
            else:
                target.parent.mkdir(parents=True, exist_ok=True)
                target.write_text(b.text + "\n", encoding="utf-8")
            if b.title.startswith("specs/"):
                specs.append(b.title)
        elif b.lang == "console" and b.slow == slow:
            run_console(b, cwd, env)
            ran += 1
    if specs and not slow:
        proc = subprocess.run([sys.executable, "-m", "graspcli", "validate", *specs], cwd=cwd, env=env, stdout=subprocess.PIPE,
                              stderr=subprocess.STDOUT, text=True, timeout=COMMAND_TIMEOUT_S)
        assert proc.returncode == 0, f"{page.relative_to(ROOT)}: the spec examples do not validate\n{proc.stdout}"
        ran += len(specs)
    return ran


def _page_id(page: Path) -> str:
    return str(page.relative_to(ROOT))


def _runs(b: Block, slow: bool) -> bool:
    return b.lang == "console" and b.slow == slow or (b.lang == "yaml" and not slow)


def _pages_with(slow: bool) -> list[Path]:
    """The pages with examples that run in the default suite (or with ``-m slow``)."""
    return [p for p in PAGES if any(_runs(b, slow) for b in blocks(p))]


@pytest.fixture(scope="module")
def warm_kernels(tmp_path_factory) -> None:
    """``graspcli warmup``, the pages' install step: a cold kernel cache would add its notice to the outputs."""
    cwd = tmp_path_factory.mktemp("warmup")
    proc = subprocess.run([sys.executable, "-m", "graspcli", "warmup", "-q"], cwd=cwd, env=environment(cwd),
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=COMMAND_TIMEOUT_S)
    assert proc.returncode == 0, f"graspcli warmup failed\n{proc.stdout}"


@pytest.mark.parametrize("page", _pages_with(False), ids=_page_id)
def test_page_examples_run_as_shown(page: Path, tmp_path: Path) -> None:
    assert run_page(page, tmp_path, slow=False) > 0


@pytest.mark.slow
@pytest.mark.usefixtures("warm_kernels")
@pytest.mark.parametrize("page", _pages_with(True), ids=_page_id)
def test_slow_page_examples_run_as_shown(page: Path, tmp_path: Path) -> None:
    assert run_page(page, tmp_path, slow=True) > 0


def test_docs_hold_runnable_examples() -> None:
    """The README and the site show commands and whole specs that the tests above run."""
    found = [b for p in PAGES for b in blocks(p)]
    assert any(b.lang == "console" and b.page.name == "README.md" for b in found)
    assert sum(b.lang == "console" for b in found) >= 5
    assert sum(b.lang == "yaml" and b.title is not None for b in found) >= 5


# --- the checker itself ---------------------------------------------------------------------------

def _block(text: str, lang: str = "console") -> Block:
    return Block(ROOT / "README.md", 1, lang, None, text, False)


def test_commands_take_echo_status_as_the_previous_status() -> None:
    cs = commands(_block("$ graspcli validate bad.yaml\nbad.yaml: x: y\n$ echo $?\n2\n$ ls"))
    assert [(c.cmd, c.shown, c.status) for c in cs] == [
        ("graspcli validate bad.yaml", ("bad.yaml: x: y",), 2), ("ls", (), 0)]


def test_matches_takes_ellipsis_for_any_lines() -> None:
    assert matches(("a", "...", "z"), ["a", "b", "c", "z"])
    assert matches(("a", "...", "z"), ["a", "z"])
    assert not matches(("a", "z"), ["a", "b", "z"])
    assert not matches(("a", "...", "z"), ["a", "b"])


def test_a_wrong_status_or_output_fails(tmp_path: Path) -> None:
    env = environment(scratch(tmp_path))
    with pytest.raises(AssertionError, match="exit status 3, the page shows 0"):
        run_console(_block("$ exit 3"), tmp_path, env)
    with pytest.raises(AssertionError, match="output differs"):
        run_console(_block("$ echo one\ntwo"), tmp_path, env)
    run_console(_block("$ echo one; exit 3\none\n$ echo $?\n3"), tmp_path, env)


def test_blocks_read_titles_and_the_slow_mark(tmp_path: Path) -> None:
    page = tmp_path / "p.md"
    page.write_text('text\n\n```yaml title="specs/a.yaml"\nname: a\n```\n\n<!-- docs-test: slow -->\n'
                    "```console\n$ graspcli analyze specs/*.yaml -o out\n```\n")
    a, b = blocks(page)
    assert (a.lang, a.title, a.text, a.slow, a.line) == ("yaml", "specs/a.yaml", "name: a", False, 3)
    assert (b.lang, b.title, b.slow) == ("console", None, True)


def test_a_shown_line_allows_another_machines_last_digits_and_nothing_else():
    # the bracket of docs/concepts/quality.md under OpenBLAS's Sandybridge kernel against the one shown
    assert same_line("0.267949192425 {'lower': 0.267949191735}", "0.267949192425 {'lower': 0.267949192364}")
    assert not same_line("x 1.5 s", "x 1.6 s")
    assert not same_line("3 specs", "4 specs")  # counts are exact
    assert not same_line("graspcli 0.1.0", "graspcli 0.1.1")  # a version is no number
    assert not same_line("specs/a1.5.yaml", "specs/a1.6.yaml")
    assert not same_line("value 0.5 [N]", "value 0.5 [m]")
