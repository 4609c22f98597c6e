"""``graspcli kinematics``: rolling contacts, coordinated manipulation and synergies per spec."""
from __future__ import annotations


import typer

from graspcli.cli.options import (DEFAULT_OUT, Debug, Engine, EngineOpt, Format, FormatOpt, Jobs, Out, Quiet, RenderOpt, Resume,
                                  Scheduler, Seed, ShardOpt, Specs, ToStdout)
from graspcli.cli.run import drive


def kinematics(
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
) -> None:
    """Contact trajectories, coordinated finger motion and postural synergies for each kinematics spec.

    Writes DIR/NAME.report.json and the trajectory tables (NAME.rolling.csv,
    NAME.manipulation.csv, NAME.synergies.csv) per spec; exit status as analyze.
    --seed is accepted for a uniform command line; kinematics specs draw no
    random numbers.
    """
    raise typer.Exit(drive("kinematics", specs, out=out, stdout=stdout, jobs=jobs, seed=seed, quiet=quiet, debug=debug,
                           formats=format.formats, shard=shard, resume=resume, engine=engine, scheduler=scheduler,
                           render=render))
