"""Schedule a batch of specs: units of work, executors, the summary, shards.

A work unit is one spec (or, for a large sampled spec, its candidate chunks
and then a ranking task). Each task is a call of a :mod:`graspcli.pipeline`
function (``process_spec``, ``process_specs``, ``process_chunk``) with
picklable arguments, so the same unit runs in-process, in a process pool or on
Dask; this module never looks inside a spec. Outcomes come back in input
order, so every file written is the same whatever ``jobs`` is.
"""
from __future__ import annotations

import os
import sys
import tempfile
from collections import deque
from collections.abc import Callable, Sequence
from contextlib import AbstractContextManager, nullcontext
from dataclasses import dataclass, replace
from pathlib import Path

from graspcli.batch import executors, kernels
from graspcli.batch.executors import Window
from graspcli.batch.lock import output_lock
from graspcli.batch.units import Shard, WorkUnit, batch_digest, chunk_ranges, plan
from graspcli.errors import Problem
from graspcli.pipeline import (EXIT_FAILED, EXIT_OK, OutputFolder, SpecOptions, SpecOutcome, error_text, forget_peeks,
                               load_core, process_chunk, process_spec, process_specs, reuse)
from graspcli.report import dumps_json, write_atomic
from graspcli.report.atomic import FSYNC, MODE
from graspcli.report.csvfmt import columns, write_csv
from graspcli.report.resume import earlier_names, forget_records, recorded_inputs, remove_stale, run_record
from graspcli.report.tables import SUMMARY, TableStreams, table_file
from graspcli.tol import WORKER_RETRIES

COMMANDS = ("analyze", "optimize", "validate", "kinematics")

#: Candidates per chunk of a sampled spec when the run has several workers:
#: large enough that a chunk's setup (loading the spec, sampling all
#: candidates) is small next to evaluating it, small enough to share 10k
#: candidates among many workers.
DEFAULT_CHUNK = 1000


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
        Reuse results whose inputs are unchanged (see :mod:`graspcli.report.resume`).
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
    stdin: str | None = None  # the temporary copy of a spec read from stdin, reported as "-"

    def chunk_size(self) -> int:
        """Candidates per chunk of a sampled spec (0: never split)."""
        if self.chunk_candidates is not None:
            return max(0, int(self.chunk_candidates))
        return DEFAULT_CHUNK if (self.jobs > 1 or self.engine == "dask") else 0

    @property
    def spec(self) -> SpecOptions:
        """What each spec's path (:mod:`graspcli.pipeline`) needs of these options."""
        return SpecOptions(self.command, self.out_dir, self.seed, self.formats, self.debug, self.resume, self.stdin)


@dataclass(frozen=True)
class BatchResult:
    outcomes: tuple[SpecOutcome, ...]
    summary: str | None = None  # path of summary.csv, when written
    problems: tuple[str, ...] = ()  # run-level lines: summary.csv or a manifest could not be written

    @property
    def exit_code(self) -> int:
        code = max((o.exit_code for o in self.outcomes), default=EXIT_OK)
        return max(code, EXIT_FAILED) if self.problems else code

    def counts(self) -> dict[str, int]:
        out = {"ok": 0, "invalid": 0, "failed": 0}
        for o in self.outcomes:
            out[o.state] += 1
        return out


def _raise(exc: BaseException) -> None:
    raise exc


class _SummaryStream:
    """summary.csv written row by row in batch order as results arrive.

    Rows go to a temporary file of a unique name beside it
    (``summary.csv.XXXXXXXX.partial``, flushed per unit, so it can be
    watched), which is renamed into place when the batch ends; an interrupted
    run removes it (``--resume`` rebuilds the summary). A write that fails (no
    space, file too large) stops the summary, never the batch: ``error`` then
    holds the one line to print, and every report already written stays.
    """
    def __init__(self, path: Path) -> None:
        self.path = path
        self.error: str | None = None
        self.cols = columns()
        self._write_csv = write_csv
        self.fh = None
        self.partial: Path | None = None
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(prefix=f"{path.name}.", suffix=".partial", dir=path.parent)
        except OSError as exc:
            self._guard(lambda: _raise(exc))
            return
        self.partial = Path(tmp)
        self.fh = os.fdopen(fd, "w", encoding="utf-8", errors="backslashreplace", newline="")  # as write_atomic
        self._guard(lambda: os.chmod(tmp, MODE))
        self._guard(lambda: (self.fh.write(write_csv([], self.cols)), self.fh.flush()))

    def _guard(self, action) -> None:
        if self.error is not None:
            return
        try:
            action()
        except OSError as exc:
            self.error = f"{self.path}: not written: {exc.strerror or exc}" + (
                " (every report written is complete; rerun with --resume to make the summary)" if exc.errno is not None else "")
            self.abandon()
            try:  # an earlier run's summary would pass for this run's
                self.path.unlink()
            except OSError:
                pass

    def write(self, rows: tuple[dict, ...]) -> None:
        if rows and self.error is None:
            text = self._write_csv(rows, self.cols)
            self._guard(lambda: (self.fh.write(text.split("\n", 1)[1]), self.fh.flush()))

    def close(self) -> None:
        def finish() -> None:
            self.fh.flush()
            if FSYNC:
                os.fsync(self.fh.fileno())
            self.fh.close()
            os.replace(self.partial, self.path)

        self._guard(finish)

    def abandon(self) -> None:
        """Drop the temporary file (an interrupted or failed summary is never left half-written)."""
        if self.fh is not None:
            try:
                self.fh.close()
            except OSError:
                pass
        if self.partial is not None:
            try:
                os.unlink(self.partial)
            except OSError:
                pass


def _remove_leftovers(summary: Path) -> None:
    """Remove the temporaries of this summary left by a killed run (this run holds the folder's lock for it)."""
    for f in summary.parent.glob(f"{summary.name}.*.partial"):
        try:
            f.unlink()
        except OSError:
            pass


def warm_up() -> None:
    """Import, in a fresh worker, what the pipeline otherwise loads on a worker's first unit.

    Run as the process pool's initializer, so that workers load it while the
    parent is still reading the batch: the systems and the numerical core
    (which the pipeline loads on its first run, for start-up time), the
    default force backend (chosen by name from the method table) and SciPy's
    hull code.
    """
    import scipy.spatial  # noqa: F401

    import graspcli.forces.solvers.exact_cone  # noqa: F401

    if os.environ.get(kernels.NOTICE_ENV):  # the parent asked for the compile notice (not --quiet)
        kernels.announce()
    load_core()


def _executor(options: RunOptions, client=None, units: int = 2):
    """Where the tasks run; never more workers than ``units`` (tasks of the batch)."""
    workers = max(1, min(options.jobs, units))
    if options.engine == "dask":
        return executors.DaskExecutor(scheduler=options.scheduler, jobs=workers, client=client)
    if workers <= 1:
        return executors.SerialExecutor()
    return executors.PoolExecutor(workers, initializer=warm_up)


def _tasks(todo: list[tuple[int, WorkUnit]], options: RunOptions) -> tuple[list, dict[int, dict]]:
    """The batch's tasks in order: ``(position, unit, kind, args, tries)``, and the chunk book-keeping.

    A unit is one task (``process_spec``), or, for a sampled spec with more
    candidates than the chunk size, one ``process_chunk`` task per chunk and
    then a ranking ``process_spec`` task with their evaluations.
    """
    size = options.chunk_size()
    queue: list = []
    chunks: dict[int, dict] = {}
    for pos, u in todo:
        if size and u.candidates > size and not (options.resume and reuse(u.path, options.spec) is not None):
            ranges = chunk_ranges(u.candidates, size)
            chunks[pos] = {"left": len(ranges), "evaluations": [], "warnings": [], "failed": None}
            queue.extend((pos, u, "chunk", r, 0) for r in ranges)
        else:
            queue.append((pos, u, "spec", None, 0))
    return queue, chunks


def _lost(u: WorkUnit, error: BaseException, tries: int) -> SpecOutcome:
    if isinstance(error, executors.NoWorkers):  # never run: there was no worker to lose
        return SpecOutcome(u.path, u.name, "failed", (Problem(u.path, "", f"failed: {error}").line(),))
    times = "once" if tries == 0 else f"{tries + 1} times"
    return SpecOutcome(u.path, u.name, "failed", (Problem(
        u.path, "", f"failed: its worker was lost {times} ({error_text(error)}); a worker is lost when it is "
                    "killed, e.g. by the out-of-memory killer").line(),))


def _schedule(tasks: list, chunks: dict[int, dict], options: RunOptions, finish, ex,
              spec_options: SpecOptions | None = None) -> None:
    """Run the tasks under the sliding window; ``finish(position, outcome)`` as units end.

    Chunks are judged independently, so the report is the one of an unsplit
    run. A task whose worker is lost (killed by a signal, the out-of-memory
    killer; the pool is then replaced by a fresh one) is retried, each of its
    specs alone, :data:`~graspcli.tol.WORKER_RETRIES` times; a spec lost
    again is failed and the batch goes on. On KeyboardInterrupt (SIGINT,
    SIGTERM) the workers are stopped at once and the exception goes on.
    """
    queue: deque = deque(tasks)
    positions = sorted({t[0] for t in queue})
    rank_of = {p: k for k, p in enumerate(positions)}
    win = Window(len(positions), ex.in_flight, options.window)
    handles: dict = {}
    group = max(1, getattr(ex, "units_per_task", 1))
    if spec_options is None:
        spec_options = options.spec  # what each task needs; the scheduling options stay here
    try:
        while queue or handles:
            while queue and win.may_start(rank_of[queue[0][0]]):
                pos, u, kind, args, tries = queue.popleft()
                if kind == "chunk":
                    h = ex.submit(process_chunk, u.path, spec_options, *args)
                    handles[h] = ("chunk", [(pos, u, args, tries)])
                elif args is not None:  # the ranking task of a chunked spec
                    h = ex.submit(process_spec, u.path, spec_options, args[0], args[1])
                    handles[h] = ("spec", [(pos, u, args, tries)])
                else:  # whole specs; on executors with a per-task cost, several per task (never a retried one)
                    members = [(pos, u, None, tries)]
                    while (tries == 0 and len(members) < group and queue and queue[0][2] == "spec"
                           and queue[0][3] is None and queue[0][4] == 0
                           and rank_of[queue[0][0]] < win.base + win.window):
                        p2, u2, _, _, _ = queue.popleft()
                        members.append((p2, u2, None, 0))
                    if len(members) == 1:
                        h = ex.submit(process_spec, u.path, spec_options)
                    else:
                        h = ex.submit(process_specs, [m[1].path for m in members], spec_options)
                    handles[h] = ("spec" if len(members) == 1 else "specs", members)
                win.started()
            for h, result, error in ex.wait():
                kind, members = handles.pop(h)
                win.task_done()
                if kind in ("spec", "specs"):
                    results = [result] if kind == "spec" else (result or [None] * len(members))
                    if error is not None or len(results) != len(members):
                        retry = []
                        for pos, u, args, tries in members:
                            if tries < WORKER_RETRIES:
                                retry.append((pos, u, "spec", args, tries + 1))
                            else:
                                win.unit_done(rank_of[pos])
                                finish(pos, _lost(u, error or RuntimeError("no result"), tries))
                        queue.extendleft(reversed(retry))
                        continue
                    for (pos, u, _, _), res in zip(members, results):
                        win.unit_done(rank_of[pos])
                        finish(pos, res)
                    continue
                pos, u, _, _ = members[0]
                c = chunks[pos]
                c["left"] -= 1
                if error is not None or result.state != "ok":
                    c["failed"] = c["failed"] or (error, result)
                else:
                    c["evaluations"].append(result.evaluation)
                    c["warnings"].extend(result.warnings)
                if c["left"] == 0:
                    if c["failed"] is not None:
                        # rerun the spec unsplit, so that its failure (or success, or invalid input, with the
                        # stale outputs removed) is reported exactly as in a run without chunks
                        queue.appendleft((pos, u, "spec", None, 0))
                    else:
                        ev = sorted(c["evaluations"], key=lambda e: e.lo)
                        queue.appendleft((pos, u, "spec", (ev, tuple(c["warnings"])), 0))
    except BaseException:
        ex.abort()  # interrupted (SIGINT, SIGTERM): stop the workers now, never let them write on
        raise
    ex.close()


def run_batch(
    paths: Sequence[str],
    options: RunOptions,
    on_outcome: Callable[[SpecOutcome], None] | None = None,
    *,
    client=None,
    compile_notice: Callable[[str], None] | None = None,
    serial_stop: AbstractContextManager | None = None,
) -> BatchResult:
    """Run every spec of the batch (or of ``options.shard``); one bad spec never stops the others.

    Outcomes reach ``on_outcome`` as units finish; ``summary.csv`` (with a
    shard, ``summary.shard-I-of-N.csv`` plus ``manifest.shard-I-of-N.json``) is
    streamed in batch order, and each outcome's rows are dropped once written
    there, so memory is bounded by the work in flight. Specs that would write
    the same report name as an earlier spec of the batch are invalid (exit 2)
    rather than overwriting it. ``client`` is an existing
    ``distributed.Client`` for ``engine="dask"``. ``compile_notice`` receives
    one line when this run (any of its processes) starts compiling solver
    kernels (see :mod:`graspcli.batch.kernels`); None says nothing.
    ``serial_stop`` is entered while the tasks run in this process (one
    worker): the command line's :class:`~graspcli.cli.stopguard.StopGuard`.
    Its watcher thread is not running while a pool starts, which forks only
    from a process of one thread.

    Raises
    ------
    RunError
        The output folder is used by another run (see :mod:`graspcli.batch.lock`),
        or the Dask scheduler cannot be reached.
    """
    writes = options.command != "validate"
    with (output_lock(options.out_dir, options.shard) if writes else nullcontext()), \
            kernels.run_notice(compile_notice is not None, compile_notice):
        try:
            return _run_batch([str(p) for p in paths], options, on_outcome, client, serial_stop)
        finally:
            forget_peeks()  # what the plan kept for loads that did not happen (resumed, rejected, interrupted)
            forget_records()  # the run records an invalid spec's clean-up read


def _run_batch(paths: list[str], options: RunOptions, on_outcome, client, serial_stop=None) -> BatchResult:
    shard = options.shard
    owned = sum(1 for i in range(len(paths)) if shard is None or shard.owns(i))
    # start workers first, when there is a unit for each: they import the compute stack while the batch is read
    ex = _executor(options, client, units=owned) if (
        options.engine == "local" and options.jobs > 1 and owned >= options.jobs) else None
    writes = options.command != "validate"
    out = Path(options.out_dir)
    stream = None
    tables = None  # the run's other tables (contacts.csv, ...): see graspcli.report.tables
    problems: list[str] = []
    scheduled = False
    try:
        # a serial run loads its specs in this process: the plan's peek keeps the documents it reads whole
        serial = options.engine == "local" and options.jobs == 1
        # validate checks the names too: it is the check before a run, which refuses a name given twice
        units, rejected = plan(paths, keep=(lambda i: shard is None or shard.owns(i)) if serial else None)
        mine = [u for u in units if shard is None or shard.owns(u.index)]
        pos_of = {u.index: k for k, u in enumerate(mine)}
        outcomes: list[SpecOutcome | None] = [None] * len(mine)
        # outputs an earlier run wrote for these spec paths under names no spec of this batch has now
        renamed = earlier_names(out, {u.name for u in units if u.name is not None}) if writes else {}
        spec_options = options.spec
        if writes:
            target = out / table_file(SUMMARY, shard.tag if shard else None)  # summary[.shard-I-of-N].csv
            _remove_leftovers(target)
            stream = _SummaryStream(target)
            tables = TableStreams(out, shard.tag if shard else None, parquet="parquet" in options.formats)
            # the folder (made now) and the run tables there, which this run replaces or removes as it ends: no
            # spec may read one, nor write over an input of its own (graspcli.pipeline.input_clashes)
            spec_options = replace(spec_options, folder=OutputFolder.of(out, shard.tag if shard else None))
        emitted = 0

        def finish(u: WorkUnit, o: SpecOutcome) -> None:
            nonlocal emitted
            if o.files and o.path in renamed:  # written under its new name: the old name's outputs are stale
                o = _without_earlier_names(o, renamed.pop(o.path), out)
            outcomes[pos_of[u.index]] = o
            if on_outcome is not None:
                on_outcome(o)
            while emitted < len(outcomes) and outcomes[emitted] is not None:  # reorder buffer
                if stream is not None:
                    stream.write(outcomes[emitted].rows)
                    if stream.error is None:  # the tables share the summary's fate: one line if either fails
                        tables.write(outcomes[emitted].rows)
                    outcomes[emitted] = replace(outcomes[emitted], rows=())  # in summary.csv now
                emitted += 1

        todo = []
        for u in mine:
            if u.index in rejected:
                finish(u, SpecOutcome(u.path, u.name, "invalid", rejected[u.index]))
            else:
                todo.append((pos_of[u.index], u))
        tasks, chunks = _tasks(todo, options)
        if tasks:
            if ex is None:
                ex = _executor(options, client, units=len(tasks))
            scheduled = True
            in_process = serial_stop is not None and isinstance(ex, executors.SerialExecutor)
            with serial_stop if in_process else nullcontext():
                _schedule(tasks, chunks, options, lambda pos, o: finish(mine[pos], o), ex, spec_options)
        read = sorted({t for o in outcomes if o is not None for t in o.inputs_in_tables})
        if stream is not None and read:  # a spec reads one of the run's tables: none is replaced or removed
            stream.error = (f"{out / read[0]}: not written, nor any other table of this run: it is an input of a "
                            "spec of this run (see its line); write to another folder (-o DIR)")
            stream.abandon()
            tables.abandon()
        elif stream is not None:
            stream.close()
            if stream.error is None:
                tables.close(stream.path)  # and, with --format parquet, summary.csv's twin summary.parquet
            else:
                tables.discard()
    except BaseException:
        if ex is not None and not scheduled:
            ex.abort()
        if stream is not None:
            stream.abandon()  # interrupted: never a truncated summary.csv (--resume rebuilds it)
        if tables is not None:
            tables.abandon()
        raise
    if ex is not None and not scheduled:
        ex.close()
    if stream is not None and (stream.error or tables.error):
        problems.append(stream.error or tables.error)
    final = tuple(o for o in outcomes if o is not None)
    if shard is not None and writes:
        from graspcli.batch.shards import manifest, manifest_name  # sharded runs only: not a cost of every start-up

        entries = []
        for u, o in zip(mine, final):
            report = next((Path(f).name for f in o.files if f.endswith(".report.json")), None)
            entries.append({"index": u.index, "path": u.path, "name": o.name, "state": o.state, "report": report})
        target = out / manifest_name(shard)
        try:
            write_atomic(target, dumps_json(manifest(shard, options.command, len(paths), batch_digest(paths), entries,
                                                         seed=options.seed)))
        except OSError as exc:
            problems.append(f"{target}: not written: {exc.strerror or exc}")
    summary = str(stream.path) if stream is not None and not stream.error else None
    return BatchResult(final, summary, tuple(problems))


def _without_earlier_names(o: SpecOutcome, earlier: list[tuple[str, dict]], out: Path) -> SpecOutcome:
    """``o`` after removing what the run records of its spec's earlier names list, with one line per name.

    No spec of this batch writes those names (:func:`~graspcli.report.resume.earlier_names`),
    so nothing of this run can be removed, whatever order its specs finish in.
    """
    lines = list(o.lines)
    inputs = recorded_inputs(run_record(out, o.name)) if o.name is not None else []  # what the spec read now
    for name, rec in earlier:
        removed = remove_stale(o.path, name, out, rec, inputs=inputs)
        if removed:
            lines.append(Problem(o.path, "name", f"removed the outputs of its earlier name {name!r}: "
                                 + ", ".join(removed)).line())
    return replace(o, lines=tuple(lines))


def stderr_line(text: str) -> None:
    print(text, file=sys.stderr, flush=True)
