"""The compiled kernels' first use: one line when numba compiles, and compiling them ahead.

graspcli's solver kernels are numba functions cached on disk (``cache=True``):
the first run in a fresh install (or after numba, Python or a kernel's source
changes) compiles them, which takes tens of seconds, and every later run loads
the machine code in milliseconds. Two things here keep that first run from
looking like a hang:

- :func:`announce` makes the process say ``compiling solver kernels, once,
  ≈ N s`` the moment numba starts compiling one (numba's ``numba:compile``
  event fires on a cache miss only, so a warm cache says nothing), once per
  run: the processes of one run (a pool's workers) share a marker file, and
  the first to create it speaks. numba is not imported for this: the listener
  is registered when something else imports numba, so a run whose specs need
  no kernel pays nothing.
- :func:`graspcli.batch.warmup.warm` compiles every kernel ahead
  (``graspcli warmup``).

N is the compile time last measured by the warm-up on this machine (kept
beside the kernels' cache, :func:`record_seconds`), or
:data:`COLD_COMPILE_SECONDS` before any.
"""
from __future__ import annotations

import importlib.util
import json
import os
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

#: The seconds a cold compile of every kernel took with ``graspcli warmup`` in a fresh tree on one core
#: of a 2-core machine (the issue measured 40-75 s for a first run); the estimate until this machine's own
#: time is recorded.
COLD_COMPILE_SECONDS = 45.0

#: Environment variable naming the marker file the processes of one run share: the first to create it says
#: that kernels compile; none says it when the variable is unset (``--quiet``).
NOTICE_ENV = "GRASPCLI_COMPILE_NOTICE"

_RECORD = "graspcli-kernels.json"  # the last measured compile time, beside the kernels' cache

_announced = False  # this process has said it (or another process of the run has)
_emit: Callable[[str], None] | None = None


def _record_path() -> Path:
    """Where the measured compile time is kept: the kernels' in-tree cache folder, else numba's cache folder."""
    override = os.environ.get("NUMBA_CACHE_DIR")
    if override:
        return Path(override) / _RECORD
    return Path(__file__).resolve().parent.parent / "__pycache__" / _RECORD


def estimate_seconds() -> float:
    """The expected compile time [s]: this machine's last measured one, else :data:`COLD_COMPILE_SECONDS`."""
    try:
        seconds = float(json.loads(_record_path().read_text())["compile_seconds"])
    except (OSError, ValueError, KeyError, TypeError):
        return COLD_COMPILE_SECONDS
    return seconds if seconds > 0 else COLD_COMPILE_SECONDS


def record_seconds(seconds: float) -> None:
    """Keep ``seconds`` as this machine's compile time for the notice's estimate (a read-only install: not kept)."""
    try:
        target = _record_path()
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(json.dumps({"compile_seconds": round(seconds, 1)}) + "\n")
    except OSError:
        pass


def notice_text() -> str:
    """The line a run prints when its first kernel compiles."""
    return f"compiling solver kernels, once, ≈ {estimate_seconds():.0f} s (graspcli warmup does it ahead)"


def _first_in_run() -> bool:
    """True for the first process of this run to compile (by the marker file in :data:`NOTICE_ENV`)."""
    marker = os.environ.get(NOTICE_ENV)
    if not marker:
        return False
    try:
        os.close(os.open(marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o600))
    except FileExistsError:
        return False
    except OSError:  # the run's scratch folder is gone: say it rather than stall silently
        return True
    return True


def _on_compile() -> None:
    global _announced
    if _announced:
        return
    _announced = True
    if _first_in_run():
        (_emit or _stderr)(notice_text())


def _stderr(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


def _register() -> None:
    """Listen to numba's compile events (numba is imported by now)."""
    from numba.core import event

    class _Notice(event.Listener):
        def on_start(self, ev: event.Event) -> None:
            _on_compile()

        def on_end(self, ev: event.Event) -> None:
            pass

    event.register("numba:compile", _Notice())


class _AfterNumba:
    """A one-shot import hook: lets numba import as usual, then registers the listener."""

    def find_spec(self, fullname: str, path=None, target=None):
        if fullname != "numba":
            return None
        sys.meta_path.remove(self)
        spec = importlib.util.find_spec(fullname)
        if spec is None or spec.loader is None or not hasattr(spec.loader, "exec_module"):
            return spec
        exec_module = spec.loader.exec_module

        def exec_then_listen(module) -> None:
            exec_module(module)
            _register()

        spec.loader.exec_module = exec_then_listen  # this spec's own loader instance only
        return spec

    def invalidate_caches(self) -> None:
        pass


_hooked = False


def announce(emit: Callable[[str], None] | None = None) -> None:
    """Say once (through ``emit``, default stderr) when this process starts compiling a kernel.

    Needs :data:`NOTICE_ENV` set (by :func:`run_notice`); does not import numba.
    """
    global _emit, _hooked
    _emit = emit
    if _hooked:
        return
    _hooked = True
    if "numba" in sys.modules:
        _register()
    else:
        sys.meta_path.insert(0, _AfterNumba())


class run_notice:
    """The notice for one run (a context): the marker its processes share, removed at the end.

    ``enabled`` False (``--quiet``) says nothing; pool workers inherit the
    environment and call :func:`announce` from their initializer.
    """

    def __init__(self, enabled: bool, emit: Callable[[str], None] | None = None) -> None:
        self.enabled, self.emit = enabled, emit
        self._dir: tempfile.TemporaryDirectory | None = None
        self._previous: str | None = None

    def __enter__(self) -> run_notice:
        self._previous = os.environ.get(NOTICE_ENV)
        if self.enabled:
            self._dir = tempfile.TemporaryDirectory(prefix="graspcli-run-")
            os.environ[NOTICE_ENV] = os.path.join(self._dir.name, "compiling")
            announce(self.emit)
        else:
            os.environ.pop(NOTICE_ENV, None)
        return self

    def __exit__(self, *exc) -> None:
        global _emit, _announced
        if self._previous is None:
            os.environ.pop(NOTICE_ENV, None)
        else:
            os.environ[NOTICE_ENV] = self._previous
        _emit = None
        _announced = False  # a later run in this process (tests, the API) speaks for itself
        if self._dir is not None:
            self._dir.cleanup()


__all__ = ["COLD_COMPILE_SECONDS", "NOTICE_ENV", "announce", "estimate_seconds", "notice_text", "record_seconds",
           "run_notice"]
