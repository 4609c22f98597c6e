"""One spec (or one unit of specs) from its file to its written outputs.

The per-spec path, in order, each step one plain function:

1. :func:`load` — read and validate the spec (:func:`graspcli.spec.load_spec`);
   every failure to load is an input problem of this spec;
2. :func:`graspcli.systems.run` — the spec's record → wrench systems → numerical
   core → a :class:`~graspcli.systems.result.SystemResult` (report, side tables,
   a hand's profile);
3. :func:`serialise` — every output file's text (strict JSON, CSV, profile YAML)
   before anything touches the disk;
4. :func:`write` — the check that no output is one of the spec's inputs
   (:func:`input_clashes`), the removal of what an earlier run wrote for it
   that this run does not, atomic writes and the spec's run record
   ``NAME.run.json``.

:func:`process_spec` runs them and never raises: whatever goes wrong becomes
the spec's :class:`SpecOutcome`. :func:`process_chunk` evaluates one candidate
chunk of a sampled spec, :func:`process_specs` several whole specs (one task),
computing them together (:func:`graspcli.systems.run_many`: a system's batched
path sees the whole stack) with each outcome the one :func:`process_spec`
would give.
All are plain top-level functions of picklable arguments, so
:mod:`graspcli.batch` runs them in-process, in a process pool or on Dask and
never looks inside a spec. :func:`peek_unit` gives the scheduler the two
numbers it plans with (report name, sampling candidates) without a full load.
"""
from __future__ import annotations

import os
import platform
import secrets
import time
import traceback
import warnings
from dataclasses import dataclass, replace
from pathlib import Path

import numpy

import graspcli.report
from graspcli import REPORT_FORMAT, __version__, systems
from graspcli.errors import GraspcliError, Problem, SpecError, shown_path
from graspcli.report import dumps_json, summary_rows, write_csv
from graspcli.report.jsonfmt import dumps_canonical
from graspcli.report.parquet import table_bytes
from graspcli.report.profile import dumps_profile
from graspcli.report.resume import (inputs_key, is_regular, recorded_name, remove_stale, reusable, run_record,
                                    run_table_ids)
from graspcli.report.tables import record_tables, run_rows
from graspcli.report.units import with_units
from graspcli.spec import load_spec
from graspcli.spec.yamlio import drop_kept, peek_scalars
from graspcli.systems.result import SystemResult, Table
from graspcli.tol import ERROR_MESSAGE_CHARS, FILE_NAME_BYTES, NAME_SUFFIX_BYTES

EXIT_OK, EXIT_FAILED, EXIT_INVALID = 0, 1, 2


@dataclass(frozen=True)
class OutputFolder:
    """The output folder as a batch found it when it started (:meth:`of`): what each spec's clash check compares.

    Attributes
    ----------
    identity : (int, int) or None
        ``(st_dev, st_ino)`` of the folder (None: it could not be read).
    tables : tuple of (int, int, str)
        ``(st_dev, st_ino, name)`` of each run table there (``summary.csv``,
        ``contacts.csv``, ...): the batch replaces or removes them as it ends,
        so none may be a spec's input.
    run : str
        This run, which keys each process's cache of its specs' folders.
    """

    identity: tuple[int, int] | None
    tables: tuple[tuple[int, int, str], ...] = ()
    run: str = ""

    @classmethod
    def of(cls, out: Path, tag: str | None = None) -> OutputFolder:
        """The folder ``out`` now, with its run tables of shard ``tag`` (a few ``stat`` calls, once per run)."""
        return cls(_identity(out), run_table_ids(out, tag), secrets.token_hex(8))


@dataclass(frozen=True)
class SpecOptions:
    """What a spec's path needs of the run's options (the rest is scheduling).

    Attributes
    ----------
    command : str
        ``analyze``, ``optimize``, ``kinematics`` or ``validate`` (writes nothing).
    out_dir : Path
        The output folder.
    seed : int or None
        Overrides every spec's sampling seed.
    formats : tuple of str
        ``json`` and/or ``csv`` per-spec outputs.
    debug : bool
        Tracebacks in error lines.
    resume : bool
        Reuse results whose inputs are unchanged (see :mod:`graspcli.report.resume`).
    stdin : str or None
        The temporary copy of a spec read from stdin: its report, its summary
        rows and its tables name it ``-`` (:data:`STDIN`), which is what the
        user gave, not a path that is gone when the run ends.
    folder : OutputFolder or None
        The output folder as the batch found it when it started, for each
        spec's check of its outputs against its inputs (:func:`input_clashes`);
        None (a caller without a batch): every spec looks for itself.
    """

    command: str = "analyze"
    out_dir: Path = Path("graspcli-out")
    seed: int | None = None
    formats: tuple[str, ...] = ("json",)
    debug: bool = False
    resume: bool = False
    stdin: str | None = None
    folder: OutputFolder | None = None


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
    inputs_in_tables: tuple[str, ...] = ()  # run tables (summary.csv, ...) this spec reads: the batch must leave them

    @property
    def exit_code(self) -> int:
        return {"ok": EXIT_OK, "failed": EXIT_FAILED, "invalid": EXIT_INVALID}[self.state]


#: How a report names the spec read from stdin (the command line's argument for it).
STDIN = "-"


def _reported(path: str, options: SpecOptions) -> str:
    """The spec's path as its report gives it: ``-`` for the copy of stdin, else the path."""
    return STDIN if options.stdin is not None and path == options.stdin else path


def _failed_report(path: str, name: str | None, system: str, message: str) -> dict:
    return {"format": REPORT_FORMAT, "name": name, "spec": path, "system": system, "status": "failed", "error": message}


def _run_record(spec, options: SpecOptions, seconds: float, outputs: list[str] | None = None) -> dict:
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
    text = " ".join(str(text).split("\n"))
    return text if len(text) <= ERROR_MESSAGE_CHARS else text[: ERROR_MESSAGE_CHARS - 3] + "..."


def error_text(exc: BaseException) -> str:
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


def _debug_tail(options: SpecOptions) -> str:
    return ("\n" + traceback.format_exc().rstrip()) if options.debug else ""


def warning_texts(caught: list) -> list[str]:
    """Each distinct warning once, ``Category: message (file:line)``, sorted (so the same for every --jobs)."""
    if not caught:  # nearly every spec: resolving the checkout's path would be most of the call
        return []
    root = Path(__file__).resolve().parent.parent  # the checkout holding graspcli/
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


def load(path: str, debug: bool = False) -> tuple[object, tuple[str, ...]]:
    """(spec, ()) or (None, problem lines): every failure to load is an input problem of this spec (exit 2)."""
    try:
        return load_spec(path), ()
    except SpecError as exc:
        return None, tuple(_bound(p.line()) for p in exc.problems)
    except Exception as exc:  # RecursionError, OverflowError, ...: the input is what could not be read
        tail = ("\n" + traceback.format_exc().rstrip()) if debug else ""
        return None, (Problem(path, "", f"cannot load the spec: {error_text(exc)}{tail}").line(),)


def _name_max(out: Path) -> int:
    """The longest file name (bytes) in the output folder (or the nearest existing parent)."""
    for d in (out, *out.parents):
        try:
            return int(os.pathconf(str(d), "PC_NAME_MAX"))
        except (OSError, ValueError, AttributeError):
            if d.exists():
                break
    return FILE_NAME_BYTES


def _name_problem(path: str, name: str, out: Path) -> str | None:
    """A line when the report name cannot become file names in ``out`` (ENAMETOOLONG), else None."""
    limit = _name_max(out)
    n = len(name.encode("utf-8", "surrogateescape"))
    if n + NAME_SUFFIX_BYTES <= limit:
        return None
    return Problem(path, "name", f"report name is {n} bytes long; file names in {out} hold at most {limit} bytes and "
                   f"graspcli appends up to {NAME_SUFFIX_BYTES} (.report.json, .workspace.csv, ...): use a name of at "
                   f"most {limit - NAME_SUFFIX_BYTES} bytes").line()


def _invalid(path: str, name: str | None, lines: tuple[str, ...], options: SpecOptions, t0: float,
             clean: bool = True, inputs: tuple[str, ...] = ()) -> SpecOutcome:
    """An invalid spec: nothing is written, and what an earlier run wrote for it is removed (it is stale).

    ``clean=False``: the spec is invalid only for this command (a kinematics spec given to ``analyze``), so
    what the command that runs it wrote stays. Never removed: the spec file, the files the earlier run
    read for it (its record's ``files``) and ``inputs`` (the files this load read, when it got that far).
    """
    if options.command != "validate" and clean:
        try:
            out = Path(options.out_dir)
            stale = name or spec_name(path) or Path(path).stem
            removed = remove_stale(path, stale, out, inputs=inputs)
            if not removed and name is None:  # not named now (bad YAML, a bad name): the record that names this path
                recorded = recorded_name(path, out)
                removed = remove_stale(path, recorded, out, inputs=inputs) if recorded is not None else []
        except Exception:  # cleaning up is a courtesy; it never changes the outcome
            removed = []
        if removed:
            lines = lines + (Problem(path, "", "removed stale outputs of an earlier run: " + ", ".join(removed)).line(),)
    return SpecOutcome(path, name, "invalid", lines, seconds=time.perf_counter() - t0)


def process_spec(path: str, options: SpecOptions, evaluations: list | None = None,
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
    t0 = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            outcome = _process_spec(path, options, evaluations, t0)
        except Exception as exc:  # a last resort: each step below catches its own
            outcome = SpecOutcome(path, None, "failed",
                                  (Problem(path, "", f"failed: {error_text(exc)}{_debug_tail(options)}").line(),),
                                  seconds=time.perf_counter() - t0)
    return _with_warnings(outcome, list(prior_warnings) + warning_texts(caught))


def _process_spec(path: str, options: SpecOptions, evaluations: list | None, t0: float) -> SpecOutcome:
    ready = _prepare(path, options, t0)
    if isinstance(ready, SpecOutcome):
        return ready
    spec, lines = ready
    result, state, lines = _compute(path, spec, options, evaluations, lines)
    return _finish(path, spec, options, result, state, lines, t0)


def _prepare(path: str, options: SpecOptions, t0: float) -> SpecOutcome | tuple[object, tuple[str, ...]]:
    """(spec, warning lines) of a spec ready to compute, or its final outcome (reused, invalid, validated)."""
    if options.resume and options.command != "validate":
        reused = reuse(path, options)
        if reused is not None:
            return reused
    spec, problems = load(path, options.debug)
    if spec is None:
        return _invalid(path, None, problems, options, t0)
    lines = tuple(_bound(f"{path}: warning: {w}") for w in getattr(spec, "warnings", ()))
    if options.command == "validate":
        return SpecOutcome(path, spec.name, "ok", lines, seconds=time.perf_counter() - t0)
    bad_name = _name_problem(path, spec.name, Path(options.out_dir))
    if bad_name is not None:
        return _invalid(path, spec.name, lines + (bad_name,), options, t0, inputs=_inputs(spec))
    return spec, lines


def _finish(path: str, spec, options: SpecOptions, result: SystemResult | None, state: str, lines: tuple[str, ...],
            t0: float) -> SpecOutcome:
    """Serialise and write a computed spec (or say it is invalid when running found an input problem)."""
    out = Path(options.out_dir)
    if result is None:  # an input problem only found while running
        return _invalid(path, spec.name, lines, options, t0, clean=_runs_under(spec, options.command),
                        inputs=_inputs(spec))
    shown = _reported(path, options)
    if shown != path and result.report.get("spec") == path:
        result = replace(result, report={**result.report, "spec": shown})
    try:
        rows, texts = serialise(result, spec.name, out, options.formats, state)
    except Exception as exc:  # not writable as strict JSON/CSV (a non-finite number): this spec fails
        msg = error_text(exc)
        lines = lines + (Problem(path, "", f"failed while writing its report: {msg}{_debug_tail(options)}").line(),)
        state = "failed"
        failed = SystemResult(_failed_report(shown, spec.name, spec.system, f"cannot write the report: {msg}"))
        rows, texts = serialise(failed, spec.name, out, options.formats, state)
    return write(path, spec, options, rows, texts, state, lines, t0)


def _runs_under(spec, command: str) -> bool:
    """Whether ``command`` runs ``spec``'s system (else the spec was given to the wrong command)."""
    from graspcli.systems.dispatch import COMMANDS

    return command in COMMANDS.get(spec.system, (command,))


def _compute(path: str, spec, options: SpecOptions, evaluations: list | None,
             lines: tuple[str, ...]) -> tuple[SystemResult | None, str, tuple[str, ...]]:
    """(result, state, lines): the system's result, or a failed report; None when the spec turns out invalid."""
    try:
        extra = {"evaluations": evaluations} if evaluations is not None else {}
        result: SystemResult | Exception = systems.run(spec, command=options.command, seed=options.seed, **extra)
    except Exception as exc:
        result = exc
    return _computed(path, spec, options, result, lines)


def _computed(path: str, spec, options: SpecOptions, result: SystemResult | Exception,
              lines: tuple[str, ...]) -> tuple[SystemResult | None, str, tuple[str, ...]]:
    """(result, state, lines) of what the system gave: its result, or the exception it raised."""
    if isinstance(result, SystemResult):
        return result, "ok", lines
    if isinstance(result, SpecError):  # an input problem only found while running
        return None, "invalid", lines + tuple(_bound(p.line()) for p in result.with_path(path).problems)
    # a bug or an unexpected library failure: this spec fails, the batch goes on
    tail = ("\n" + "".join(traceback.format_exception(result)).rstrip()) if options.debug else ""
    lines = lines + (Problem(path, "", f"failed while running: {error_text(result)}{tail}").line(),)
    return SystemResult(_failed_report(path, spec.name, spec.system, error_text(result))), "failed", lines


def write(path: str, spec, options: SpecOptions, rows: tuple[dict, ...], texts: list[tuple[Path, str]], state: str,
          lines: tuple[str, ...], t0: float) -> SpecOutcome:
    """Write a spec's serialised outputs and its run record; remove what an earlier run wrote that this one does not.

    An output that would replace one of the spec's own inputs (a posture
    table named ``NAME.synergies.csv`` in ``-o``, a spec file named
    ``NAME.profile.yaml``, a run table such as ``summary.csv``) makes the spec
    invalid, before anything is removed or written (:func:`input_clashes`).
    What the last run wrote for this spec and this run does not write (the
    report of the other ``--format``, a Parquet side table, a profile or a
    workspace table it no longer has) would pass for this run's: it is
    removed first (:func:`_remove_earlier`), before anything of this run is
    written. The reports are written after the side tables and the profile,
    and the run record last. A write that fails (no space, file too large,
    read-only) fails this spec only: every output of this run's names is
    removed (what this run wrote of them, and an earlier run's file a name
    still holds), then a failed report is written where there is room for
    one; no report of this spec says ``ok`` beside its failed summary row.
    """
    out = Path(options.out_dir)
    record = out / f"{spec.name}.run.json"
    report = out / f"{spec.name}.report.json"  # written whatever the --format when writing fails
    outputs = [f for f, _ in texts] + [record] + ([] if report in (f for f, _ in texts) else [report])
    clashes, in_tables = input_clashes(path, spec, options, outputs)
    if clashes:  # an input problem: nothing of this spec is written or removed
        return SpecOutcome(path, spec.name, "invalid", lines + clashes, seconds=time.perf_counter() - t0,
                           inputs_in_tables=in_tables)
    _remove_earlier(path, spec.name, out, {f.name for f, _ in texts} | {record.name}, _inputs(spec))
    files = [str(f) for f, _ in texts]  # in serialise's order, the report first, whatever the order of the writes
    write_target = record
    try:
        for f, text in sorted(texts, key=_write_rank):  # side tables and profile, then the reports
            write_target = f
            _write(f, text)
        write_target = record
        outputs = [os.path.basename(f) for f in files] + [record.name]
        _write(write_target, dumps_json({**_run_record(spec, options, time.perf_counter() - t0, outputs),
                                         **record_tables(rows, options.formats)}))
        files.append(str(write_target))
    except Exception as exc:  # no space, file too large, read-only, ...: this spec fails, the rest go on
        msg = error_text(exc)
        lines = lines + (Problem(path, "", f"failed while writing {write_target.name}: {msg}").line(),)
        failed = _failed_report(_reported(path, options), spec.name, spec.system, f"cannot write {write_target.name}: {msg}")
        rows = tuple(summary_rows(failed))
        state = "failed"
        # none of this run's outputs may pass for the failed spec's (an ok report beside its failed row): removing
        # them frees space and needs none; an earlier run's file under one of these names goes too (it is not
        # this run's). Never an input (input_clashes found none; this looks again, on this rare path, for a
        # symlink elsewhere to a file of the output folder, which it does not look for).
        spared = _file_ids(_inputs(spec))
        for f in [f for f, _ in texts] + [report]:
            if _identity(f) not in spared:
                _discard(f)
        files = []
        try:  # a failed report where there is room for one, else no report at all
            if _identity(report) not in spared:
                _write(report, dumps_json(failed))
                files.append(str(report))
        except Exception:
            pass
    return SpecOutcome(path, spec.name, state, lines, rows, tuple(files), time.perf_counter() - t0)


def _write_rank(item: tuple[Path, str]) -> int:
    """A file's place in a spec's writes: side tables and the profile, then the CSV report, then the JSON report."""
    name = item[0].name
    return 2 if name.endswith(".report.json") else 1 if name.endswith(".report.csv") else 0


def _discard(f: Path) -> None:
    """Remove output ``f`` if it is there (what cannot be removed stays: a read-only folder)."""
    try:
        if os.path.lexists(f):
            os.unlink(f)
    except OSError:
        pass


def _inputs(spec) -> tuple[str, ...]:
    """Every file the spec's load read: the spec file, then each file it recorded the digest of.

    Meshes (collision meshes too), hand files, their URDFs and posture tables:
    ``spec.source.files``, the files the run record lists under ``files``.
    """
    return (spec.source.path, *(p for p, _ in spec.source.files))


def _identity(path) -> tuple[int, int] | None:
    """``(st_dev, st_ino)`` of the file or folder at ``path``, symlinks followed: its identity (None: none there)."""
    try:
        st = os.stat(path)
    except (OSError, ValueError):
        return None
    return (st.st_dev, st.st_ino) if st.st_ino else None  # 0: a file system without inode numbers


def _file_ids(paths) -> dict[tuple[int, int], str]:
    """Identity → path of each of ``paths`` that exists (:func:`_identity`)."""
    ids: dict[tuple[int, int], str] = {}
    for p in paths:
        key = _identity(p)
        if key is not None:
            ids.setdefault(key, os.fspath(p))
    return ids


_FOLDERS: dict[tuple[str, str], tuple[int, int] | None] = {}  # (run, folder as named) → its identity
_FOLDERS_KEPT = 4096  # folders remembered (a process serving many runs forgets them all beyond this)


def _folder_identity(folder: str, run: str) -> tuple[int, int] | None:
    """:func:`_identity` of ``folder``, once per run and process: a batch's specs share a few folders."""
    key = (run, folder)
    if key not in _FOLDERS:
        if len(_FOLDERS) >= _FOLDERS_KEPT:
            _FOLDERS.clear()
        _FOLDERS[key] = _identity(folder or ".")
    return _FOLDERS[key]


def input_clashes(path: str, spec, options: SpecOptions,
                  outputs: list[Path]) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """(lines, run tables): one line per output of this spec that is one of its inputs, and the run tables among them.

    An output is a spec's input when both name one file: compared by
    identity (device and inode, symlinks followed), so ``./x`` and ``x``, a
    symlink and its target, a hard link are all one file. Writing the
    output would replace the input (the posture table a kinematics spec
    reads, named ``NAME.synergies.csv`` in ``-o``), and a later run would
    remove it as a stale output. ``outputs`` are this spec's files
    (``NAME.report.json``, ..., ``NAME.run.json``); the run's tables in the
    output folder (``options.folder.tables``, which the batch replaces or
    removes as it ends) count too: those an input is go in the second
    element, for the batch to leave as they are (a spec run without a batch,
    ``options.folder`` None, writes no run table).

    Cheap when nothing clashes: in a batch, no system call at all unless one
    of the inputs lies in the output folder (its folder is the output
    folder, by identity; each folder is looked at once per run and process);
    an input elsewhere that is a symlink to a file in the output folder is
    not looked for. Then one ``stat`` per output, and one per input when an
    output or a run table exists (an output that does not exist yet is no
    input).
    """
    inputs = _inputs(spec)
    folder = options.folder
    if folder is not None and folder.identity is not None and not any(
            _folder_identity(os.path.dirname(p), folder.run) == folder.identity for p in inputs):
        return (), ()
    written = _file_ids(outputs)
    out = os.fspath(options.out_dir)
    tables = {} if folder is None else {(dev, ino): os.path.join(out, name) for dev, ino, name in folder.tables}
    if not written and not tables:
        return (), ()
    ids = _file_ids(inputs)
    lines, in_tables = [], []
    for key, target in written.items():
        if key in ids:
            shown = os.path.join(out, os.path.basename(target))
            lines.append(_clash_line(path, spec, key, ids[key], f"output {shown_path(shown)}",
                                     "write to another folder (-o DIR) or rename the spec"))
    for key, table in tables.items():
        if key in ids and key not in written:
            in_tables.append(os.path.basename(table))
            lines.append(_clash_line(path, spec, key, ids[key], f"the run's table {shown_path(table)}",
                                     "write to another folder (-o DIR) or move the input"))
    return tuple(lines), tuple(in_tables)


def _clash_line(path: str, spec, key: tuple[int, int], given: str, what: str, fix: str) -> str:
    """``PATH: field: OUTPUT would overwrite this input; FIX``, located at the spec's field naming the input."""
    if given == spec.source.path:
        return _bound(Problem(path, "", f"{what} would overwrite this spec; {fix}").line())
    field = _field_naming(spec, path, key)
    if field is None:  # read through another file the spec names (a hand's URDF or meshes)
        return _bound(Problem(path, "", f"{what} would overwrite {shown_path(given)}, one of its inputs; {fix}").line())
    return _bound(Problem(path, field, f"{what} would overwrite this input; {fix}").line())


def _field_naming(spec, path: str, key: tuple[int, int]) -> str | None:
    """The field path (``synergies.postures``, ``contacts[2].mesh``) of the spec's file name that is file ``key``."""
    base = Path(path).parent

    def leaves(node, where: str):
        if isinstance(node, dict):
            for k, v in node.items():
                yield from leaves(v, f"{where}.{k}" if where else str(k))
        elif isinstance(node, (list, tuple)):
            for i, v in enumerate(node):
                yield from leaves(v, f"{where}[{i}]")
        elif isinstance(node, str) and node:
            yield where, node

    for where, value in leaves(spec.source.raw, ""):
        if key in _file_ids([os.path.normpath(base / value)]):
            return where
    return None


def _remove_earlier(path: str, name: str, out: Path, writes: set[str], inputs: tuple[str, ...] = ()) -> list[str]:
    """Remove what the last run wrote for spec ``path`` as ``name`` that this run will not write; the names removed.

    Only files graspcli wrote for this very spec go (:func:`~graspcli.report.resume.remove_stale`: the
    run record ``NAME.run.json`` must name this spec path; the files it lists, and ``NAME.report.json``,
    ``NAME.report.csv`` and the other names of ``OUTPUT_SUFFIXES``), never one this run writes
    (``writes``: replaced whole, as every file is) nor one of the spec's ``inputs``. Done before this run
    writes anything, so that a kill between two writes never leaves an earlier file beside a newer one;
    until this run's record replaces it, the earlier record then lists a file that is gone, and
    ``--resume`` runs the spec again.
    """
    try:
        previous = run_record(out, name)  # what the last run wrote for this spec
        if previous is None:
            return []
        return remove_stale(path, name, out, previous, keep=frozenset(writes), inputs=inputs)
    except Exception:  # cleaning up is a courtesy: it never changes the spec's outcome
        return []


def _write(path: Path, text: str) -> None:
    graspcli.report.write_atomic(path, text)  # looked up at call time: tests replace it to simulate a full disk


def serialise(result: SystemResult, name: str, out: Path, formats: tuple[str, ...],
              state: str) -> tuple[tuple[dict, ...], list[tuple[Path, str]]]:
    """The summary rows and every output file's text, all serialised before anything is written.

    ``NAME.report.json`` (with ``json`` in ``formats``, or when failed),
    ``NAME.report.csv`` (``csv``), ``NAME.<suffix>.csv`` per side table and
    ``NAME.profile.yaml`` for a hand's profile.

    Raises ValueError (strict JSON refuses NaN and infinities) or whatever a
    serialiser raises: then nothing of this report has touched the disk.
    """
    report = with_units(result.report)
    written = dumps_canonical(report)  # the report's text and the rounded copy the tables read, in one pass
    # summary.csv rows, carrying the spec's rows of the run's other tables
    if written is None:  # not writable as it is: the general path says what is wrong, in its order
        report_text, rows = None, run_rows(report)
    else:
        report_text, rows = written[0], run_rows(report, written[1])
    # The parent streams these rows into summary.csv: they must serialise here. A summary cell is a
    # value of the report written as the report writes it, so a report the one pass wrote has cells
    # that serialise: their text is then only made for NAME.report.csv.
    row_text = write_csv(rows) if written is None or "csv" in formats else None
    texts: list[tuple[Path, str]] = []
    if "json" in formats or state == "failed":
        texts.append((out / f"{name}.report.json", report_text if report_text is not None else dumps_json(report)))
    if "csv" in formats:
        texts.append((out / f"{name}.report.csv", row_text))  # made above: "csv" is in formats
    for suffix, table in result.tables.items():  # e.g. a cable workspace scan: NAME.workspace.csv
        texts.append((out / f"{name}.{suffix}.csv", _table_text(table)))
        if "parquet" in formats:
            texts.append((out / f"{name}.{suffix}.parquet", table_bytes(table.columns, table.rows)))
    if result.profile is not None:
        texts.append((out / f"{name}.profile.yaml", dumps_profile(result.profile)))
    return rows, texts


def _table_text(table: Table) -> str:
    return write_csv(list(table.rows), table.columns)


@dataclass(frozen=True)
class ChunkOutcome:
    """One candidate chunk of a sampled spec: its evaluation, or why there is none."""

    state: str  # ok | invalid | failed
    lines: tuple[str, ...] = ()
    evaluation: object = None
    warnings: tuple[str, ...] = ()


def process_specs(paths: list[str], options: SpecOptions) -> list[SpecOutcome]:
    """Several whole specs in one task, computed together (:func:`graspcli.systems.run_many`).

    Each spec is loaded, computed and written as by :func:`process_spec`, but
    the specs that load are computed in one :func:`~graspcli.systems.run_many`
    call, so that a system with a batched path hands its kernels the whole
    stack. Each spec's outcome is its own and the same as
    :func:`process_spec`'s: ``run_many`` gives each spec its own result or
    error, and when the batched call raises warnings (which could not be told
    apart per spec) the specs are computed again one by one. Never raises (but
    for KeyboardInterrupt and SystemExit).
    """
    if options.command == "validate" or len(paths) < 2:
        return [process_spec(p, options) for p in paths]
    outcomes: list[SpecOutcome | None] = [None] * len(paths)
    ready: list[tuple[int, object, tuple[str, ...], float, list[str]]] = []  # (index, spec, lines, seconds, warnings)
    for i, path in enumerate(paths):
        t0 = time.perf_counter()
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                prepared = _prepare(path, options, t0)
            except Exception as exc:  # a last resort, as in process_spec
                prepared = SpecOutcome(path, None, "failed",
                                       (Problem(path, "", f"failed: {error_text(exc)}{_debug_tail(options)}").line(),),
                                       seconds=time.perf_counter() - t0)
        if isinstance(prepared, SpecOutcome):
            outcomes[i] = _with_warnings(prepared, warning_texts(caught))
        else:
            ready.append((i, prepared[0], prepared[1], time.perf_counter() - t0, warning_texts(caught)))
    computed = _compute_many(paths, ready, options)
    share = computed.pop() / max(1, len(ready))  # the batched call's seconds, in equal parts
    for (i, spec, _, seconds, texts), (result, state, lines, extra_seconds, more) in zip(ready, computed):
        path = paths[i]
        t0 = time.perf_counter() - seconds - share - extra_seconds
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                outcome = _finish(path, spec, options, result, state, lines, t0)
            except Exception as exc:
                outcome = SpecOutcome(path, spec.name, "failed",
                                      (Problem(path, "", f"failed: {error_text(exc)}{_debug_tail(options)}").line(),),
                                      seconds=time.perf_counter() - t0)
        outcomes[i] = _with_warnings(outcome, texts + more + warning_texts(caught))
    return outcomes  # type: ignore[return-value]  # every slot is filled above


def _compute_many(paths: list[str], ready: list, options: SpecOptions) -> list:
    """Per ready spec (result, state, lines, own seconds, warnings), then the batched call's seconds last."""
    if not ready:  # nothing loaded: the numerical core is not even imported
        return [0.0]
    specs = [r[1] for r in ready]
    t0 = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        results = systems.run_many(specs, command=options.command, seeds=[options.seed] * len(specs))
    batch_seconds = time.perf_counter() - t0
    out: list = []
    if not caught:
        for (i, spec, lines, _, _), res in zip(ready, results):
            out.append((*_computed(paths[i], spec, options, res, lines), 0.0, []))
        return out + [batch_seconds]
    for i, spec, lines, _, _ in ready:  # warnings cannot be told apart per spec: each spec alone, as process_spec
        t1 = time.perf_counter()
        with warnings.catch_warnings(record=True) as own:
            warnings.simplefilter("always")
            res = _compute(paths[i], spec, options, None, lines)
        out.append((*res, time.perf_counter() - t1, warning_texts(own)))
    return out + [batch_seconds]


def process_chunk(path: str, options: SpecOptions, lo: int, hi: int) -> ChunkOutcome:
    """Evaluate candidates lo ≤ i < hi of a sampled spec (a task of a split run).

    Never raises: a chunk that cannot be evaluated says so, and the spec is
    then run unsplit, so that its outcome is the one of a run without chunks.
    """
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            out = _process_chunk(path, options, lo, hi)
        except Exception as exc:
            out = ChunkOutcome("failed", (error_text(exc),))
    return replace(out, warnings=tuple(warning_texts(caught)))


def load_core() -> None:
    """Import the systems and the numerical core now, not on the first spec.

    :func:`process_spec` loads them on first use (so ``--help``, ``validate``
    and ``merge`` start without them); a pool worker's initializer calls this
    while the parent is still reading the batch.
    """
    from graspcli.systems import dispatch

    dispatch.load_all()


def _process_chunk(path: str, options: SpecOptions, lo: int, hi: int) -> ChunkOutcome:
    spec, problems = load(path)
    if spec is None:
        return ChunkOutcome("invalid", problems)
    if getattr(spec, "sampling", None) is None:
        return ChunkOutcome("failed", (Problem(path, "", "not a sampled spec: cannot be split into candidate chunks").line(),))
    try:
        from graspcli.systems.sampled import evaluate_chunk  # the numerical core, on first use (start-up time)

        return ChunkOutcome("ok", (), evaluate_chunk(spec, lo, hi, seed=options.seed))
    except Exception as exc:  # reported by the unsplit rerun that follows
        return ChunkOutcome("failed", (error_text(exc),))


def reuse(path: str, options: SpecOptions) -> SpecOutcome | None:
    """The outcome of a previous run's result for this spec, when its inputs are unchanged (``--resume``), else None."""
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




def peek_unit(path: str, keep: bool = False) -> tuple[str | None, int]:
    """(report name, sampling candidates) read cheaply from the YAML, unvalidated.

    The parent of a batch reads every spec this way before any work starts:
    a text of the common shape through the subset reader, any other through
    libyaml's node tree, constructing only the two scalars (a full load was
    measured at ~1 ms per small spec, serial). The worker validates the whole
    spec. With ``keep``, a document read whole is kept for this process's
    load of the same bytes (:func:`graspcli.spec.yamlio.peek_scalars`).
    """
    try:
        top = peek_scalars(path, ("name",), ("sampling", "candidates"), keep=keep)
    except SpecError:
        return None, 0
    if top is None:
        return None, 0
    name = top.get(("name",))
    name = name if isinstance(name, str) and name else Path(path).stem
    cand = 0
    if top.get(("sampling",)) is not None:
        c = top.get(("sampling", "candidates"), 1000)  # the schema's default
        cand = c if isinstance(c, int) and not isinstance(c, bool) and c > 0 else 0
    return name, cand


def forget_peeks() -> None:
    """Drop what :func:`peek_unit` kept for loads that did not happen (resumed, rejected or interrupted specs)."""
    drop_kept()


def spec_name(path: str) -> str | None:
    """The report name a spec will use, read cheaply (None if unreadable)."""
    return peek_unit(path)[0]
