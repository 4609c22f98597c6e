"""``graspcli kinematics``: rolling contacts, coordinated manipulation and synergies per spec."""
from __future__ import annotations

from pathlib import Path

import typer

from graspcli.cli.options import Debug, Engine, EngineOpt, Jobs, Out, Quiet, Resume, Scheduler, ShardOpt, Specs
from graspcli.cli.run import drive


def kinematics(
    specs: Specs,
    out: Out = Path("graspcli-out"),
    jobs: Jobs = 1,
    quiet: Quiet = False,
    debug: Debug = False,
    shard: ShardOpt = None,
    resume: Resume = False,
    engine: EngineOpt = Engine.local,
    scheduler: Scheduler = None,
) -> None:
    """Contact trajectories, coordinated finger motion and postural synergies for each kinematics spec."""
    raise typer.Exit(drive("kinematics", specs, out=out, jobs=jobs, seed=None, quiet=quiet, debug=debug,
                           shard=shard, resume=resume, engine=engine, scheduler=scheduler))
