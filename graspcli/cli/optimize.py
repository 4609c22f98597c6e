"""``graspcli optimize``: force distribution only (grasp, legged or cable)."""
from __future__ import annotations


import typer

from graspcli.cli.options import (DEFAULT_OUT, Chunk, Debug, Engine, EngineOpt, Format, FormatOpt, Jobs, Out, Quiet, RenderOpt,
                                  Resume, Scheduler, Seed, ShardOpt, Specs, ToStdout)
from graspcli.cli.run import drive


def optimize(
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
    """Optimal contact forces, foot forces or cable tensions for each spec.

    Writes DIR/NAME.report.json (and NAME.profile.yaml when the spec names a
    hand) per spec and DIR/summary.csv for the run; exit status as analyze.
    """
    raise typer.Exit(drive("optimize", specs, out=out, stdout=stdout, jobs=jobs, seed=seed, quiet=quiet, debug=debug,
                           formats=format.formats, shard=shard, resume=resume, engine=engine, scheduler=scheduler,
                           chunk=chunk_candidates, render=render))
