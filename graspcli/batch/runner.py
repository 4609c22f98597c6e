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
from dataclasses import dataclass, replace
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


def _failed_report(path: str, name: str | None, system: str, message: str) -> dict:
    from graspcli import REPORT_FORMAT

    return {"format": REPORT_FORMAT, "name": name, "spec": path, "system": system, "status": "failed", "error": message}


def _run_record(spec, options: RunOptions, seconds: float, outputs: list[str] | None = None) -> dict:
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
        "outputs": sorted(outputs or []),  # the files written for this spec, removed if it becomes invalid
    }


def _bound(text: str) -> str:
    """One line of at most ERROR_MESSAGE_CHARS characters (an exception's text can hold a whole input)."""
    from graspcli.tol import ERROR_MESSAGE_CHARS

    text = " ".join(str(text).split("\n"))
    return text if len(text) <= ERROR_MESSAGE_CHARS else text[: ERROR_MESSAGE_CHARS - 3] + "..."


def _exc_text(exc: BaseException) -> str:
    """``Type: message`` of an unexpected exception (a graspcli error: its message only), one bounded line."""
    if isinstance(exc, GraspcliError):
        return _bound(str(exc))
    if isinstance(exc, RecursionError):  # its text names wherever the stack ran out: the same words every time
        return "RecursionError: nested too deeply (Python's recursion limit)"
    if isinstance(exc, MemoryError):
        return "MemoryError: out of memory"
    if isinstance(exc, OSError) and exc.strerror:
        where = f": {Path(exc.filename).name}" if exc.filename else ""
        return _bound(f"{type(exc).__name__}: [Errno {exc.errno}] {exc.strerror}{where}")
    return _bound(f"{type(exc).__name__}: {exc}")


def _debug_tail(options: RunOptions) -> str:
    return ("\n" + traceback.format_exc().rstrip()) if options.debug else ""


def _warning_texts(caught: list) -> list[str]:
    """Each distinct warning once, ``Category: message (file:line)``, sorted (so the same for every --jobs)."""
    root = Path(__file__).resolve().parent.parent.parent
    out = set()
    for w in caught:
        try:
            where = str(Path(w.filename).resolve().relative_to(root))
        except (ValueError, OSError):
            where = Path(w.filename).name
        out.add(_bound(f"{w.category.__name__}: {w.message} ({where}:{w.lineno})"))
    return sorted(out)


def _with_warnings(outcome: SpecOutcome, texts: list[str]) -> SpecOutcome:
    """At most one stderr line for the warnings a spec raised (NumPy RuntimeWarnings and the like)."""
    texts = sorted(set(texts))
    if not texts:
        return outcome
    more = f" (and {len(texts) - 1} other warning{'s' if len(texts) > 2 else ''})" if len(texts) > 1 else ""
    line = f"{outcome.path}: warning: {texts[0]}{more}"
    return replace(outcome, lines=outcome.lines + (line,))


def _load(path: str, debug: bool = False) -> tuple[object, tuple[str, ...]]:
    """(spec, ()) or (None, problem lines): every failure to load is an input problem of this spec (exit 2)."""
    from graspcli.spec import load_spec

    try:
        return load_spec(path), ()
    except SpecError as exc:
        return None, tuple(_bound(p.line()) for p in exc.problems)
    except Exception as exc:  # RecursionError, OverflowError, ...: the input is what could not be read
        tail = ("\n" + traceback.format_exc().rstrip()) if debug else ""
        return None, (Problem(path, "", f"cannot load the spec: {_exc_text(exc)}{tail}").line(),)


def _name_max(out: Path) -> int:
    """The longest file name (bytes) in the output folder (or the nearest existing parent)."""
    from graspcli.tol import FILE_NAME_BYTES

    for d in (out, *out.parents):
        try:
            return int(os.pathconf(str(d), "PC_NAME_MAX"))
        except (OSError, ValueError, AttributeError):
            if d.exists():
                break
    return FILE_NAME_BYTES


def _name_problem(path: str, name: str, out: Path) -> str | None:
    """A line when the report name cannot become file names in ``out`` (ENAMETOOLONG), else None."""
    from graspcli.tol import NAME_SUFFIX_BYTES

    limit = _name_max(out)
    n = len(name.encode("utf-8", "surrogateescape"))
    if n + NAME_SUFFIX_BYTES <= limit:
        return None
    return Problem(path, "name", f"report name is {n} bytes long; file names in {out} hold at most {limit} bytes and "
                   f"graspcli appends up to {NAME_SUFFIX_BYTES} (.report.json, .workspace.csv, ...): use a name of at "
                   f"most {limit - NAME_SUFFIX_BYTES} bytes").line()


def _invalid(path: str, name: str | None, lines: tuple[str, ...], options: RunOptions, t0: float) -> SpecOutcome:
    """An invalid spec: nothing is written, and what an earlier run wrote for it is removed (it is stale)."""
    if options.command != "validate":
        from graspcli.batch.resume import remove_stale
        from graspcli.batch.units import spec_name

        try:
            stale = name or spec_name(path) or Path(path).stem
            removed = remove_stale(path, stale, Path(options.out_dir))
        except Exception:  # cleaning up is a courtesy; it never changes the outcome
            removed = []
        if removed:
            lines = lines + (Problem(path, "", "removed stale outputs of an earlier run: " + ", ".join(removed)).line(),)
    return SpecOutcome(path, name, "invalid", lines, seconds=time.perf_counter() - t0)


def process_spec(path: str, options: RunOptions, evaluations: list | None = None,
                 prior_warnings: tuple[str, ...] = ()) -> SpecOutcome:
    """Validate one spec and, unless validating, compute and write its outputs.

    Never raises (but for KeyboardInterrupt and SystemExit): whatever goes
    wrong is this spec's outcome — ``invalid`` when the input cannot be
    loaded or named, ``failed`` (with a failed report where one can be
    written) when computing or writing fails — so a task holding several
    specs never loses the others. Warnings raised meanwhile (NumPy
    RuntimeWarnings) become at most one stderr line.

    ``evaluations`` are the candidate chunks of a split sampled spec
    (:func:`process_chunk`); this call then only ranks and reports.
    ``prior_warnings`` are the chunks' warnings.
    """
    import warnings

    t0 = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            outcome = _process_spec(path, options, evaluations, t0)
        except Exception as exc:  # a last resort: each step below catches its own
            outcome = SpecOutcome(path, None, "failed",
                                  (Problem(path, "", f"failed: {_exc_text(exc)}{_debug_tail(options)}").line(),),
                                  seconds=time.perf_counter() - t0)
    return _with_warnings(outcome, list(prior_warnings) + _warning_texts(caught))


def _process_spec(path: str, options: RunOptions, evaluations: list | None, t0: float) -> SpecOutcome:
    if options.resume and options.command != "validate":
        reused = _reuse(path, options)
        if reused is not None:
            return reused
    spec, problems = _load(path, options.debug)
    if spec is None:
        return _invalid(path, None, problems, options, t0)
    lines = tuple(_bound(f"{path}: warning: {w}") for w in getattr(spec, "warnings", ()))
    if options.command == "validate":
        return SpecOutcome(path, spec.name, "ok", lines, seconds=time.perf_counter() - t0)
    out = Path(options.out_dir)
    bad_name = _name_problem(path, spec.name, out)
    if bad_name is not None:
        return _invalid(path, spec.name, lines + (bad_name,), options, t0)

    from graspcli import systems

    state = "ok"
    try:
        extra = {"evaluations": evaluations} if evaluations is not None else {}
        report = systems.run(spec, command=options.command, seed=options.seed, **extra)
    except SpecError as exc:  # an input problem only found while running
        return _invalid(path, spec.name, lines + tuple(_bound(p.line()) for p in exc.with_path(path).problems),
                        options, t0)
    except Exception as exc:  # a bug or an unexpected library failure: this spec fails, the batch goes on
        lines = lines + (Problem(path, "", f"failed while running: {_exc_text(exc)}{_debug_tail(options)}").line(),)
        report = _failed_report(path, spec.name, spec.system, _exc_text(exc))
        state = "failed"
    tables = report.pop(TABLES_KEY, None) or {}
    profile = report.pop(systems.PROFILE_KEY, None)  # a hand's hardware profile: NAME.profile.yaml
    try:
        rows, texts = _outputs(report, tables, profile, spec.name, out, options.formats, state)
    except Exception as exc:  # not writable as strict JSON/CSV (a non-finite number): this spec fails
        msg = _exc_text(exc)
        lines = lines + (Problem(path, "", f"failed while writing its report: {msg}{_debug_tail(options)}").line(),)
        state = "failed"
        rows, texts = _outputs(_failed_report(path, spec.name, spec.system, f"cannot write the report: {msg}"),
                               {}, None, spec.name, out, options.formats, state)
    from graspcli.batch.resume import remove_stale, run_record

    previous = run_record(out, spec.name)  # what the last run wrote for this spec
    files: list[str] = []
    write_target = out / f"{spec.name}.run.json"
    try:
        for f, text in texts:
            write_target = f
            _write(f, text)
            files.append(str(f))
        write_target = out / f"{spec.name}.run.json"
        outputs = [Path(f).name for f in files] + [write_target.name]
        _write(write_target, _dumps(_run_record(spec, options, time.perf_counter() - t0, outputs)))
        files.append(str(write_target))
        if previous is not None:  # the last run's files this run did not write would pass for this run's
            # (a report of the other --format stays: it may have been asked for in a run of its own)
            keep = {*outputs, f"{spec.name}.report.json", f"{spec.name}.report.csv"}
            remove_stale(path, spec.name, out, previous, keep=frozenset(keep))
    except Exception as exc:  # no space, file too large, read-only, ...: this spec fails, the rest go on
        msg = _exc_text(exc)
        lines = lines + (Problem(path, "", f"failed while writing {write_target.name}: {msg}").line(),)
        failed = _failed_report(path, spec.name, spec.system, f"cannot write {write_target.name}: {msg}")
        rows = tuple(_summary_rows(failed))
        state = "failed"
        if write_target.name.endswith(".report.json") or not any(f.endswith(".report.json") for f in files):
            try:  # a failed report where there is room for one; the old report must not pass for this run's
                f = out / f"{spec.name}.report.json"
                _write(f, _dumps(failed))
                if str(f) not in files:
                    files.append(str(f))
            except Exception:
                pass
    return SpecOutcome(path, spec.name, state, lines, rows, tuple(files), time.perf_counter() - t0)


def _write(path: Path, text: str) -> None:
    from graspcli import report

    report.write_atomic(path, text)  # looked up at call time: tests replace it to simulate a full disk


def _dumps(obj) -> str:
    from graspcli.report import dumps_json

    return dumps_json(obj)


def _summary_rows(report: dict) -> list[dict]:
    from graspcli.report import summary_rows

    return summary_rows(report)


def _outputs(report: dict, tables: dict, profile, name: str, out: Path, formats: tuple[str, ...],
             state: str) -> tuple[tuple[dict, ...], list[tuple[Path, str]]]:
    """The summary rows and every output file's text, all serialised before anything is written.

    Raises ValueError (strict JSON refuses NaN and infinities) or whatever a
    serialiser raises: then nothing of this report has touched the disk.
    """
    from graspcli.report import write_csv

    rows = tuple(_summary_rows(report))
    row_text = write_csv(rows)  # the parent streams these rows into summary.csv: they must serialise here
    texts: list[tuple[Path, str]] = []
    if "json" in formats or state == "failed":
        texts.append((out / f"{name}.report.json", _dumps(report)))
    if "csv" in formats:
        texts.append((out / f"{name}.report.csv", row_text))
    for suffix, table in tables.items():  # e.g. a cable workspace scan: NAME.workspace.csv
        texts.append((out / f"{name}.{suffix}.csv", write_csv(table["rows"], tuple(table["columns"]))))
    if profile is not None:
        from graspcli.report.profile import dumps_profile

        texts.append((out / f"{name}.profile.yaml", dumps_profile(profile)))
    return rows, texts


@dataclass(frozen=True)
class ChunkOutcome:
    """One candidate chunk of a sampled spec: its evaluation, or why there is none."""

    state: str  # ok | invalid | failed
    lines: tuple[str, ...] = ()
    evaluation: object = None
    warnings: tuple[str, ...] = ()


def process_specs(paths: list[str], options: RunOptions) -> list[SpecOutcome]:
    """Several whole specs in one task (executors where each task costs a round trip).

    Each spec's outcome is its own: :func:`process_spec` never raises.
    """
    return [process_spec(p, options) for p in paths]


def process_chunk(path: str, options: RunOptions, lo: int, hi: int) -> ChunkOutcome:
    """Evaluate candidates lo ≤ i < hi of a sampled spec (a task of a split run).

    Never raises: a chunk that cannot be evaluated says so, and the spec is
    then run unsplit, so that its outcome is the one of a run without chunks.
    """
    import warnings

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            out = _process_chunk(path, options, lo, hi)
        except Exception as exc:
            out = ChunkOutcome("failed", (_exc_text(exc),))
    return replace(out, warnings=tuple(_warning_texts(caught)))


def _process_chunk(path: str, options: RunOptions, lo: int, hi: int) -> ChunkOutcome:
    from graspcli.systems.sampled import evaluate_chunk

    spec, problems = _load(path)
    if spec is None:
        return ChunkOutcome("invalid", problems)
    if getattr(spec, "sampling", None) is None:
        return ChunkOutcome("failed", (Problem(path, "", "not a sampled spec: cannot be split into candidate chunks").line(),))
    try:
        return ChunkOutcome("ok", (), evaluate_chunk(spec, lo, hi, seed=options.seed))
    except Exception as exc:  # reported by the unsplit rerun that follows
        return ChunkOutcome("failed", (_exc_text(exc),))


def _reuse(path: str, options: RunOptions) -> SpecOutcome | None:
    from graspcli.batch.resume import reusable
    from graspcli.batch.units import spec_name

    from graspcli.batch.resume import is_regular

    if not is_regular(path):  # a FIFO or a device: never opened here (loading says what is wrong)
        return None
    try:
        name = spec_name(path)
        if name is None:
            return None
        out = Path(options.out_dir)
        rows = reusable(path, name, out, options.command, options.seed, options.formats)
    except Exception:  # anything odd about the previous result: recompute
        return None
    if rows is None:
        return None
    files = [str(out / f"{name}.report.{fmt}") for fmt in ("json", "csv") if fmt in options.formats]
    return SpecOutcome(path, name, "ok", (), tuple(rows), tuple(files), reused=True)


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
        import tempfile

        from graspcli.report.atomic import MODE
        from graspcli.report.csvfmt import columns, write_csv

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
        self.fh = os.fdopen(fd, "w", encoding="utf-8", newline="")
        self._guard(lambda: os.chmod(tmp, MODE))
        self._guard(lambda: (self.fh.write(write_csv([], self.cols)), self.fh.flush()))

    def _guard(self, action) -> None:
        if self.error is not None:
            return
        try:
            action()
        except OSError as exc:
            self.error = f"{self.path}: not written: {exc.strerror or exc}" + (
                " (the reports are written; rerun with --resume to make the summary)" if exc.errno is not None else "")
            self.abandon()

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
    """Import the compute stack (numpy, scipy, clarabel, the core) in a fresh worker.

    Run as the process pool's initializer, so that workers load it while the
    parent is still reading the batch, not on their first unit.
    """
    from importlib import import_module

    for name in ("graspcli.spec", "graspcli.systems.grasp", "graspcli.closure", "graspcli.quality.wrench_space",
                 "graspcli.forces.solvers.exact_cone", "scipy.spatial"):
        import_module(name)


def _executor(options: RunOptions, client=None, units: int = 2):
    """Where the tasks run; never more workers than ``units`` (tasks of the batch)."""
    from graspcli.batch import executors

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
    from graspcli.batch.units import chunk_ranges

    size = options.chunk_size()
    queue: list = []
    chunks: dict[int, dict] = {}
    for pos, u in todo:
        if size and u.candidates > size and not (options.resume and _reuse(u.path, options) is not None):
            ranges = chunk_ranges(u.candidates, size)
            chunks[pos] = {"left": len(ranges), "evaluations": [], "warnings": [], "failed": None}
            queue.extend((pos, u, "chunk", r, 0) for r in ranges)
        else:
            queue.append((pos, u, "spec", None, 0))
    return queue, chunks


def _lost(u: WorkUnit, error: BaseException, tries: int) -> SpecOutcome:
    times = "once" if tries == 0 else f"{tries + 1} times"
    return SpecOutcome(u.path, u.name, "failed", (Problem(
        u.path, "", f"failed: its worker was lost {times} ({_exc_text(error)}); a worker is lost when it is "
                    "killed, e.g. by the out-of-memory killer").line(),))


def _schedule(tasks: list, chunks: dict[int, dict], options: RunOptions, finish, ex) -> None:
    """Run the tasks under the sliding window; ``finish(position, outcome)`` as units end.

    Chunks are judged independently, so the report is the one of an unsplit
    run. A task whose worker is lost (killed by a signal, the out-of-memory
    killer; the pool is then replaced by a fresh one) is retried, each of its
    specs alone, :data:`~graspcli.tol.WORKER_RETRIES` times; a spec lost
    again is failed and the batch goes on. On KeyboardInterrupt (SIGINT,
    SIGTERM) the workers are stopped at once and the exception goes on.
    """
    from collections import deque

    from graspcli.batch.executors import Window
    from graspcli.tol import WORKER_RETRIES

    queue: deque = deque(tasks)
    positions = sorted({t[0] for t in queue})
    rank_of = {p: k for k, p in enumerate(positions)}
    win = Window(len(positions), ex.in_flight, options.window)
    handles: dict = {}
    group = max(1, getattr(ex, "units_per_task", 1))
    try:
        while queue or handles:
            while queue and win.may_start(rank_of[queue[0][0]]):
                pos, u, kind, args, tries = queue.popleft()
                if kind == "chunk":
                    h = ex.submit(process_chunk, u.path, options, *args)
                    handles[h] = ("chunk", [(pos, u, args, tries)])
                elif args is not None:  # the ranking task of a chunked spec
                    h = ex.submit(process_spec, u.path, options, args[0], args[1])
                    handles[h] = ("spec", [(pos, u, args, tries)])
                else:  # whole specs; on executors with a per-task cost, several per task (never a retried one)
                    members = [(pos, u, None, tries)]
                    while (tries == 0 and len(members) < group and queue and queue[0][2] == "spec"
                           and queue[0][3] is None and queue[0][4] == 0
                           and rank_of[queue[0][0]] < win.base + win.window):
                        p2, u2, _, _, _ = queue.popleft()
                        members.append((p2, u2, None, 0))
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
) -> BatchResult:
    """Run every spec of the batch (or of ``options.shard``); one bad spec never stops the others.

    Outcomes reach ``on_outcome`` as units finish; ``summary.csv`` (with a
    shard, ``summary.shard-I-of-N.csv`` plus ``manifest.shard-I-of-N.json``) is
    streamed in batch order, and each outcome's rows are dropped once written
    there, so memory is bounded by the work in flight. Specs that would write
    the same report name as an earlier spec of the batch are invalid (exit 2)
    rather than overwriting it. ``client`` is an existing
    ``distributed.Client`` for ``engine="dask"``.

    Raises
    ------
    RunError
        The output folder is used by another run (see :mod:`graspcli.batch.lock`),
        or the Dask scheduler cannot be reached.
    """
    from contextlib import nullcontext

    from graspcli.batch.lock import output_lock

    writes = options.command != "validate"
    with (output_lock(options.out_dir, options.shard) if writes else nullcontext()):
        return _run_batch([str(p) for p in paths], options, on_outcome, client)


def _run_batch(paths: list[str], options: RunOptions, on_outcome, client) -> BatchResult:
    shard = options.shard
    owned = sum(1 for i in range(len(paths)) if shard is None or shard.owns(i))
    # start workers first, when there is a unit for each: they import the compute stack while the batch is read
    ex = _executor(options, client, units=owned) if (
        options.engine == "local" and options.jobs > 1 and owned >= options.jobs) else None
    writes = options.command != "validate"
    out = Path(options.out_dir)
    stream = None
    problems: list[str] = []
    scheduled = False
    try:
        units, rejected = plan(paths, check_names=writes)
        mine = [u for u in units if shard is None or shard.owns(u.index)]
        pos_of = {u.index: k for k, u in enumerate(mine)}
        outcomes: list[SpecOutcome | None] = [None] * len(mine)
        if writes:
            target = out / (f"summary.{shard.tag}.csv" if shard else "summary.csv")
            _remove_leftovers(target)
            stream = _SummaryStream(target)
        emitted = 0

        def finish(u: WorkUnit, o: SpecOutcome) -> None:
            nonlocal emitted
            outcomes[pos_of[u.index]] = o
            if on_outcome is not None:
                on_outcome(o)
            while emitted < len(outcomes) and outcomes[emitted] is not None:  # reorder buffer
                if stream is not None:
                    stream.write(outcomes[emitted].rows)
                    outcomes[emitted] = replace(outcomes[emitted], rows=())  # in summary.csv now
                emitted += 1

        todo = []
        for u in mine:
            if u.index in rejected:
                finish(u, SpecOutcome(u.path, u.name, "invalid", (rejected[u.index],)))
            else:
                todo.append((pos_of[u.index], u))
        tasks, chunks = _tasks(todo, options)
        if tasks:
            if ex is None:
                ex = _executor(options, client, units=len(tasks))
            scheduled = True
            _schedule(tasks, chunks, options, lambda pos, o: finish(mine[pos], o), ex)
        if stream is not None:
            stream.close()
    except BaseException:
        if ex is not None and not scheduled:
            ex.abort()
        if stream is not None:
            stream.abandon()  # interrupted: never a truncated summary.csv (--resume rebuilds it)
        raise
    if ex is not None and not scheduled:
        ex.close()
    if stream is not None and stream.error:
        problems.append(stream.error)
    final = tuple(o for o in outcomes if o is not None)
    if shard is not None and writes:
        from graspcli.batch.shards import manifest, manifest_name
        from graspcli.report import dumps_json, write_atomic

        entries = []
        for u, o in zip(mine, final):
            report = next((Path(f).name for f in o.files if f.endswith(".report.json")), None)
            entries.append({"index": u.index, "path": u.path, "name": o.name, "state": o.state, "report": report})
        target = out / manifest_name(shard)
        try:
            write_atomic(target, dumps_json(manifest(shard, options.command, len(paths), batch_digest(paths), entries)))
        except OSError as exc:
            problems.append(f"{target}: not written: {exc.strerror or exc}")
    summary = str(stream.path) if stream is not None and not stream.error else None
    return BatchResult(final, summary, tuple(problems))


def stderr_line(text: str) -> None:
    print(text, file=sys.stderr, flush=True)
