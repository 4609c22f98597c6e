"""The first-compile notice (once per run, silent when quiet or when the cache is warm) and the warm-up."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from graspcli.batch import kernels

ROOT = Path(__file__).resolve().parents[2]

# A child that asks for the notice before numba is imported, then compiles two fresh functions (no disk cache):
# the listener must be registered by the import hook and speak exactly once.
CHILD = """
import sys
from graspcli.batch import kernels
assert "numba" not in sys.modules
with kernels.run_notice(enabled={enabled}):
    import numba
    f = numba.njit(lambda x: x + 1)
    g = numba.njit(lambda x: x * 2)
    assert f(1) == 2 and g(2) == 4 and f(1.5) == 2.5
print("done")
"""


def _child(enabled: bool) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    env.pop(kernels.NOTICE_ENV, None)
    return subprocess.run([sys.executable, "-c", CHILD.format(enabled=enabled)], capture_output=True, text=True,
                          env=env, check=True)


def test_a_compile_is_announced_once_per_run():
    r = _child(True)
    lines = [line for line in r.stderr.splitlines() if "compiling solver kernels" in line]
    assert len(lines) == 1 and lines[0].startswith("compiling solver kernels, once, ≈ ")
    assert r.stdout.strip() == "done"


def test_quiet_runs_say_nothing():
    r = _child(False)
    assert "compiling" not in r.stderr and r.stdout.strip() == "done"


def test_the_processes_of_a_run_share_one_notice(tmp_path, monkeypatch):
    monkeypatch.setenv(kernels.NOTICE_ENV, str(tmp_path / "compiling"))
    assert kernels._first_in_run() is True
    assert kernels._first_in_run() is False  # a second worker of the same run
    monkeypatch.delenv(kernels.NOTICE_ENV)
    assert kernels._first_in_run() is False  # no run asked for it (--quiet)


def test_the_estimate_is_this_machines_last_measured_time(tmp_path, monkeypatch):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    assert kernels.estimate_seconds() == kernels.COLD_COMPILE_SECONDS
    (tmp_path / "graspcli-kernels.json").write_text('{"compile_seconds": 12.3}\n')
    assert kernels.estimate_seconds() == 12.3
    assert "≈ 12 s" in kernels.notice_text()
    (tmp_path / "graspcli-kernels.json").write_text("not json")
    assert kernels.estimate_seconds() == kernels.COLD_COMPILE_SECONDS


def test_run_notice_restores_the_environment(monkeypatch):
    monkeypatch.delenv(kernels.NOTICE_ENV, raising=False)
    with kernels.run_notice(enabled=True, emit=lambda line: None):
        marker = os.environ[kernels.NOTICE_ENV]
        assert Path(marker).parent.is_dir()
    assert kernels.NOTICE_ENV not in os.environ and not Path(marker).parent.exists()


def test_the_workload_covers_every_stacked_method_and_objective():
    from graspcli.batch.warmup import _spec_texts
    from graspcli.forces.methods import METHODS

    texts = _spec_texts()
    for m in METHODS.values():
        if m.stacked:
            for objective in m.objectives:
                assert f"warm-{m.name}-{objective}-point" in texts and f"warm-{m.name}-{objective}-soft" in texts
    assert any("sampling:" in t for t in texts.values())


@pytest.mark.slow
def test_warmup_is_idempotent(tmp_path):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    first = subprocess.run([sys.executable, "-m", "graspcli", "warmup"], capture_output=True, text=True, env=env)
    assert first.returncode == 0, first.stderr
    second = subprocess.run([sys.executable, "-m", "graspcli", "warmup"], capture_output=True, text=True, env=env)
    assert second.returncode == 0, second.stderr
    assert "nothing to do" in second.stderr and "compiled 0" not in second.stderr
