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
from dataclasses import dataclass
from pathlib import Path

from graspcli import __version__
from graspcli.batch.units import Shard, WorkUnit, batch_digest, plan
from graspcli.errors import GraspcliError, Problem, SpecError
from graspcli.report.atomic import FSYNC

EXIT_OK, EXIT_FAILED, EXIT_INVALID = 0, 1, 2
COMMANDS = ("analyze", "optimize", "validate", "kinematics")

#: Candidates per chunk of a sampled spec when the run has several workers:
#: large enough that a chunk's setup (loading the spec, sampling all
#: candidates) is small next to evaluating it, small enough to share 10k
#: candidates among many workers.
DEFAULT_CHUNK = 1000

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
    chunk_candidates : int or None
        Sampled specs with more candidates than this are evaluated in chunks
        of this many candidates on the workers, then ranked together (the
        report is the same as unsplit). None: 1000 when there is more than one
        worker, else no split; 0: never split.
    """

    def chunk_size(self) -> int:
        if self.chunk_candidates is not None:
            return max(0, int(self.chunk_candidates))
        return DEFAULT_CHUNK if (self.jobs > 1 or self.engine == "dask") else 0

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
    chunk_candidates: int | None = None  # candidates per chunk of a sampled spec; None: automatic, 0: never split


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


def process_spec(path: str, options: RunOptions, evaluations: list | None = None) -> SpecOutcome:
    """Validate one spec and, unless validating, compute and write its outputs.

    ``evaluations`` are the candidate chunks of a split sampled spec
    (:func:`process_chunk`); this call then only ranks and reports.
    """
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
        extra = {"evaluations": evaluations} if evaluations is not None else {}
        report = systems.run(spec, command=options.command, seed=options.seed, **extra)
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


@dataclass(frozen=True)
class ChunkOutcome:
    """One candidate chunk of a sampled spec: its evaluation, or why there is none."""

    state: str  # ok | invalid | failed
    lines: tuple[str, ...] = ()
    evaluation: object = None


def process_specs(paths: list[str], options: RunOptions) -> list[SpecOutcome]:
    """Several whole specs in one task (executors where each task costs a round trip)."""
    return [process_spec(p, options) for p in paths]


def process_chunk(path: str, options: RunOptions, lo: int, hi: int) -> ChunkOutcome:
    """Evaluate candidates lo ≤ i < hi of a sampled spec (a task of a split run)."""
    from graspcli.spec import load_spec
    from graspcli.systems.sampled import evaluate_chunk

    try:
        spec = load_spec(path)
    except SpecError as exc:
        return ChunkOutcome("invalid", tuple(p.line() for p in exc.problems))
    if getattr(spec, "sampling", None) is None:
        return ChunkOutcome("failed", (Problem(path, "", "not a sampled spec: cannot be split into candidate chunks").line(),))
    try:
        return ChunkOutcome("ok", (), evaluate_chunk(spec, lo, hi, seed=options.seed))
    except Exception as exc:  # reported by the unsplit rerun that follows
        return ChunkOutcome("failed", (f"{type(exc).__name__}: {exc}",))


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
        if FSYNC:
            os.fsync(self.fh.fileno())
        self.fh.close()
        os.replace(self.partial, self.path)


def warm_up() -> None:
    """Import the compute stack (numpy, scipy, clarabel, the core) in a fresh worker.

    Run as the process pool's initializer, so that workers load it while the
    parent is still reading the batch, not on their first unit.
    """
    from importlib import import_module

    for name in ("graspcli.spec", "graspcli.systems.grasp", "graspcli.closure", "graspcli.quality.wrench_space",
                 "graspcli.forces.solvers.clarabel_", "scipy.spatial"):
        import_module(name)


def _executor(options: RunOptions, client=None, units: int = 2):
    from graspcli.batch import executors

    if options.engine == "dask":
        return executors.DaskExecutor(scheduler=options.scheduler, jobs=options.jobs, client=client)
    if options.jobs <= 1 or units <= 1:
        return executors.SerialExecutor()
    return executors.PoolExecutor(options.jobs, initializer=warm_up)


def _schedule(todo: list[tuple[int, WorkUnit]], options: RunOptions, finish, client=None, ex=None) -> None:
    """Run the units' tasks under the sliding window; ``finish(position, outcome)`` as units end.

    A unit is one task (``process_spec``), or, for a sampled spec with more
    candidates than the chunk size, one ``process_chunk`` task per chunk and
    then a ranking ``process_spec`` task with their evaluations. Chunks are
    judged independently, so the report is the one of an unsplit run.
    """
    from collections import deque

    from graspcli.batch.executors import Window
    from graspcli.batch.units import chunk_ranges

    size = options.chunk_size()
    queue: deque = deque()  # (position, unit, kind, args), in batch order
    chunks: dict[int, dict] = {}
    for pos, u in todo:
        if size and u.candidates > size and not (options.resume and _reuse(u.path, options) is not None):
            ranges = chunk_ranges(u.candidates, size)
            chunks[pos] = {"left": len(ranges), "evaluations": [], "failed": None}
            queue.extend((pos, u, "chunk", r) for r in ranges)
        else:
            queue.append((pos, u, "spec", None))
    if ex is None:
        ex = _executor(options, client, units=len(queue))
    positions = sorted({pos for pos, *_ in queue})
    rank_of = {p: k for k, p in enumerate(positions)}
    win = Window(len(positions), ex.in_flight, options.window)
    handles: dict = {}
    group = max(1, getattr(ex, "units_per_task", 1))
    try:
        while queue or handles:
            while queue and win.may_start(rank_of[queue[0][0]]):
                pos, u, kind, args = queue.popleft()
                if kind == "chunk":
                    h = ex.submit(process_chunk, u.path, options, *args)
                    handles[h] = ("chunk", [(pos, u)])
                elif args is not None:  # the ranking task of a chunked spec
                    h = ex.submit(process_spec, u.path, options, args)
                    handles[h] = ("spec", [(pos, u)])
                else:  # whole specs; on executors with a per-task cost, several per task
                    members = [(pos, u)]
                    while (len(members) < group and queue and queue[0][2] == "spec" and queue[0][3] is None
                           and rank_of[queue[0][0]] < win.base + win.window):
                        members.append(queue.popleft()[:2])
                    if len(members) == 1:
                        h = ex.submit(process_spec, u.path, options)
                    else:
                        h = ex.submit(process_specs, [m[1].path for m in members], options)
                    handles[h] = ("spec" if len(members) == 1 else "specs", members)
                win.started()
            for h, result, error in ex.wait():
                kind, members = handles.pop(h)
                win.task_done()
                if kind in ("spec", "specs"):
                    results = [result] if kind == "spec" else (result or [None] * len(members))
                    for (pos, u), res in zip(members, results):
                        if error is not None or res is None:
                            res = SpecOutcome(u.path, u.name, "failed", (Problem(u.path, "", f"worker failed: {type(error).__name__}: {error}").line(),))
                        win.unit_done(rank_of[pos])
                        finish(pos, res)
                    continue
                pos, u = members[0]
                c = chunks[pos]
                c["left"] -= 1
                if error is not None or result.state != "ok":
                    c["failed"] = c["failed"] or (error, result)
                else:
                    c["evaluations"].append(result.evaluation)
                if c["left"] == 0:
                    bad = c["failed"]
                    if bad is not None and bad[1] is not None and bad[1].state == "invalid":
                        win.unit_done(rank_of[pos])
                        finish(pos, SpecOutcome(u.path, u.name, "invalid", bad[1].lines))
                    else:
                        # rank the chunks; after a failed chunk, rerun the spec unsplit so that its
                        # failure (or success) is reported exactly as in a run without chunks
                        ev = None if bad is not None else sorted(c["evaluations"], key=lambda e: e.lo)
                        queue.appendleft((pos, u, "spec", ev))
    finally:
        ex.close()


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
    # start workers first: they import the compute stack while the batch is read
    early = _executor(options, client, units=len(paths)) if options.engine == "local" and options.jobs > 1 and len(paths) > 1 else None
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
                todo.append((pos_of[u.index], u))
        _schedule(todo, options, lambda pos, o: finish(mine[pos], o), client, early)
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
