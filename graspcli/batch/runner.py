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
from graspcli.batch.units import Shard, WorkUnit, batch_digest, plan
from graspcli.errors import GraspcliError, Problem, SpecError

EXIT_OK, EXIT_FAILED, EXIT_INVALID = 0, 1, 2
COMMANDS = ("analyze", "optimize", "validate", "kinematics")

#: A system may return side tables under this key: {suffix: {"columns": [...],
#: "rows": [{...}, ...]}}; each is written as NAME.<suffix>.csv beside the report.
TABLES_KEY = "_tables"


@dataclass(frozen=True)
class RunOptions:
    """Options of one batch run.

    Attributes
    ----------
    command : str
        ``analyze``, ``optimize``, ``kinematics`` or ``validate`` (writes nothing).
    out_dir : Path
    jobs : int
        Worker processes (1: in this process).
    seed : int or None
        Overrides every spec's sampling seed.
    formats : tuple of str
        ``json`` and/or ``csv`` per-spec outputs.
    debug : bool
        Tracebacks in error lines.
    shard : Shard or None
        Run only this shard's units (``--shard I/N``).
    resume : bool
        Reuse results whose inputs are unchanged (see :mod:`graspcli.batch.resume`).
    engine, scheduler : str
        ``local`` or ``dask`` (at ``scheduler``, or a LocalCluster of ``jobs`` workers).
    window : int
        Sliding submission window; bounds memory and the summary's reorder buffer.
    """

    command: str = "analyze"
    out_dir: Path = Path("graspcli-out")
    jobs: int = 1
    seed: int | None = None
    formats: tuple[str, ...] = ("json",)
    debug: bool = False
    shard: Shard | None = None
    resume: bool = False
    engine: str = "local"  # local (serial / process pool) or dask
    scheduler: str | None = None  # Dask scheduler address; None: a LocalCluster
    window: int = 256  # how far ahead of the oldest unfinished unit work may run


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
    reused: bool = False  # taken from a previous run (--resume)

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

    from graspcli.batch.resume import inputs_key

    return {
        "inputs": inputs_key(options.command, options.seed, options.formats, spec.source.sha256, spec.source.files),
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
    if options.resume and options.command != "validate":
        reused = _reuse(path, options)
        if reused is not None:
            return reused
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


def _reuse(path: str, options: RunOptions) -> SpecOutcome | None:
    from graspcli.batch.resume import reusable
    from graspcli.batch.units import spec_name
    from graspcli.report import summary_rows

    name = spec_name(path)
    if name is None:
        return None
    out = Path(options.out_dir)
    report = reusable(path, name, out, options.command, options.seed, options.formats)
    if report is None:
        return None
    files = [str(out / f"{name}.report.json")] if "json" in options.formats else []
    return SpecOutcome(path, name, "ok", (), tuple(summary_rows(report)), tuple(files), reused=True)


class _SummaryStream:
    """summary.csv written row by row in batch order as results arrive.

    Rows go to ``<file>.partial`` (flushed per unit, so it can be watched) and
    the file is renamed into place when the batch ends.
    """

    def __init__(self, path: Path) -> None:
        from graspcli.report.csvfmt import columns, write_csv

        self.path = path
        self.partial = path.with_name(path.name + ".partial")
        self.cols = columns()
        self._write_csv = write_csv
        path.parent.mkdir(parents=True, exist_ok=True)
        self.fh = open(self.partial, "w", encoding="utf-8", newline="")
        self.fh.write(write_csv([], self.cols))
        self.fh.flush()

    def write(self, rows: tuple[dict, ...]) -> None:
        if rows:
            text = self._write_csv(rows, self.cols)
            self.fh.write(text.split("\n", 1)[1])
            self.fh.flush()

    def close(self) -> None:
        self.fh.flush()
        os.fsync(self.fh.fileno())
        self.fh.close()
        os.replace(self.partial, self.path)


def _executor(units: list[WorkUnit], options: RunOptions, client=None):
    from graspcli.batch import executors

    if options.engine == "dask":
        return executors.run_dask(process_spec, units, options, scheduler=options.scheduler, jobs=options.jobs,
                                  window=options.window, client=client)
    if options.jobs <= 1 or len(units) <= 1:
        return executors.run_serial(process_spec, units, options)
    return executors.run_pool(process_spec, units, options, options.jobs, options.window)


def run_batch(
    paths: Sequence[str],
    options: RunOptions,
    on_outcome: Callable[[SpecOutcome], None] | None = None,
    *,
    client=None,
) -> BatchResult:
    """Run every spec of the batch (or of ``options.shard``); one bad spec never stops the others.

    Outcomes reach ``on_outcome`` as units finish; ``summary.csv`` (with a
    shard, ``summary.shard-I-of-N.csv`` plus ``manifest.shard-I-of-N.json``) is
    streamed in batch order. Specs that would write the same report name as an
    earlier spec of the batch are invalid (exit 2) rather than overwriting it.
    ``client`` is an existing ``distributed.Client`` for ``engine="dask"``.
    """
    paths = [str(p) for p in paths]
    units, rejected = plan(paths, check_names=options.command != "validate")
    shard = options.shard
    mine = [u for u in units if shard is None or shard.owns(u.index)]
    pos_of = {u.index: k for k, u in enumerate(mine)}
    outcomes: list[SpecOutcome | None] = [None] * len(mine)
    writes = options.command != "validate"
    out = Path(options.out_dir)
    stream = None
    if writes:
        out.mkdir(parents=True, exist_ok=True)
        stream = _SummaryStream(out / (f"summary.{shard.tag}.csv" if shard else "summary.csv"))
    emitted = 0

    def finish(u: WorkUnit, o: SpecOutcome) -> None:
        nonlocal emitted
        outcomes[pos_of[u.index]] = o
        if on_outcome is not None:
            on_outcome(o)
        while emitted < len(outcomes) and outcomes[emitted] is not None:  # reorder buffer
            if stream is not None:
                stream.write(outcomes[emitted].rows)
            emitted += 1

    try:
        todo = []
        for u in mine:
            if u.index in rejected:
                finish(u, SpecOutcome(u.path, u.name, "invalid", (rejected[u.index],)))
            else:
                todo.append(u)
        for u, o in _executor(todo, options, client):
            finish(u, o)
    finally:
        if stream is not None:
            if emitted == len(outcomes):
                stream.close()
            else:  # interrupted: keep the partial file, never a truncated summary.csv
                stream.fh.close()
    final = tuple(o for o in outcomes if o is not None)
    if shard is not None and writes:
        from graspcli.batch.shards import manifest, manifest_name
        from graspcli.report import dumps_json, write_atomic

        entries = []
        for u, o in zip(mine, final):
            report = next((Path(f).name for f in o.files if f.endswith(".report.json")), None)
            entries.append({"index": u.index, "path": u.path, "name": o.name, "state": o.state, "report": report})
        write_atomic(out / manifest_name(shard), dumps_json(manifest(shard, options.command, len(paths), batch_digest(paths), entries)))
    return BatchResult(final, str(stream.path) if stream is not None else None)


def stderr_line(text: str) -> None:
    print(text, file=sys.stderr, flush=True)
