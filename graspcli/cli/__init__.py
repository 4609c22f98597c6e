"""The command line: a thin typer layer over :mod:`graspcli.batch`."""
