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


class Format(str, Enum):
    json = "json"
    csv = "csv"
    both = "both"


FormatOpt = Annotated[Format, typer.Option("--format", help="Per-spec outputs: NAME.report.json, NAME.report.csv, or both.")]


def drive(command: str, specs: list[Path], *, out: Path, jobs: int, seed: int | None, quiet: bool,
          debug: bool, formats: tuple[str, ...] = ("json",)) -> int:
    """Run a batch, print one line per problem to stderr, return the exit status."""
    from graspcli.batch import RunOptions, run_batch

    options = RunOptions(command=command, out_dir=out, jobs=jobs, seed=seed, formats=formats, debug=debug)

    def report(o) -> None:
        for line in o.lines:
            if quiet and ": warning: " in line:
                continue
            print(line, file=sys.stderr, flush=True)
        if not quiet and o.state == "ok":
            where = f" -> {o.files[0]}" if o.files else ""
            print(f"{o.path}: ok{where}", file=sys.stderr, flush=True)

    result = run_batch([str(s) for s in specs], options, on_outcome=report)
    if not quiet:
        c = result.counts()
        tail = f"; summary in {result.summary}" if result.summary else ""
        n = len(result.outcomes)
        print(f"graspcli {command}: {n} spec{'s' if n != 1 else ''}: {c['ok']} ok, {c['invalid']} invalid, "
              f"{c['failed']} failed{tail}", file=sys.stderr, flush=True)
    return result.exit_code
