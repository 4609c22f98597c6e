"""The runs commands share: a batch of specs (:func:`drive`) and the pictures of reports (:func:`run_render`).

Each command module (``analyze``, ``optimize``, ``kinematics``, ``validate``,
``render``) parses its options (:mod:`graspcli.cli.options`) and forwards to
one of these; they print one line per problem to stderr and return the exit
status.
"""
from __future__ import annotations

import signal
import sys
import threading
from pathlib import Path

import typer

from graspcli.cli.options import Engine
from graspcli.errors import GraspcliError, RunError

# The batch driver (numpy, the pipeline, the spec schemas) and the renderer are
# imported inside the two runs below, not here: every command module imports
# this one, and ``graspcli --help`` or a usage error must not pay for them.


class Interrupted(KeyboardInterrupt):
    """SIGTERM, raised in the main thread so that it unwinds like Ctrl-C (SIGINT)."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


def _raise_interrupted(signum: int, frame) -> None:
    raise Interrupted(signum)


def _err(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


def drive(command: str, specs: list[Path], *, out: Path, jobs: int, seed: int | None, quiet: bool,
          debug: bool, formats: tuple[str, ...] = ("json",), shard: str | None = None, resume: bool = False,
          engine: Engine = Engine.local, scheduler: str | None = None, chunk: int | None = None,
          render: bool = False) -> int:
    """Run a batch, print one line per problem to stderr, return the exit status.

    Before any spec is read: the output folder, the extras the options need
    and the scheduler are checked (:mod:`graspcli.batch.preflight`), and the
    folder's lock is taken (:mod:`graspcli.batch.lock`); each problem is one
    line and exit 2. SIGINT and SIGTERM stop the workers, keep every file
    already written, print one line and exit 128 + the signal (130, 143);
    ``--resume`` then does exactly the rest.
    """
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
    for line in problems:
        _err(line)
    if problems:
        return 2
    options = RunOptions(command=command, out_dir=out, jobs=jobs, seed=seed, formats=formats, debug=debug,
                         shard=shard_, resume=resume, engine=engine.value, scheduler=scheduler,
                         chunk_candidates=chunk)
    total = len(specs) if shard_ is None else sum(1 for i in range(len(specs)) if shard_.owns(i))
    done = 0
    main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _raise_interrupted) if main else None
    try:
        with progress_for(total, f"graspcli {command}", quiet=quiet) as prog:

            def report(o) -> None:
                nonlocal done
                done += 1
                for line in o.lines:
                    if quiet and ": warning: " in line:
                        continue
                    prog.line(line)
                if o.state == "ok":
                    where = f" -> {o.files[0]}" if o.files else ""
                    prog.ok(f"{o.path}: {'reused' if o.reused else 'ok'}{where}")
                prog.advance(o.state)

            result = run_batch([str(s) for s in specs], options, on_outcome=report,
                               compile_notice=None if quiet else prog.line)
    except RunError as exc:
        for line in exc.lines:
            _err(line)
        return 2
    except KeyboardInterrupt as exc:
        signum = getattr(exc, "signum", signal.SIGINT)
        again = " rerun with --resume to do the rest" if writes else ""
        _err(f"graspcli {command}: interrupted by {signal.Signals(signum).name} after {done} of {total} "
             f"spec{'s' if total != 1 else ''}; every file written is complete;{again}".rstrip(";"))
        return 128 + int(signum)
    finally:
        if main:
            signal.signal(signal.SIGTERM, previous)
    for line in result.problems:
        _err(line)
    if not quiet:
        c = result.counts()
        n = len(result.outcomes)
        reused = sum(o.reused for o in result.outcomes)
        tail = f"; summary in {result.summary}" if result.summary else ""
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


def run_render(paths: list[Path], *, jobs: int = 1, max_grasps: int = 12, quiet: bool = False, debug: bool = False,
               label: str = "graspcli render") -> int:
    """Render, print one line per report (problems always, the rest unless quiet), return the exit status."""
    from graspcli.batch.preflight import check_extra
    from graspcli.batch.progress import progress_for
    from graspcli.render import RenderOptions, render_paths
    from graspcli.render.pipeline import collect

    missing = check_extra("render", label)
    for line in missing:
        print(line, file=sys.stderr, flush=True)
    if missing:
        return 2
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
