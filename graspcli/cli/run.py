"""The runs commands share: a batch of specs (:func:`drive`) and the pictures of reports (:func:`run_render`).

Each command module (``analyze``, ``optimize``, ``kinematics``, ``validate``,
``render``) parses its options (:mod:`graspcli.cli.options`) and forwards to
one of these; they print one line per problem to stderr and return the exit
status.
"""
from __future__ import annotations

import json
import os
import signal
import sys
import tempfile
import threading
from pathlib import Path

import typer

from graspcli.cli.inputs import STDIN as STDIN_ARG
from graspcli.cli.inputs import SpecArgs, expand_specs
from graspcli.cli.options import DEFAULT_OUT, STDOUT, Engine
from graspcli.errors import GraspcliError, RunError, shown_path
from graspcli.streams import StdoutGone, stdout_closed, write_stdout

# The batch driver (numpy, the pipeline, the spec schemas) and the renderer are
# imported inside the two runs below, not here: every command module imports
# this one, and ``graspcli --help`` or a usage error must not pay for them.


class Interrupted(KeyboardInterrupt):
    """SIGTERM, raised in the main thread so that it unwinds like Ctrl-C (SIGINT)."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


def _stop_guard(command: str, n_done, again: str):
    """The :class:`~graspcli.cli.stopguard.StopGuard` of a run: a stop signal that a compiled computation keeps
    from its handler for STOP_GRACE_SECONDS ends the process with the run's one line and 128 + the signal."""
    from graspcli.cli.stopguard import StopGuard
    from graspcli.tol import STOP_GRACE_SECONDS

    def stuck(signum: int) -> None:
        line = (f"graspcli {command}: interrupted by {signal.Signals(signum).name} after {n_done()}, in a computation "
                f"that cannot stop midway: stopped without it {STOP_GRACE_SECONDS:g} s later; every file written "
                f"is complete;{again}").rstrip(";")
        try:  # not print(): the main thread may hold stderr's lock
            os.write(2, (line + "\n").encode("utf-8", "replace"))
        except OSError:
            pass
        os._exit(128 + int(signum))

    return StopGuard(STOP_GRACE_SECONDS, stuck)


def _stop_handlers(guard) -> dict:
    """Install SIGINT's and SIGTERM's handlers of a run (each tells ``guard`` it ran); the previous ones.

    An ignored SIGINT (a background job's) stays ignored."""

    def on_stop(signum: int, frame) -> None:
        guard.handled()
        if signum == signal.SIGINT:
            raise KeyboardInterrupt
        raise Interrupted(signum)

    stops = [signal.SIGTERM] + ([] if signal.getsignal(signal.SIGINT) is signal.SIG_IGN else [signal.SIGINT])
    return {sig: signal.signal(sig, on_stop) for sig in stops}


class StdoutClosed(Interrupted):
    """stdout cannot take ``-o -``'s reports: the run stops, and says so.

    ``gone`` (:class:`~graspcli.streams.StdoutGone`) says why: a reader that went away stops it as SIGPIPE would
    stop a writer (exit 141); any other write error (no space, ``> /dev/full``) is a failure (exit 1).
    """

    def __init__(self, gone: StdoutGone) -> None:
        super().__init__(signal.SIGPIPE)
        self.gone = gone


def _err(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


def drive(command: str, specs: list[Path], *, out: Path, jobs: int, seed: int | None, quiet: bool,
          debug: bool, formats: tuple[str, ...] = ("json",), shard: str | None = None, resume: bool = False,
          engine: Engine = Engine.local, scheduler: str | None = None, chunk: int | None = None,
          render: bool = False, stdout: bool = False) -> int:
    """Run a batch, print one line per problem to stderr, return the exit status.

    ``specs`` are files, folders or ``-`` (:mod:`graspcli.cli.inputs`). With
    ``stdout`` (or ``out`` being ``-``) each report goes to stdout as one JSON
    line, in input order, instead of into a folder; the exit status is the
    same as with files. Before any spec is read: the output folder, the
    extras the options need and the scheduler are checked
    (:mod:`graspcli.batch.preflight`), and the folder's lock is taken
    (:mod:`graspcli.batch.lock`); each problem is one line and exit 2. SIGINT
    and SIGTERM stop the workers, keep every file already written, print one
    line and exit 128 + the signal (130, 143); ``--resume`` then does exactly
    the rest.
    """
    if stdout and out not in (STDOUT, DEFAULT_OUT):
        raise typer.BadParameter(f"--stdout writes the reports to stdout, -o {out} into a folder: give one of them",
                                 param_hint="--stdout")
    to_stdout = command != "validate" and (stdout or out == STDOUT)
    if to_stdout:
        fmt = f"--format {'parquet' if 'parquet' in formats else 'both' if 'json' in formats else 'csv'}"
        for given, what in ((resume, "--resume"), (render, "--render"), ("csv" in formats or "parquet" in formats, fmt)):
            if given:
                raise typer.BadParameter(f"{what} needs an output folder; -o - (--stdout) writes JSON lines only",
                                         param_hint="-o/--out")
    with expand_specs(specs, f"graspcli {command}", command if command != "validate" else None,
                      out=None if command == "validate" or to_stdout else out) as args:
        for line in args.problems:
            _err(line)
        if not quiet:
            for line in args.notes:
                _err(line)
        if not args.paths:
            return 2 if args.problems else 0
        if not to_stdout:
            code = _drive(command, args, out=out, jobs=jobs, seed=seed, quiet=quiet, debug=debug, formats=formats,
                          shard=shard, resume=resume, engine=engine, scheduler=scheduler, chunk=chunk, render=render)
        else:  # the reports are written as into a folder, a private one, and each line is its file read back
            with tempfile.TemporaryDirectory(prefix="graspcli-stdout-") as tmp:
                code = _drive(command, args, out=Path(tmp), jobs=jobs, seed=seed, quiet=quiet, debug=debug,
                              formats=("json",), shard=shard, engine=engine, scheduler=scheduler, chunk=chunk,
                              json_lines=True)
    return max(code, 2 if args.problems else 0)


def report_line(text: str) -> str:
    """A report's JSON text as one line: the same keys and numbers, sorted, strict."""
    return json.dumps(json.loads(text), sort_keys=True, separators=(",", ":"), allow_nan=False, ensure_ascii=False)


class _InOrder:
    """Reports' JSON lines to stdout in input order, whatever order the workers finish in (a reorder buffer)."""

    def __init__(self, specs: list[str], shard) -> None:
        owned = [p for i, p in enumerate(specs) if shard is None or shard.owns(i)]
        self._slots: dict[str, list[int]] = {}
        for pos, path in enumerate(owned):
            self._slots.setdefault(path, []).append(pos)
        self._pending: list[list[str] | None] = [None] * len(owned)
        self._next = 0

    def put(self, path: str, lines: list[str]) -> None:
        """The lines of the outcome of ``path``; every line whose predecessors are in is written."""
        slots = self._slots.get(path)
        if not slots:  # not a spec of the batch as given: nothing to wait for
            self._write(lines)
            return
        self._pending[slots.pop(0)] = lines
        while self._next < len(self._pending) and self._pending[self._next] is not None:
            self._write(self._pending[self._next])
            self._pending[self._next] = []
            self._next += 1

    def flush(self) -> None:
        """Write what is still held (outcomes after a spec that never finished), in input order."""
        for pos in range(self._next, len(self._pending)):
            if self._pending[pos]:
                self._write(self._pending[pos])
            self._pending[pos] = []
        self._next = len(self._pending)

    @staticmethod
    def _write(lines: list[str]) -> None:
        try:
            write_stdout("".join(line + "\n" for line in lines))
        except StdoutGone as exc:
            raise StdoutClosed(exc) from None


def _drive(command: str, args: SpecArgs, *, out: Path, jobs: int, seed: int | None, quiet: bool, debug: bool,
           formats: tuple[str, ...], shard: str | None, engine: Engine, scheduler: str | None, chunk: int | None,
           resume: bool = False, render: bool = False, json_lines: bool = False) -> int:
    from graspcli.batch import RunOptions, run_batch
    from graspcli.batch.preflight import check_run
    from graspcli.batch.progress import progress_for
    from graspcli.batch.units import parse_shard

    try:
        shard_ = parse_shard(shard) if shard is not None else None
    except ValueError as exc:
        raise typer.BadParameter(str(exc), param_hint="--shard") from None
    if scheduler and engine is not Engine.dask:
        raise typer.BadParameter("--scheduler needs --engine dask", param_hint="--scheduler")
    writes = command != "validate"
    problems = check_run(out=out if writes else None, engine=engine.value, scheduler=scheduler, render=render)
    if json_lines and stdout_closed():
        problems.append(f"graspcli {command}: -o -: stdout is closed: nothing could receive the reports")
    for line in problems:
        _err(line)
    if problems:
        return 2
    stdin = args.stdin_path

    def shown(text: str) -> str:  # the spec read from stdin is "-" to the user, not its temporary file
        if not stdin:
            return text
        text = text.replace(stdin, STDIN_ARG)
        folder = os.path.dirname(stdin) + os.sep
        if folder in text:  # a relative file path of the stdin spec, taken from its private folder
            text = text.replace(folder, "") + " (a spec on stdin names its files by absolute paths)"
        return text

    options = RunOptions(command=command, out_dir=out, jobs=jobs, seed=seed, formats=formats, debug=debug,
                         shard=shard_, resume=resume, engine=engine.value, scheduler=scheduler,
                         chunk_candidates=chunk, stdin=stdin)
    specs = list(args.paths)
    total = len(specs) if shard_ is None else sum(1 for i in range(len(specs)) if shard_.owns(i))
    lines_out = _InOrder(specs, shard_)
    done = 0
    main = threading.current_thread() is threading.main_thread()

    def n_done() -> str:
        return f"{done} of {total} spec{'s' if total != 1 else ''}"

    again = " rerun with --resume to do the rest" if writes and not json_lines else ""
    guard = _stop_guard(command, n_done, again) if main else None
    previous = _stop_handlers(guard) if main else None
    try:
        with progress_for(total, f"graspcli {command}", quiet=quiet) as prog:

            def report(o) -> None:
                nonlocal done
                done += 1
                for line in o.lines:
                    if quiet and ": warning: " in line:
                        continue
                    prog.line(shown(line))
                if json_lines:  # (the report of a spec on stdin names it "-": RunOptions.stdin)
                    lines_out.put(o.path, [report_line(Path(f).read_text(encoding="utf-8"))
                                           for f in o.files if f.endswith(".report.json")])
                if o.state == "ok":
                    where = " -> stdout" if json_lines else (f" -> {shown_path(o.files[0])}" if o.files else "")
                    prog.ok(f"{shown_path(shown(o.path))}: {'reused' if o.reused else 'ok'}{where}")
                prog.advance(o.state)

            result = run_batch(specs, options, on_outcome=report, compile_notice=None if quiet else prog.line,
                               serial_stop=guard)
    except RunError as exc:
        for line in exc.lines:
            _err(shown(line))
        return 2
    except KeyboardInterrupt as exc:
        signum = getattr(exc, "signum", signal.SIGINT)
        n = n_done()
        if isinstance(exc, StdoutClosed):
            if not exc.gone.broken:
                _err(f"graspcli {command}: cannot write to stdout ({exc.gone}) after {n}; the rest were not run")
                return 1
            _err(f"graspcli {command}: stdout was closed by its reader after {n}; the rest were not run")
        else:
            _err(f"graspcli {command}: interrupted by {signal.Signals(signum).name} after {n}; "
                 f"every file written is complete;{again}".rstrip(";"))
        return 128 + int(signum)
    finally:
        lines_out.flush()  # what an interrupted run finished, in input order
        if main:
            for sig, handler in previous.items():
                signal.signal(sig, handler)
    for line in result.problems:
        _err(shown(line))
    if not quiet:
        c = result.counts()
        n = len(result.outcomes)
        reused = sum(o.reused for o in result.outcomes)
        tail = f"; summary in {result.summary}" if result.summary and not json_lines else ""
        extra = f" ({reused} reused)" if reused else ""
        where = f" (shard {shard_})" if shard_ else ""
        _err(f"graspcli {command}{where}: {n} spec{'s' if n != 1 else ''}: {c['ok']} ok{extra}, {c['invalid']} invalid, "
             f"{c['failed']} failed{tail}")
    if render:
        return max(result.exit_code, _render_after(result, out, jobs=jobs, quiet=quiet, debug=debug, formats=formats))
    return result.exit_code


def _render_after(result, out: Path, *, jobs: int, quiet: bool, debug: bool, formats: tuple[str, ...]) -> int:
    """``--render``: draw the reports this run wrote (or reused) and the folder's page."""
    reports = [Path(f) for o in result.outcomes for f in o.files if f.endswith(".report.json")]
    if not reports:
        if "json" not in formats:
            print("graspcli: --render draws from JSON reports; use --format json or both", file=sys.stderr)
        return 0
    return run_render(reports, jobs=jobs, quiet=quiet, debug=debug)


def copy_reports(reports: list[Path], out: Path) -> list[Path]:
    """Copy each report and the files written beside it for the same name (``NAME.*``) into ``out``.

    The side tables (``NAME.workspace.csv``, ``NAME.rolling.csv``, ...) go
    along because pictures draw them; a report already in ``out`` stays.
    """
    import shutil

    from graspcli.render.scene import report_stem

    out.mkdir(parents=True, exist_ok=True)
    copied = []
    for r in reports:
        name = report_stem(r)  # a report under another name too: its own files, never the folder's hidden ones
        if r.parent.resolve() != out.resolve():
            for f in sorted(r.parent.glob(f"{name}.*")):
                if f.is_file() and f.name[len(name) + 1:].count(".") <= 1 and not f.name.endswith(".png"):
                    shutil.copy2(f, out / f.name)
        copied.append(out / r.name)
    return copied


def run_render(paths: list[Path], *, jobs: int = 1, max_grasps: int = 12, quiet: bool = False, debug: bool = False,
               label: str = "graspcli render", out: Path | None = None) -> int:
    """Render, print one line per report (problems always, the rest unless quiet), return the exit status.

    With ``out``, the reports are first copied there (:func:`copy_reports`) and drawn in ``out``.
    """
    from graspcli.batch.preflight import check_extra
    from graspcli.batch.progress import progress_for
    from graspcli.render import RenderOptions, render_paths
    from graspcli.render.pipeline import collect

    missing = check_extra("render", label)
    for line in missing:
        print(line, file=sys.stderr, flush=True)
    if missing:
        return 2
    if out is not None:
        from graspcli.batch.lock import output_lock

        found, _, bad = collect(paths)
        for o in bad:
            for line in o.lines:
                print(line, file=sys.stderr, flush=True)
        if not found:
            return 2
        try:
            with output_lock(out):  # a run writing into -o would have its reports replaced by these copies
                try:
                    paths = copy_reports(found, out)
                except OSError as exc:
                    print(f"{label}: {out}: cannot copy the reports there: {exc.strerror or exc}", file=sys.stderr,
                          flush=True)
                    return 2
                code = run_render(paths, jobs=jobs, max_grasps=max_grasps, quiet=quiet, debug=debug, label=label)
        except RunError as exc:
            for line in exc.lines:
                print(line, file=sys.stderr, flush=True)
            return 2
        return max(2, code) if bad else code
    options = RenderOptions(max_grasps=max_grasps, debug=debug, jobs=jobs)
    reports, _, bad = collect(paths)
    with progress_for(len(reports) + len(bad), label, quiet=quiet) as prog:

        def report(o) -> None:
            for line in o.lines:
                if not (quiet and ": note: " in line):
                    prog.line(line)
            if o.state == "ok" and o.files:
                prog.ok(f"{o.path}: {', '.join(Path(f).name for f in o.files)}")
            prog.advance(o.state)

        try:
            result = render_paths(paths, options, on_outcome=report)
        except GraspcliError as exc:
            prog.line(f"{label}: {exc}")
            return 1
        if not quiet:
            n = len(result.outcomes)
            bad = sum(o.state != "ok" for o in result.outcomes)
            pages = f"; pages: {', '.join(result.indexes)}" if result.indexes else ""
            prog.line(f"{label}: {n} report{'s' if n != 1 else ''}, {bad} not drawn{pages}")
    return result.exit_code
