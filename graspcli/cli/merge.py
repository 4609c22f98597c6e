"""``graspcli merge``: combine the outputs of the shards of one batch."""
from __future__ import annotations

import sys
from pathlib import Path
import typer

from graspcli.cli.options import Dirs, Out, Quiet


def merge(dirs: Dirs, out: Out = Path("graspcli-out"), quiet: Quiet = False) -> None:
    """Check that every shard ran and every spec ran once; write one summary.csv and the run's other tables.

    Exit 2 when a shard is missing, a spec ran twice or never, or the shards
    come from different batches; otherwise the batch's own status (1 if a spec
    failed, 2 if one was invalid, else 0).
    """
    # imported here, not at the top: the app imports every command module for --help
    from graspcli.batch.shards import merge as merge_shards
    from graspcli.report import write_atomic, write_csv
    from graspcli.report.tables import write_tables

    result = merge_shards(dirs)
    for p in result.problems:
        print(f"graspcli merge: {p}", file=sys.stderr)
    if not result.problems:
        out.mkdir(parents=True, exist_ok=True)
        write_atomic(out / "summary.csv", write_csv(result.rows))
        write_tables(out, result.rows)  # contacts.csv, feet.csv, ... (graspcli.report.tables)
        if not quiet:
            c = result.counts
            print(f"graspcli merge: {sum(c.values())} specs: {c.get('ok', 0)} ok, {c.get('invalid', 0)} invalid, "
                  f"{c.get('failed', 0)} failed; summary in {out / 'summary.csv'}", file=sys.stderr)
    raise typer.Exit(result.exit_code)
