"""``graspcli optimize``: force distribution only (grasp, legged or cable)."""
from __future__ import annotations

from pathlib import Path

import typer

from graspcli.cli.options import (Chunk, Debug, Engine, EngineOpt, Jobs, Out, Quiet, RenderOpt, Resume, Scheduler,
                                  Seed, ShardOpt, Specs)
from graspcli.cli.run import drive


def optimize(
    specs: Specs,
    out: Out = Path("graspcli-out"),
    jobs: Jobs = 1,
    seed: Seed = None,
    quiet: Quiet = False,
    debug: Debug = False,
    shard: ShardOpt = None,
    resume: Resume = False,
    engine: EngineOpt = Engine.local,
    scheduler: Scheduler = None,
    chunk_candidates: Chunk = None,
    render: RenderOpt = False,
) -> None:
    """Optimal contact forces, foot forces or cable tensions for each spec."""
    raise typer.Exit(drive("optimize", specs, out=out, jobs=jobs, seed=seed, quiet=quiet, debug=debug,
                           shard=shard, resume=resume, engine=engine, scheduler=scheduler, chunk=chunk_candidates,
                           render=render))
