"""``graspcli render``: pictures of reports and an ``index.html`` per output folder."""
from __future__ import annotations

import typer

from graspcli.cli.options import Debug, Jobs, MaxGrasps, Quiet, Targets
from graspcli.cli.run import run_render


def render(
    paths: Targets,
    jobs: Jobs = 1,
    max_grasps: MaxGrasps = 12,
    quiet: Quiet = False,
    debug: Debug = False,
) -> None:
    """PNG pictures beside each report and index.html in each folder (opens offline)."""
    raise typer.Exit(run_render(paths, jobs=jobs, max_grasps=max_grasps, quiet=quiet, debug=debug))
