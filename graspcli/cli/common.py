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


def drive(command: str, specs: list[Path], *, out: Path, jobs: int, seed: int | None, quiet: bool,
          debug: bool, formats: tuple[str, ...] = ("json",), shard: str | None = None, resume: bool = False,
          engine: Engine = Engine.local, scheduler: str | None = None, chunk: int | None = None,
          render: bool = False) -> int:
    """Run a batch, print one line per problem to stderr, return the exit status."""
    from graspcli.batch import RunOptions, run_batch
    from graspcli.batch.progress import progress_for
    from graspcli.batch.units import parse_shard

    try:
        shard_ = parse_shard(shard) if shard is not None else None
    except ValueError as exc:
        raise typer.BadParameter(str(exc), param_hint="--shard") from None
    if scheduler and engine is not Engine.dask:
        raise typer.BadParameter("--scheduler needs --engine dask", param_hint="--scheduler")
    options = RunOptions(command=command, out_dir=out, jobs=jobs, seed=seed, formats=formats, debug=debug,
                         shard=shard_, resume=resume, engine=engine.value, scheduler=scheduler,
                         chunk_candidates=chunk)
    total = len(specs) if shard_ is None else sum(1 for i in range(len(specs)) if shard_.owns(i))
    with progress_for(total, f"graspcli {command}", quiet=quiet) as prog:

        def report(o) -> None:
            for line in o.lines:
                if quiet and ": warning: " in line:
                    continue
                prog.line(line)
            if o.state == "ok":
                where = f" -> {o.files[0]}" if o.files else ""
                prog.ok(f"{o.path}: {'reused' if o.reused else 'ok'}{where}")
            prog.advance(o.state)

        result = run_batch([str(s) for s in specs], options, on_outcome=report)
    if not quiet:
        c = result.counts()
        n = len(result.outcomes)
        reused = sum(o.reused for o in result.outcomes)
        tail = f"; summary in {result.summary}" if result.summary else ""
        extra = f" ({reused} reused)" if reused else ""
        where = f" (shard {shard_})" if shard_ else ""
        prog.line(f"graspcli {command}{where}: {n} spec{'s' if n != 1 else ''}: {c['ok']} ok{extra}, {c['invalid']} invalid, "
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
