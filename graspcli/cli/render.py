"""``graspcli render``: pictures of reports and an ``index.html`` per folder where a report was drawn."""
from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from graspcli.cli.options import Debug, Jobs, MaxGrasps, Quiet, Targets, out_folder
from graspcli.cli.run import run_render

RenderOut = Annotated[Optional[Path], typer.Option(
    "-o", "--out", metavar="DIR", parser=out_folder,
    help="Draw into DIR: the reports and their side tables are copied there first. Default: beside each report.")]


def render(
    paths: Targets,
    out: RenderOut = None,
    jobs: Jobs = 1,
    max_grasps: MaxGrasps = 12,
    quiet: Quiet = False,
    debug: Debug = False,
) -> None:
    """PNG pictures beside each report and index.html in each folder where one was drawn (opens offline).

    Exit 0: every report drawn; 1: drawing failed; 2: a path is not a report.
    """
    raise typer.Exit(run_render(paths, jobs=jobs, max_grasps=max_grasps, quiet=quiet, debug=debug, out=out))
