"""Command-line options shared by several commands, defined once (typer ``Annotated`` aliases).

Every command takes its options from here, so one option reads the same in
every command's ``--help``: ``-o/--out DIR``, ``-j/--jobs N``, ``-q/--quiet``,
``--debug``, ``--seed S``, ``--format``, ``--render``. Metavars are upper-case
words, as in a manual page (``SPEC...``, ``DIR``, ``N``).
"""
from __future__ import annotations

from enum import Enum
from pathlib import Path
from typing import Annotated, Optional

import typer

#: The ``-o`` value (and what ``--stdout`` means): each report as one JSON line on stdout.
STDOUT = Path("-")
#: The ``-o`` of a command that writes reports when none is given.
DEFAULT_OUT = Path("graspcli-out")


def _given_path(value: str) -> Path:
    # Path("") is "." : an empty argument (an unset shell variable, "$SPEC") would take every file of the
    # current folder, recursively
    if isinstance(value, str) and value == "":
        raise typer.BadParameter("an empty path (an unset shell variable?); give a file or folder, or '.' for this one")
    return Path(value)


# parser=_given_path, not typer's own path coercion: that builds a validator per value, about 0.1 ms a path, a
# tenth of a grasp's whole time in a batch; none of its checks (exists, readable, ...) is asked for here.
Specs = Annotated[list[Path], typer.Argument(
    metavar="SPEC", show_default=False, parser=_given_path,
    help="Spec files (YAML), folders (every *.yaml and *.yml in them, recursively, in sorted order) "
         "or - (one spec read from stdin).")]


def out_folder(value: str) -> Path:
    # Path("") is "." : an empty -o (an unset shell variable, -o "$OUT") would write into the current folder
    if isinstance(value, str) and value == "":
        raise typer.BadParameter("an empty path (an unset shell variable?); give a folder, or '.' for this one")
    return Path(value)


Out = Annotated[Path, typer.Option(
    "-o", "--out", metavar="DIR", parser=out_folder,
    help="Output folder; - writes each report as one JSON line on stdout instead (logs stay on stderr).")]
ToStdout = Annotated[bool, typer.Option("--stdout", help="Same as -o -: each report as one JSON line on stdout.")]
Jobs = Annotated[int, typer.Option("-j", "--jobs", metavar="N", min=1,
                                   help="Worker processes; results are identical for every value.")]
Seed = Annotated[Optional[int], typer.Option("--seed", metavar="S", min=0, max=2**63 - 1,  # the spec's sampling.seed
                                             help="Override every spec's sampling seed (0 ... 2**63-1).")]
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

    @property
    def formats(self) -> tuple[str, ...]:
        """The per-spec formats this choice writes, in the order the pipeline takes them."""
        return {Format.both: ("json", "csv"), Format.parquet: ("json", "parquet")}.get(self, (self.value,))


class Engine(str, Enum):
    local = "local"
    dask = "dask"


FormatOpt = Annotated[Format, typer.Option("--format", metavar="json|csv|both|parquet",
                                           help="Per-spec outputs: NAME.report.json, NAME.report.csv, both, or "
                                                "parquet (JSON reports; the run's tables also as Parquet).")]
EngineOpt = Annotated[Engine, typer.Option("--engine", metavar="local|dask",
                                           help="local: this machine (serial or a process pool); dask: a Dask cluster.")]
Targets = Annotated[list[Path], typer.Argument(metavar="PATH", show_default=False, parser=_given_path,
                                               help="Output folders (every NAME.report.json in them) or report files.")]
Dirs = Annotated[list[Path], typer.Argument(metavar="DIR", show_default=False, parser=_given_path,
                                            help="Output folders of the shards (one folder may hold several).")]
MaxGrasps = Annotated[int, typer.Option("--max-grasps", metavar="N", min=1, help="Small multiples: at most this many grasps, best first.")]
