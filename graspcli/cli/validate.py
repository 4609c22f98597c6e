"""``graspcli validate``: check specs and the files they name; write nothing."""
from __future__ import annotations

from pathlib import Path

import typer

from graspcli.cli.options import Debug, Jobs, Quiet, Specs
from graspcli.cli.run import drive


def validate(specs: Specs, jobs: Jobs = 1, quiet: Quiet = False, debug: Debug = False) -> None:
    """Check each spec and the files it names; write nothing.

    Exit 0 when every spec is valid, 2 otherwise (one stderr line per problem,
    PATH: field.path: message).
    """
    raise typer.Exit(drive("validate", specs, out=Path("."), jobs=jobs, seed=None, quiet=quiet, debug=debug))
