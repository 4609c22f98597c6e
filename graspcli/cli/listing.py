"""``graspcli list``: the names a spec may use, each with a one-line description and its units."""
from __future__ import annotations

import json
import sys
from enum import Enum
from typing import Annotated

import typer

from graspcli.streams import StdoutGone, stdout_closed, write_stdout

#: Exit status when stdout's reader has gone (``| head -1``): 128 + SIGPIPE, what a shell reports for a
#: tool that SIGPIPE killed, as coreutils' are (Python ignores SIGPIPE, so the write fails instead), and
#: what ``-o -`` exits with then (:mod:`graspcli.cli.run`).
EXIT_BROKEN_PIPE = 141
#: Exit status when stdout is closed (``>&-``) or refuses the text: the command line cannot run, as
#: ``-o -`` with a closed stdout, or an output folder that cannot be written.
EXIT_NO_STDOUT = 2


def _problem(line: str) -> None:
    print(line, file=sys.stderr, flush=True)  # a stderr that cannot take it drops it (streams.guard_stderr)


def print_result(text: str, command: str) -> None:
    """Write a command's whole result ``text`` to stdout and flush it; a stdout that cannot take it ends the command.

    Not worth a traceback: a reader that has gone (broken pipe) ends the
    command quietly with :data:`EXIT_BROKEN_PIPE`, as any Unix filter's
    ``| head`` does; a closed or unwritable stdout is one line on stderr
    (``command`` names the command in it) and :data:`EXIT_NO_STDOUT`
    (:func:`graspcli.streams.write_stdout`, which ``-o -`` writes through too).

    Raises
    ------
    typer.Exit
        stdout is closed, broken or cannot be written.
    """
    if stdout_closed():  # descriptor 1 closed (``>&-``): sys.stdout is None, or its descriptor is gone
        _problem(f"{command}: stdout is closed: nothing written")
        raise typer.Exit(EXIT_NO_STDOUT)
    try:
        write_stdout(text)
    except StdoutGone as exc:
        if exc.broken:
            raise typer.Exit(EXIT_BROKEN_PIPE) from None
        _problem(f"{command}: cannot write to stdout: {exc}")
        raise typer.Exit(EXIT_NO_STDOUT) from None


class Catalog(str, Enum):
    metrics = "metrics"
    objectives = "objectives"
    methods = "methods"
    models = "models"
    hands = "hands"
    shapes = "shapes"


WhatArg = Annotated[Catalog, typer.Argument(metavar="metrics|objectives|methods|models|hands|shapes", show_default=False,
                                            help="Which names: quality metrics, force objectives, force methods, "
                                                 "contact models, shipped hand files, primitive shapes.")]
JsonOpt = Annotated[bool, typer.Option("--json", help="One JSON object per line (name, description, units) instead of a table.")]


def format_table(entries) -> str:
    """Name, units and description in aligned columns (units ``-`` where a value has none)."""
    width = max((len(e.name) for e in entries), default=0)
    uwidth = max((len(e.units or "-") for e in entries), default=0)
    return "".join(f"{e.name:<{width}}  {e.units or '-':<{uwidth}}  {e.description}\n" for e in entries)


def list_(what: WhatArg, json_lines: JsonOpt = False) -> None:
    """Print each name a spec may use for WHAT, with a one-line description and its units.

    The lists are read from the registries the code uses (graspcli.catalog).
    """
    from dataclasses import asdict

    from graspcli.catalog import CATALOGS

    entries = CATALOGS[what.value]()
    if json_lines:
        text = "".join(json.dumps(asdict(e), ensure_ascii=False) + "\n" for e in entries)
    else:
        text = format_table(entries)
    print_result(text, "graspcli list")
