"""Force closure over a stack of wrench systems (all grasps of a unit of work).

The stack-shaped entry point the pipeline calls, so that a vectorised
implementation can replace the loop without touching its callers. For now it
is a plain loop over :func:`graspcli.closure.force_closure`: the same verdicts,
margins and certificates, system by system.
"""
from __future__ import annotations

from collections.abc import Sequence

from graspcli.closure.force_closure import ClosureResult, force_closure
from graspcli.wrench.system import WrenchSystem


def force_closure_stack(systems: Sequence[WrenchSystem]) -> list[ClosureResult]:
    """One :class:`ClosureResult` per wrench system, in input order.

    Parameters
    ----------
    systems : sequence of WrenchSystem, length n
        The grasps of one unit; they may differ in contact count and model.

    Returns
    -------
    list of ClosureResult, length n
    """
    return [force_closure(system) for system in systems]


__all__ = ["force_closure_stack"]
