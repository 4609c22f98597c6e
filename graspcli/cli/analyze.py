"""``graspcli analyze``: the whole pipeline per spec."""
from __future__ import annotations


import typer

from graspcli.cli.options import (DEFAULT_OUT, Chunk, Debug, Engine, EngineOpt, Format, FormatOpt, Jobs, Out, Quiet, RenderOpt,
                                  Resume, Scheduler, Seed, ShardOpt, Specs, ToStdout)
from graspcli.cli.run import drive


def analyze(
    specs: Specs,
    out: Out = DEFAULT_OUT,
    stdout: ToStdout = False,
    jobs: Jobs = 1,
    seed: Seed = None,
    quiet: Quiet = False,
    debug: Debug = False,
    format: FormatOpt = Format.json,
    render: RenderOpt = False,
    shard: ShardOpt = None,
    resume: Resume = False,
    engine: EngineOpt = Engine.local,
    scheduler: Scheduler = None,
    chunk_candidates: Chunk = None,
) -> None:
    """Force closure, quality and force distribution for each spec.

    Writes DIR/NAME.report.json (and NAME.report.csv with --format csv|both)
    per spec and DIR/summary.csv for the run. Exit 0: every spec done; 1: a
    spec failed while running; 2: invalid input.
    """
    raise typer.Exit(drive("analyze", specs, out=out, stdout=stdout, jobs=jobs, seed=seed, quiet=quiet, debug=debug,
                           formats=format.formats, shard=shard, resume=resume, engine=engine, scheduler=scheduler,
                           chunk=chunk_candidates, render=render))
