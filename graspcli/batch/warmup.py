"""Compiling the solver kernels ahead (``graspcli warmup``), so that no later run stalls on them.

:func:`warm` runs a small workload of specs through
:func:`graspcli.pipeline.process_spec` in a scratch folder — each stacked
force method on each objective it solves, on point and soft contacts, and a
sampled spec — so that numba compiles (or loads from its disk cache) every
kernel the pipeline runs, then lists every numba function of the loaded
graspcli modules with what was compiled and what was cached, and records the
time for the first-compile notice's estimate (:mod:`graspcli.batch.kernels`).
"""
from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from graspcli import kernel_cache
from graspcli.batch.aot import BuildResult, build, covered
from graspcli.batch.kernels import record_seconds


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
    aot: BuildResult | None = None  # the ahead-of-time module's build, when asked for
    shared: bool = False  # a second process compiled the LMI methods' kernels (``kernels`` counts this one's)

    @property
    def compiled(self) -> tuple[Kernel, ...]:
        return tuple(k for k in self.kernels if k.compiled)


def _spec_texts() -> dict[str, str]:
    """The workload: one small spec per (stacked force method, objective, contact model), and a sampled spec."""
    from graspcli.forces.methods import METHODS

    # (label, spec defaults): a workload table, one row per contact model the stacked kernels specialise on
    contacts = (
        ("point", "defaults: {model: point, mu: 0.5}\n"),
        ("soft", "defaults: {model: soft, mu: 0.5, mu_torsion: 0.005}\n"),
    )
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
            for model, defaults in contacts:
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
    """Every kernel of the loaded graspcli modules that numba made a dispatcher of, with its cache hits and misses."""
    found: dict[str, Kernel] = {}
    for k in kernel_cache.kernels():
        if k._dispatcher is None:
            continue
        stats = k._dispatcher.stats
        found[k.qualname] = Kernel(k.py_func.__module__, k.__name__, sum(stats.cache_misses.values()),
                                   sum(stats.cache_hits.values()))
    return tuple(found[k] for k in sorted(found))


#: The stacked force methods whose kernels are the LMI ones (graspcli.forces.lmi): a second process's share.
LMI_METHODS = ("newton", "interior_point", "dikin", "gradient_flow")


def lmi_spec(name: str) -> bool:
    """A workload spec (``warm-METHOD-OBJECTIVE-MODEL``) of an LMI method."""
    parts = name.split("-")
    return len(parts) > 1 and parts[1] in LMI_METHODS


def _second_process() -> subprocess.Popen:
    """A process that compiles the LMI methods' kernels (their forces alone: no closure or metrics, which this
    process compiles) into the shared disk cache."""
    code = ("from graspcli.batch.warmup import lmi_spec, warm; "
            "warm(only=lambda name: lmi_spec(name), command='optimize')")
    package_parent = str(Path(__file__).resolve().parents[2])
    path = os.pathsep.join(p for p in (package_parent, os.environ.get("PYTHONPATH", "")) if p)
    return subprocess.Popen([sys.executable, "-c", code], env={**os.environ, "PYTHONPATH": path},
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def warm(on_spec: Callable[[str], None] | None = None, *, only: Callable[[str], bool] | None = None,
         command: str = "analyze", aot: bool = False, processes: int = 1) -> WarmResult:
    """Compile (or load from the disk cache) every kernel the pipeline runs; idempotent.

    Runs the workload of :func:`_spec_texts` through
    :func:`graspcli.pipeline.process_spec` in a scratch folder (results
    discarded) and records the time on this machine for the notice's
    estimate when anything was compiled. ``on_spec(name)`` is called before
    each spec. ``only(name)`` keeps part of the workload, and ``command``
    (``optimize``: forces alone) runs it without closure and metrics.

    ``processes=2`` compiles on two cores: a second process compiles the LMI
    methods' kernels while this one compiles the rest, then this one runs the
    whole workload, loading the second's kernels from the cache (numba's cache
    files are replaced atomically, so two processes that compile the same
    kernel only repeat work). ``kernels`` then counts what this process compiled.

    The workload runs through numba (:class:`graspcli.kernel_cache.jit_only`),
    which notes each kernel's argument types; ``aot`` then builds the
    ahead-of-time module with those exports (:func:`graspcli.batch.aot.build`)
    unless this tree, Python, numpy and CPU have one that holds them all.
    """
    t0 = time.perf_counter()
    problems: list[str] = []
    shared = processes > 1 and only is None
    with kernel_cache.jit_only(), kernel_cache.recording() as recorded:
        if shared:
            second = _second_process()
            try:
                _run_workload(on_spec, lambda name: not lmi_spec(name), command, problems)
            finally:
                second.wait()
            problems.clear()  # the whole workload runs again below
        _run_workload(on_spec, only, command, problems)
    seconds = time.perf_counter() - t0
    kernels = _kernels()
    if any(k.compiled for k in kernels):
        record_seconds(seconds)
    built = None
    if aot:
        built = BuildResult(0, 0.0, skipped=True) if covered(recorded) else build(recorded)
    return WarmResult(kernels, seconds, tuple(problems), built, shared)


def _run_workload(on_spec, only, command: str, problems: list[str]) -> None:
    from graspcli.pipeline import SpecOptions, process_spec

    with tempfile.TemporaryDirectory(prefix="graspcli-warmup-") as d:
        root = Path(d)
        options = SpecOptions(command=command, out_dir=root / "out")
        for name, text in _spec_texts().items():
            if only is not None and not only(name):
                continue
            if on_spec is not None:
                on_spec(name)
            path = root / f"{name}.yaml"
            path.write_text(text)
            outcome = process_spec(str(path), options)
            if outcome.state != "ok":
                problems.extend(outcome.lines or (f"{name}: {outcome.state}",))


__all__ = ["LMI_METHODS", "Kernel", "WarmResult", "lmi_spec", "warm"]
