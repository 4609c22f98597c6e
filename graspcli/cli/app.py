"""The typer app: one module per command, assembled here."""
from __future__ import annotations

import os

import typer

from graspcli import __version__, blas_alone, plugins_off, streams
from graspcli.cli.analyze import analyze
from graspcli.cli.kinematics import kinematics
from graspcli.cli.listing import list_
from graspcli.cli.manpage import ManCommand
from graspcli.cli.merge import merge
from graspcli.cli.optimize import optimize
from graspcli.cli.render import render
from graspcli.cli.schema import schema
from graspcli.cli.validate import validate
from graspcli.cli.warmup import warmup

app = typer.Typer(
    name="graspcli",
    help="Statics of robotic grasping: force closure, grasp quality and optimal contact forces, "
    "for grasps, legged robots and cable-driven parallel robots; contact kinematics and coordinated manipulation.",
    add_completion=True,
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


app.command("analyze", cls=ManCommand)(analyze)
app.command("optimize", cls=ManCommand)(optimize)
app.command("validate", cls=ManCommand)(validate)
app.command("kinematics", cls=ManCommand)(kinematics)
app.command("merge", cls=ManCommand)(merge)
app.command("render", cls=ManCommand)(render)
app.command("schema", cls=ManCommand)(schema)
app.command("list", cls=ManCommand)(list_)
app.command("warmup", cls=ManCommand)(warmup)


def main() -> None:
    streams.guard_stderr()  # a stderr that cannot be written (a log pipe's reader gone, 2>&-) costs no spec its result
    # pydantic looks for plugins by scanning every installed distribution's entry points, about a tenth of
    # `graspcli validate`'s start-up, the first time it builds a validator; the spec models have nothing a
    # plugin is meant to observe. Set here, before any thread starts (setting the environment later races
    # other threads' reads), and inherited by the workers; a value the user set is kept.
    os.environ.setdefault("PYDANTIC_DISABLE_PLUGINS", "__all__")
    plugins_off.install()  # and pydantic's plugin loader is then not even imported (nor importlib.metadata)
    blas_alone.install()  # this process runs no user code: the kernels may load BLAS without scipy.linalg
    app()
