"""``graspcli analyze``: the whole pipeline per spec."""
from __future__ import annotations

from pathlib import Path

import typer

from graspcli.cli.options import (Chunk, Debug, Engine, EngineOpt, Format, FormatOpt, Jobs, Out, Quiet, RenderOpt,
                                  Resume, Scheduler, Seed, ShardOpt, Specs)
from graspcli.cli.run import drive


def analyze(
    specs: Specs,
    out: Out = Path("graspcli-out"),
    jobs: Jobs = 1,
    seed: Seed = None,
    quiet: Quiet = False,
    debug: Debug = False,
    format: FormatOpt = Format.json,
    shard: ShardOpt = None,
    resume: Resume = False,
    engine: EngineOpt = Engine.local,
    scheduler: Scheduler = None,
    chunk_candidates: Chunk = None,
    render: RenderOpt = False,
) -> None:
    """Force closure, quality and force distribution for each spec."""
    formats = {Format.both: ("json", "csv"), Format.parquet: ("json", "parquet")}.get(format, (format.value,))
    raise typer.Exit(drive("analyze", specs, out=out, jobs=jobs, seed=seed, quiet=quiet, debug=debug, formats=formats,
                           shard=shard, resume=resume, engine=engine, scheduler=scheduler, chunk=chunk_candidates,
                           render=render))
