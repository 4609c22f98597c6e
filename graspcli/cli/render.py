"""``graspcli render``: pictures of reports and an ``index.html`` per output folder."""
from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer

from graspcli.cli.common import Debug, Jobs, Quiet

Targets = Annotated[list[Path], typer.Argument(help="Output folders (every NAME.report.json in them) or report files.",
                                               show_default=False)]
MaxGrasps = Annotated[int, typer.Option("--max-grasps", min=1, help="Small multiples: at most this many grasps, best first.")]


def run_render(paths: list[Path], *, jobs: int = 1, max_grasps: int = 12, quiet: bool = False, debug: bool = False,
               label: str = "graspcli render") -> int:
    """Render, print one line per report (problems always, the rest unless quiet), return the exit status."""
    from graspcli.batch.preflight import check_extra
    from graspcli.batch.progress import progress_for
    from graspcli.errors import GraspcliError

    missing = check_extra("render", label)
    for line in missing:
        print(line, file=sys.stderr, flush=True)
    if missing:
        return 2
    from graspcli.render import RenderOptions, render_paths
    from graspcli.render.pipeline import collect

    options = RenderOptions(max_grasps=max_grasps, debug=debug, jobs=jobs)
    reports, _, bad = collect(paths)
    with progress_for(len(reports) + len(bad), label, quiet=quiet) as prog:

        def report(o) -> None:
            for line in o.lines:
                if not (quiet and ": note: " in line):
                    prog.line(line)
            if o.state == "ok" and o.files:
                prog.ok(f"{o.path}: {', '.join(Path(f).name for f in o.files)}")
            prog.advance(o.state)

        try:
            result = render_paths(paths, options, on_outcome=report)
        except GraspcliError as exc:
            prog.line(f"{label}: {exc}")
            return 1
        if not quiet:
            n = len(result.outcomes)
            bad = sum(o.state != "ok" for o in result.outcomes)
            pages = f"; pages: {', '.join(result.indexes)}" if result.indexes else ""
            prog.line(f"{label}: {n} report{'s' if n != 1 else ''}, {bad} not drawn{pages}")
    return result.exit_code


def render(
    paths: Targets,
    jobs: Jobs = 1,
    max_grasps: MaxGrasps = 12,
    quiet: Quiet = False,
    debug: Debug = False,
) -> None:
    """PNG pictures beside each report and index.html in each folder (opens offline)."""
    raise typer.Exit(run_render(paths, jobs=jobs, max_grasps=max_grasps, quiet=quiet, debug=debug))
