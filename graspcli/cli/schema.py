"""``graspcli schema``: the JSON Schema of specs, hand files and reports; the data dictionary of the CSV tables."""
from __future__ import annotations

import json
import sys
from enum import Enum
from typing import Annotated, Optional

import typer


class Document(str, Enum):
    spec = "spec"
    hand = "hand"
    report = "report"
    columns = "columns"


class System(str, Enum):
    grasp = "grasp"
    legged = "legged"
    cable = "cable"
    kinematics = "kinematics"


WhatArg = Annotated[Document, typer.Argument(metavar="spec|hand|report|columns", show_default=False,
                                             help="The file format: spec files, hand files, NAME.report.json, or the CSV tables' columns.")]
SystemOpt = Annotated[Optional[System], typer.Option("--system", metavar="grasp|legged|cable|kinematics",
                                                     help="Only this system's specs or reports (default: any, chosen by the file's system key).")]


def document(what: Document, system: System | None = None) -> dict:
    """The JSON document ``graspcli schema`` prints (a JSON Schema, or the columns' data dictionary)."""
    from graspcli.spec import json_schema

    name = system.value if system is not None else None
    if what is Document.spec:
        return json_schema.spec_schema(name)
    if what is Document.report:
        return json_schema.report_schema(name)
    if system is not None:
        raise typer.BadParameter(f"--system applies to spec and report, not {what.value}", param_hint="--system")
    if what is Document.hand:
        return json_schema.hand_schema()
    try:
        from graspcli.report.tables import data_dictionary  # the tables' own description of their columns
    except ImportError as exc:
        print(f"graspcli schema: columns: this installation has no CSV tables' data dictionary ({exc})", file=sys.stderr)
        raise typer.Exit(1) from None
    return data_dictionary()


def schema(what: WhatArg, system: SystemOpt = None) -> None:
    """Print a JSON Schema (Draft 2020-12) on stdout, generated from the models that validate the files.

    Point an editor at it: save it (graspcli schema spec > graspcli-spec.json)
    and put "# yaml-language-server: $schema=graspcli-spec.json" at the top of
    a spec, or give the spec a $schema key. columns prints the data dictionary
    of the CSV tables (name, units and meaning of each column).
    """
    from graspcli.cli.listing import print_result

    # one write of the whole text, so that a stdout that cannot take it is answered in one place
    print_result(json.dumps(document(what, system), indent=2, ensure_ascii=False) + "\n", "graspcli schema")
