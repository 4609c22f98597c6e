"""``graspcli merge``: combine the outputs of the shards of one batch."""
from __future__ import annotations

import sys
from pathlib import Path

import typer

from graspcli.cli.options import DEFAULT_OUT, STDOUT, Dirs, Out, Quiet

#: What the tables' writer adds to its failure line for a batch run; merge has no --resume to offer.
_RESUME_HINT = " (every report written is complete; rerun with --resume to make the tables)"


def _err(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


def merge(dirs: Dirs, out: Out = DEFAULT_OUT, quiet: Quiet = False) -> None:
    """Check that every shard ran and every spec ran once; write one summary.csv and the run's other tables.

    Exit 2 when a shard is missing, a spec ran twice or never, the shards
    come from different batches or were run by different commands or with
    different --seed values, or -o is not a folder that can be written;
    1 when summary.csv or a table cannot be written (one line naming the
    file); otherwise the batch's own status (1 if a spec failed, 2 if one
    was invalid, else 0).
    """
    if out == STDOUT:  # the other commands read -o - as stdout: a folder named "-" would surprise
        raise typer.BadParameter("merge writes summary.csv and the run's tables into a folder, not to stdout; "
                                 "give a folder", param_hint="-o/--out")
    # imported here, not at the top: the app imports every command module for --help
    from graspcli.batch.lock import output_lock
    from graspcli.batch.preflight import check_out_dir
    from graspcli.errors import RunError

    bad_out = check_out_dir(out)  # the lines and checks of every command's -o, before any shard is read
    for line in bad_out:
        _err(line)
    if bad_out:
        raise typer.Exit(2)
    try:
        with output_lock(out):  # a run writing into -o would replace the merged summary.csv under it
            _write(dirs, out, quiet)
    except RunError as exc:
        for line in exc.lines:
            _err(line)
        raise typer.Exit(2) from None


def _write(dirs: list[Path], out: Path, quiet: bool) -> None:
    """Merge the shards of ``dirs`` into ``out`` (its lock held); raises typer.Exit with the status."""
    from graspcli.batch.shards import merge as merge_shards
    from graspcli.report import write_atomic, write_csv
    from graspcli.report.tables import write_tables

    result = merge_shards(dirs)
    for p in result.problems:
        _err(f"graspcli merge: {p}")
    if result.problems:
        raise typer.Exit(result.exit_code)
    summary = out / "summary.csv"
    try:
        write_atomic(summary, write_csv(result.rows))
    except OSError as exc:  # no space, file too large: a failed write is exit 1 (docs/concepts/limits.md)
        _err(f"graspcli merge: {summary}: not written: {exc.strerror or exc}")
        raise typer.Exit(max(result.exit_code, 1)) from None
    try:
        write_tables(out, result.rows)  # contacts.csv, feet.csv, ... (graspcli.report.tables)
    except OSError as exc:  # its one line names the table; summary.csv is complete and stays
        _err(f"graspcli merge: {str(exc).removesuffix(_RESUME_HINT)}")
        raise typer.Exit(max(result.exit_code, 1)) from None
    if not quiet:
        c = result.counts
        _err(f"graspcli merge: {sum(c.values())} specs: {c.get('ok', 0)} ok, {c.get('invalid', 0)} invalid, "
             f"{c.get('failed', 0)} failed; summary in {summary}")
    raise typer.Exit(result.exit_code)
