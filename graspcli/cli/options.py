"""Command-line options shared by several commands, defined once (typer ``Annotated`` aliases)."""
from __future__ import annotations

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
ShardOpt = Annotated[Optional[str], typer.Option("--shard", metavar="I/N", help="Run only shard I of N (1-based) of the batch.")]
Resume = Annotated[bool, typer.Option("--resume", help="Skip specs whose report was made from the same inputs.")]
Chunk = Annotated[Optional[int], typer.Option("--chunk-candidates", metavar="N", min=0,
                 help="Split sampled specs into chunks of N candidates across the workers (default: 1000 when "
                      "there is more than one worker; 0: never). Reports are the same.")]
RenderOpt = Annotated[bool, typer.Option("--render", help="Then draw each report's pictures and the folder's index.html (graspcli render).")]
Scheduler = Annotated[Optional[str], typer.Option("--scheduler", metavar="ADDRESS", help="Dask scheduler (with --engine dask); default: a local cluster of --jobs workers.")]


class Format(str, Enum):
    json = "json"
    csv = "csv"
    both = "both"
    parquet = "parquet"  # JSON reports, and the run's tables also as Parquet (graspcli.report.tables)


class Engine(str, Enum):
    local = "local"
    dask = "dask"


FormatOpt = Annotated[Format, typer.Option("--format", help="Per-spec outputs: NAME.report.json, NAME.report.csv, both, or parquet (JSON reports; tables also as Parquet).")]
EngineOpt = Annotated[Engine, typer.Option("--engine", help="local: this machine (serial or a process pool); dask: a Dask cluster.")]
Targets = Annotated[list[Path], typer.Argument(help="Output folders (every NAME.report.json in them) or report files.",
                                               show_default=False)]
MaxGrasps = Annotated[int, typer.Option("--max-grasps", min=1, help="Small multiples: at most this many grasps, best first.")]
