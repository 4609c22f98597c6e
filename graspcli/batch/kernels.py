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
- :func:`warm` compiles every kernel ahead (``graspcli warmup``) by running a
  small workload of specs through :func:`graspcli.pipeline.process_spec` in a
  scratch folder — each stacked force method on each objective it solves, on
  point and soft contacts, and a sampled spec — and returns what was compiled
  and what was already cached.

N is the compile time last measured by :func:`warm` on this machine (kept
beside the kernels' cache), or :data:`COLD_COMPILE_SECONDS` before any.
"""
from __future__ import annotations

import importlib.util
import json
import os
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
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


# -- compiling ahead ------------------------------------------------------------------------------

@dataclass(frozen=True)
class Kernel:
    """One compiled function after the warm-up: its module, name, and signatures compiled or loaded."""

    module: str
    name: str
    compiled: int  # signatures compiled now (cache misses)
    cached: int  # signatures loaded from the disk cache

    @property
    def qualname(self) -> str:
        return f"{self.module}.{self.name}"


@dataclass(frozen=True)
class WarmResult:
    """What :func:`warm` did: every kernel it reached, the seconds it took, and specs that did not run."""

    kernels: tuple[Kernel, ...]
    seconds: float
    problems: tuple[str, ...] = ()

    @property
    def compiled(self) -> tuple[Kernel, ...]:
        return tuple(k for k in self.kernels if k.compiled)


def _spec_texts() -> dict[str, str]:
    """The workload: one small spec per (stacked force method, objective, contact model), and a sampled spec."""
    from graspcli.forces.methods import METHODS

    contacts = {
        "point": "defaults: {model: point, mu: 0.5}\n",
        "soft": "defaults: {model: soft, mu: 0.5, mu_torsion: 0.005}\n",
    }
    body = ("object: {shape: {box: [0.06, 0.06, 0.06]}, mass: 0.3}\n"
            "contacts:\n"
            "  - {position: [0.03, 0.0, 0.01], normal: [-1, 0, 0]}\n"
            "  - {position: [-0.03, 0.0, 0.01], normal: [1, 0, 0]}\n"
            "  - {position: [0.0, 0.03, -0.01], normal: [0, -1, 0]}\n"
            "  - {position: [0.0, -0.03, -0.01], normal: [0, 1, 0]}\n"
            "task: {gravity: [0, 0, -9.81]}\n")
    # the metrics' own kernels once per contact model (they do not depend on the force method), then one
    # cheap metric: the default list on every spec would only repeat the same solves
    every_metric = "analysis: {quality: [epsilon_l1, volume_l1, min_singular, isotropy, analytic_center_lb]}\n"
    one_metric = "analysis: {quality: [min_singular]}\n"
    texts = {}
    for m in METHODS.values():
        if not m.stacked:
            continue
        for objective in m.objectives:
            for model, defaults in contacts.items():
                name = f"warm-{m.name}-{objective}-{model}"
                analysis = one_metric if texts and any(n.endswith(f"-{model}") for n in texts) else every_metric
                texts[name] = (f"name: {name}\n{defaults}{body}{analysis}"
                               f"forces: {{objective: {objective}, method: {m.name}}}\n")
    texts["warm-sampled"] = ("name: warm-sampled\n"
                             "object: {shape: {box: [0.06, 0.04, 0.04]}, mass: 0.2}\n"
                             "defaults: {model: soft, mu: 0.5, mu_torsion: 0.005}\n"
                             "sampling: {method: antipodal, fingers: 2, candidates: 40, keep: 4, seed: 0}\n"
                             "forces: {objective: min_normal_sum}\n")
    return texts


def _kernels() -> tuple[Kernel, ...]:
    """Every numba function of the loaded graspcli modules, with its cache hits and misses."""
    if "numba" not in sys.modules:
        return ()
    from numba.core.registry import CPUDispatcher

    found: dict[str, Kernel] = {}
    for modname, module in list(sys.modules.items()):
        if not (modname == "graspcli" or modname.startswith("graspcli.")) or module is None:
            continue
        for attr, obj in list(vars(module).items()):
            if isinstance(obj, CPUDispatcher) and getattr(obj, "__module__", None) == modname:
                stats = obj.stats
                key = f"{modname}.{attr}"
                found[key] = Kernel(modname, attr, sum(stats.cache_misses.values()), sum(stats.cache_hits.values()))
    return tuple(found[k] for k in sorted(found))


def warm(on_spec: Callable[[str], None] | None = None) -> WarmResult:
    """Compile (or load from the disk cache) every kernel the pipeline runs; idempotent.

    Runs the workload of :func:`_spec_texts` through
    :func:`graspcli.pipeline.process_spec` in a scratch folder (results
    discarded) and records the time on this machine for the notice's
    estimate when anything was compiled. ``on_spec(name)`` is called before
    each spec.
    """
    from graspcli.pipeline import SpecOptions, process_spec

    t0 = time.perf_counter()
    problems = []
    with tempfile.TemporaryDirectory(prefix="graspcli-warmup-") as d:
        root = Path(d)
        options = SpecOptions(command="analyze", out_dir=root / "out")
        for name, text in _spec_texts().items():
            if on_spec is not None:
                on_spec(name)
            path = root / f"{name}.yaml"
            path.write_text(text)
            outcome = process_spec(str(path), options)
            if outcome.state != "ok":
                problems.extend(outcome.lines or (f"{name}: {outcome.state}",))
    seconds = time.perf_counter() - t0
    result = WarmResult(_kernels(), seconds, tuple(problems))
    if result.compiled:
        try:
            target = _record_path()
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_text(json.dumps({"compile_seconds": round(seconds, 1)}) + "\n")
        except OSError:  # a read-only install: the notice keeps the default estimate
            pass
    return result


__all__ = ["COLD_COMPILE_SECONDS", "NOTICE_ENV", "Kernel", "WarmResult", "announce", "estimate_seconds",
           "notice_text", "run_notice", "warm"]
