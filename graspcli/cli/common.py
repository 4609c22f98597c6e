"""Options shared by several commands, defined once, and the run driver."""
from __future__ import annotations

import sys
from enum import Enum
from pathlib import Path
from typing import Annotated, Optional

import typer

Specs = Annotated[list[Path], typer.Argument(help="Spec files (YAML).", show_default=False)]
Out = Annotated[Path, typer.Option("-o", "--out", help="Output folder.")]
Jobs = Annotated[int, typer.Option("-j", "--jobs", min=1, help="Worker processes; results are identical for every value.")]
Seed = Annotated[Optional[int], typer.Option("--seed", help="Override every spec's sampling seed.")]
Quiet = Annotated[bool, typer.Option("-q", "--quiet", help="Only errors on stderr.")]
Debug = Annotated[bool, typer.Option("--debug", help="Tracebacks with errors.")]
ShardOpt = Annotated[Optional[str], typer.Option("--shard", metavar="I/N", help="Run only shard I of N (1-based) of the batch.")]
Resume = Annotated[bool, typer.Option("--resume", help="Skip specs whose report was made from the same inputs.")]
Chunk = Annotated[Optional[int], typer.Option("--chunk-candidates", metavar="N", min=0,
                 help="Split sampled specs into chunks of N candidates across the workers (default: 1000 when "
                      "there is more than one worker; 0: never). Reports are the same.")]
RenderOpt = Annotated[bool, typer.Option("--render", help="Then draw each report's pictures and the folder's index.html (graspcli render).")]
Scheduler = Annotated[Optional[str], typer.Option("--scheduler", metavar="ADDRESS", help="Dask scheduler (with --engine dask); default: a local cluster of --jobs workers.")]


class Format(str, Enum):
    json = "json"
    csv = "csv"
    both = "both"


class Engine(str, Enum):
    local = "local"
    dask = "dask"


FormatOpt = Annotated[Format, typer.Option("--format", help="Per-spec outputs: NAME.report.json, NAME.report.csv, or both.")]
EngineOpt = Annotated[Engine, typer.Option("--engine", help="local: this machine (serial or a process pool); dask: a Dask cluster.")]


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
    import signal
    import threading

    from graspcli.batch import RunOptions, run_batch
    from graspcli.batch.preflight import check_run
    from graspcli.batch.progress import progress_for
    from graspcli.batch.units import parse_shard
    from graspcli.errors import RunError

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

            result = run_batch([str(s) for s in specs], options, on_outcome=report)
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
    from graspcli.cli.render import run_render

    reports = [Path(f) for o in result.outcomes for f in o.files if f.endswith(".report.json")]
    if not reports:
        if "json" not in formats:
            print("graspcli: --render draws from JSON reports; use --format json or both", file=sys.stderr)
        return 0
    return run_render(reports, jobs=jobs, quiet=quiet, debug=debug)
