"""Run a batch of specs: validate, compute, write, and say what happened.

A work unit is one spec. ``process_spec`` is a plain top-level function of
picklable arguments, so the same unit runs in-process, in a process pool or
on any executor; outcomes come back in input order, so every file written is
the same whatever ``jobs`` is.
"""
from __future__ import annotations

import os
import platform
import sys
import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from graspcli import __version__
from graspcli.errors import GraspcliError, Problem, SpecError

EXIT_OK, EXIT_FAILED, EXIT_INVALID = 0, 1, 2
COMMANDS = ("analyze", "optimize", "validate")

#: A system may return side tables under this key: {suffix: {"columns": [...],
#: "rows": [{...}, ...]}}; each is written as NAME.<suffix>.csv beside the report.
TABLES_KEY = "_tables"


@dataclass(frozen=True)
class RunOptions:
    """Options of one batch run.

    Attributes
    ----------
    command : str
        ``analyze``, ``optimize`` or ``validate`` (writes nothing).
    out_dir : Path
    jobs : int
        Worker processes (1: in this process).
    seed : int or None
        Overrides every spec's sampling seed.
    formats : tuple of str
        ``json`` and/or ``csv`` per-spec outputs.
    debug : bool
        Tracebacks in error lines.
    """

    command: str = "analyze"
    out_dir: Path = Path("graspcli-out")
    jobs: int = 1
    seed: int | None = None
    formats: tuple[str, ...] = ("json",)
    debug: bool = False


@dataclass(frozen=True)
class SpecOutcome:
    """What became of one spec: ``ok``, ``invalid`` (exit 2) or ``failed`` (exit 1)."""

    path: str
    name: str | None
    state: str
    lines: tuple[str, ...] = ()  # for stderr: problems, warnings
    rows: tuple[dict, ...] = ()  # summary.csv rows
    files: tuple[str, ...] = ()
    seconds: float = 0.0

    @property
    def exit_code(self) -> int:
        return {"ok": EXIT_OK, "failed": EXIT_FAILED, "invalid": EXIT_INVALID}[self.state]


@dataclass(frozen=True)
class BatchResult:
    outcomes: tuple[SpecOutcome, ...]
    summary: str | None = None  # path of summary.csv, when written

    @property
    def exit_code(self) -> int:
        return max((o.exit_code for o in self.outcomes), default=EXIT_OK)

    def counts(self) -> dict[str, int]:
        out = {"ok": 0, "invalid": 0, "failed": 0}
        for o in self.outcomes:
            out[o.state] += 1
        return out


def _failed_report(path: str, name: str | None, system: str, message: str) -> dict:
    from graspcli import REPORT_FORMAT

    return {"format": REPORT_FORMAT, "name": name, "spec": path, "system": system, "status": "failed", "error": message}


def _run_record(spec, options: RunOptions, seconds: float) -> dict:
    import numpy

    return {
        "graspcli": __version__,
        "command": options.command,
        "seed": options.seed,
        "spec": spec.source.path,
        "spec_sha256": spec.source.sha256,
        "files": [{"path": p, "sha256": h} for p, h in spec.source.files],
        "seconds": seconds,
        "python": platform.python_version(),
        "numpy": numpy.__version__,
        "pid": os.getpid(),
    }


def process_spec(path: str, options: RunOptions) -> SpecOutcome:
    """Validate one spec and, unless validating, compute and write its outputs."""
    from graspcli.spec import load_spec

    t0 = time.perf_counter()
    try:
        spec = load_spec(path)
    except SpecError as exc:
        return SpecOutcome(path, None, "invalid", tuple(p.line() for p in exc.problems), seconds=time.perf_counter() - t0)
    lines = tuple(f"{path}: warning: {w}" for w in getattr(spec, "warnings", ()))
    if options.command == "validate":
        return SpecOutcome(path, spec.name, "ok", lines, seconds=time.perf_counter() - t0)

    from graspcli import systems
    from graspcli.report import dumps_json, summary_rows, write_atomic, write_csv

    state = "ok"
    try:
        report = systems.run(spec, command=options.command, seed=options.seed)
    except SpecError as exc:  # an input problem only found while running
        return SpecOutcome(path, spec.name, "invalid", lines + tuple(p.line() for p in exc.with_path(path).problems),
                           seconds=time.perf_counter() - t0)
    except Exception as exc:  # a bug or an unexpected library failure: this spec fails, the batch goes on
        msg = f"{type(exc).__name__}: {exc}" if not isinstance(exc, GraspcliError) else str(exc)
        detail = ("\n" + traceback.format_exc().rstrip()) if options.debug else ""
        lines = lines + (Problem(path, "", f"failed while running: {msg}{detail}").line(),)
        report = _failed_report(path, spec.name, spec.system, msg)
        state = "failed"
    out = Path(options.out_dir)
    files = []
    tables = report.pop(TABLES_KEY, None) or {}
    profile = report.pop(systems.PROFILE_KEY, None)  # a hand's hardware profile: NAME.profile.yaml
    rows = tuple(summary_rows(report))
    if "json" in options.formats or state == "failed":
        f = out / f"{spec.name}.report.json"
        write_atomic(f, dumps_json(report))
        files.append(str(f))
    if "csv" in options.formats:
        f = out / f"{spec.name}.report.csv"
        write_atomic(f, write_csv(rows))
        files.append(str(f))
    for suffix, table in tables.items():  # e.g. a cable workspace scan: NAME.workspace.csv
        f = out / f"{spec.name}.{suffix}.csv"
        write_atomic(f, write_csv(table["rows"], tuple(table["columns"])))
        files.append(str(f))
    if profile is not None:
        from graspcli.report.profile import write_profile

        f = out / f"{spec.name}.profile.yaml"
        write_profile(f, profile)
        files.append(str(f))
    seconds = time.perf_counter() - t0
    f = out / f"{spec.name}.run.json"
    write_atomic(f, dumps_json(_run_record(spec, options, seconds)))
    files.append(str(f))
    return SpecOutcome(path, spec.name, state, lines, rows, tuple(files), seconds)


def _stem_name(path: str) -> str | None:
    """The report name a spec will use, read cheaply (None if unreadable)."""
    try:
        from graspcli.spec.yamlio import load_yaml

        raw = load_yaml(path)
    except SpecError:
        return None
    name = raw.get("name")
    return name if isinstance(name, str) and name else Path(path).stem


def run_batch(
    paths: Sequence[str],
    options: RunOptions,
    on_outcome: Callable[[SpecOutcome], None] | None = None,
) -> BatchResult:
    """Run every spec; a bad or failing spec never stops the others.

    Specs that would write the same report name as an earlier spec of the run
    are rejected as invalid (exit 2) rather than silently overwriting it.
    """
    paths = [str(p) for p in paths]
    seen: dict[str, str] = {}
    todo: list[int] = []
    outcomes: list[SpecOutcome | None] = [None] * len(paths)
    for i, p in enumerate(paths):
        name = _stem_name(p) if options.command != "validate" else None
        if name is not None and name in seen:
            outcomes[i] = SpecOutcome(p, name, "invalid", (Problem(p, "name", f"report name {name!r} is already used by {seen[name]} in this run").line(),))
        else:
            if name is not None:
                seen[name] = p
            todo.append(i)

    def done(i: int, o: SpecOutcome) -> None:
        outcomes[i] = o
        if on_outcome is not None:
            on_outcome(o)

    for i, o in enumerate(outcomes):
        if o is not None and on_outcome is not None:
            on_outcome(o)
    if options.jobs <= 1 or len(todo) <= 1:
        for i in todo:
            done(i, process_spec(paths[i], options))
    else:
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(max_workers=options.jobs) as pool:
            futures = [(i, pool.submit(process_spec, paths[i], options)) for i in todo]
            for i, fut in futures:  # input order: deterministic output whatever finishes first
                try:
                    done(i, fut.result())
                except Exception as exc:  # a worker died (e.g. killed): that spec failed
                    done(i, SpecOutcome(paths[i], None, "failed", (Problem(paths[i], "", f"worker failed: {exc}").line(),)))
    final = tuple(o for o in outcomes if o is not None)
    summary = None
    if options.command != "validate":
        from graspcli.report import write_atomic, write_csv

        rows = [r for o in final for r in o.rows]
        summary = str(Path(options.out_dir) / "summary.csv")
        write_atomic(summary, write_csv(rows))
    return BatchResult(final, summary)


def stderr_line(text: str) -> None:
    print(text, file=sys.stderr, flush=True)
