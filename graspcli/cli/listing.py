"""``graspcli list``: the names a spec may use, each with a one-line description and its units."""
from __future__ import annotations

import json
import sys
from enum import Enum
from typing import Annotated

import typer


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
        sys.stdout.write("".join(json.dumps(asdict(e), ensure_ascii=False) + "\n" for e in entries))
    else:
        sys.stdout.write(format_table(entries))
