"""What a system hands back: the ``SystemResult`` record.

A system maps its spec record onto wrench systems and its numerical results
onto one ``SystemResult``; :mod:`graspcli.pipeline` writes it (``report`` as
``NAME.report.json``/``.csv``, each table as ``NAME.<suffix>.csv``, the profile
as ``NAME.profile.yaml``). Pictures are drawn from the written report alone
(:mod:`graspcli.render` draws what a report says), so the report is also the
pictures' input.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType


@dataclass(frozen=True)
class Table:
    """A side table written as ``NAME.<suffix>.csv``: column names and one dict per row."""

    columns: tuple[str, ...]
    rows: tuple[dict, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "columns", tuple(self.columns))
        object.__setattr__(self, "rows", tuple(self.rows))


def _frozen_tables(tables: Mapping[str, Table] | None) -> Mapping[str, Table]:
    return MappingProxyType(dict(tables or {}))


@dataclass(frozen=True)
class SystemResult:
    """One spec's computed outputs, before anything is serialised.

    Attributes
    ----------
    report : dict
        The report body (contract §4): JSON-ready values, written sorted with
        fixed float formatting.
    tables : Mapping[str, Table]
        Side tables by file suffix, e.g. ``{"workspace": Table(...)}`` for a
        cable workspace scan; written in this order.
    profile : dict or None
        A hand's hardware profile (contract §5), written as ``NAME.profile.yaml``.
    """

    report: dict
    tables: Mapping[str, Table] = field(default_factory=dict)
    profile: dict | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "tables", _frozen_tables(self.tables))
