"""The kernels' disk cache goes stale with any kernel source (graspcli.kernel_cache)."""
from __future__ import annotations

import ast
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import graspcli
from graspcli import kernel_cache
from graspcli.kernel_cache import KERNEL_SOURCES, family_stamp

PACKAGE = Path(graspcli.__file__).resolve().parent


def _imports(path: Path) -> set[str]:
    """The graspcli modules a file imports from (``from graspcli.a import b`` gives a, and a.b if it is a module)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("graspcli."):
            found.add(node.module)
            found.update(f"{node.module}.{alias.name}" for alias in node.names)
        elif isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names if alias.name.startswith("graspcli."))
    return found


def _file_of(module: str) -> str | None:
    rel = Path(*module.split(".")[1:])
    for candidate in (rel.with_suffix(".py"), rel / "__init__.py"):
        if (PACKAGE / candidate).is_file():
            return candidate.as_posix()
    return None


def _kernel_modules() -> set[str]:
    """Files that compile numba kernels: they import njit (from anywhere) and cache it."""
    out = set()
    for path in PACKAGE.rglob("*.py"):
        text = path.read_text(encoding="utf-8")
        if "njit" in text and "cache=True" in text and path.name != "kernel_cache.py":
            out.add(path.relative_to(PACKAGE).as_posix())
    return out


def test_every_kernel_module_takes_njit_from_kernel_cache():
    for rel in sorted(_kernel_modules()):
        tree = ast.parse((PACKAGE / rel).read_text(encoding="utf-8"))
        sources = {node.module for node in ast.walk(tree)
                   if isinstance(node, ast.ImportFrom) and any(a.name == "njit" for a in node.names)}
        assert sources == {"graspcli.kernel_cache"}, rel


def test_kernel_sources_are_closed_under_the_kernels_imports():
    kernels = _kernel_modules()
    assert kernels, "no kernel module found: the walk is wrong"
    assert kernels <= set(KERNEL_SOURCES)
    for rel in sorted(kernels):
        for module in _imports(PACKAGE / rel):
            dep = _file_of(module)
            if dep is not None:
                assert dep in KERNEL_SOURCES, f"{rel} imports {module} ({dep}), which is not in KERNEL_SOURCES"
    for rel in KERNEL_SOURCES:
        assert (PACKAGE / rel).is_file(), rel


def test_family_stamp_follows_every_byte_and_name(tmp_path, monkeypatch):
    monkeypatch.setattr(kernel_cache, "_PACKAGE", tmp_path)
    (tmp_path / "a.py").write_text("X = 1.0\n")
    (tmp_path / "b.py").write_text("Y = 2\n")
    first = family_stamp(("a.py", "b.py"))
    assert family_stamp(("a.py", "b.py")) == first
    (tmp_path / "a.py").write_text("X = 1.5\n")
    assert family_stamp(("a.py", "b.py")) != first
    # moving bytes from one file to the next is a change too
    (tmp_path / "a.py").write_text("X = 1.0\nY = 2\n")
    (tmp_path / "b.py").write_text("")
    assert family_stamp(("a.py", "b.py")) != first
    # a missing file still stamps, differently from an empty one
    (tmp_path / "b.py").unlink()
    missing = family_stamp(("a.py", "b.py"))
    (tmp_path / "b.py").write_text("")
    assert family_stamp(("a.py", "b.py")) != missing


KERNEL = """\
from graspcli.kernel_cache import njit
from graspcli.tol import LIMIT


@njit(cache=True)
def limit():
    return LIMIT
"""


def _run_kernel(tree: Path) -> tuple[float, int, int]:
    """The kernel's value in a fresh process started in ``tree``, and its cache misses and hits."""
    code = ("from graspcli.k import limit; v = limit(); s = limit.stats; "
            "print(v, sum(s.cache_misses.values()), sum(s.cache_hits.values()))")
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_")}
    env["PYTHONPATH"] = str(tree)
    done = subprocess.run([sys.executable, "-c", code], cwd=tree, env=env, capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    value, misses, hits = done.stdout.split()
    return float(value), int(misses), int(hits)


@pytest.mark.parametrize("edit", ["tol.py", "another kernel source"])
def test_a_cached_kernel_recompiles_when_a_module_it_reads_changes(tmp_path, edit):
    """numba alone stamps k.py only: after tol.py changes it would load LIMIT = 1.0 from the cache."""
    tree = tmp_path / "tree"
    package = tree / "graspcli"
    package.mkdir(parents=True)
    (package / "__init__.py").write_text("")
    shutil.copy(PACKAGE / "kernel_cache.py", package / "kernel_cache.py")
    (package / "tol.py").write_text("LIMIT = 1.0\n")
    (package / "k.py").write_text(KERNEL)

    assert _run_kernel(tree) == (1.0, 1, 0)
    assert _run_kernel(tree) == (1.0, 0, 1)  # cached, and found again

    if edit == "tol.py":
        (package / "tol.py").write_text("LIMIT = 2.0\n")
        assert _run_kernel(tree) == (2.0, 1, 0)
    else:
        # a kernel source whose text the kernel does not read: recompiled all the same (the stamp is the family's)
        (package / "quality").mkdir()
        (package / "quality" / "hull_kernel.py").write_text("# changed\n")
        assert _run_kernel(tree) == (1.0, 1, 0)
    assert _run_kernel(tree)[1:] == (0, 1)
