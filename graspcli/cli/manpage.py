"""Help text that reads like a manual page: ``SPEC...``, ``[DIR]...``, no ``<list[Path]>`` types.

typer writes a required variadic argument as ``{SPEC}...`` in the usage line
and appends its Python type (``<list[Path]>``) in the argument list; a manual
page writes ``SPEC...`` and says in words what a SPEC is. Every command is
built with :class:`ManCommand`, which gives its arguments that display.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

from typer.core import TyperArgument, TyperCommand

if TYPE_CHECKING:  # only the annotation: typer parses with its own click, this one costs ~20 ms to import
    import click


class ManArgument(TyperArgument):
    """A typer argument shown as ``NAME``, ``NAME...`` (variadic) or ``[NAME]`` (optional)."""

    def _name(self) -> str:
        return self.display_name_raw + ("..." if self.nargs != 1 else "")

    def _usage_display_name(self) -> str:
        return self._name() if self.required else f"[{self._name()}]"

    def _rich_display_name(self) -> str:
        return self._name()

    def display_type_rich(self, ctx: click.Context) -> str:
        return ""  # the help text says what the argument is


class ManCommand(TyperCommand):
    """A typer command whose arguments are :class:`ManArgument` (same parsing, manual-page display)."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        for p in self.params:
            if type(p) is TyperArgument:
                p.__class__ = ManArgument  # only the display methods differ; no state to convert
