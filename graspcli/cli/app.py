"""The typer app: one module per command, assembled here."""
from __future__ import annotations

import typer

from graspcli import __version__
from graspcli.cli.analyze import analyze
from graspcli.cli.kinematics import kinematics
from graspcli.cli.merge import merge
from graspcli.cli.optimize import optimize
from graspcli.cli.render import render
from graspcli.cli.validate import validate
from graspcli.cli.warmup import warmup

app = typer.Typer(
    name="graspcli",
    help="Statics of robotic grasping: force closure, grasp quality and optimal contact forces, "
    "for grasps, legged robots and cable-driven parallel robots; contact kinematics and coordinated manipulation.",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)


def _version(value: bool) -> None:
    if value:
        print(f"graspcli {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: bool = typer.Option(False, "--version", callback=_version, is_eager=True, help="Print the version."),
) -> None:
    """graspcli: YAML specs in, JSON/CSV reports out."""


app.command("analyze")(analyze)
app.command("optimize")(optimize)
app.command("validate")(validate)
app.command("kinematics")(kinematics)
app.command("merge")(merge)
app.command("render")(render)
app.command("warmup")(warmup)


def main() -> None:
    app()
