"""Force closure over a stack of wrench systems (all grasps of a unit of work).

:func:`force_closure_stack` gives, grasp by grasp, exactly the
:class:`ClosureResult` of :func:`graspcli.closure.force_closure` (the same
verdicts, margins and certificates, to the bit), with the per-grasp solver
calls taken out of the common case. Grasps are grouped by shape (planar or
not, and the model of each contact); each group whose contacts all have
Lorentz or row forms of their cones goes through
:func:`graspcli.closure.force_closure.force_closure_group`: one stacked SVD
for the ranks and one call of the batched SOCP kernel for every full-rank
grasp's margin program (:mod:`graspcli.closure.margin_kernel`), which is
also what a single grasp of that shape gets, as a stack of one. A group
whose dense arrays would exceed the kernel's memory budget
(:data:`graspcli.closure.margin_kernel.DENSE_BUDGET`) is taken in sub-stacks
under it, with the same numbers; a grasp over the budget on its own (hundreds
of contacts) has its margin program solved by clarabel. Grasps with
soft-linear contacts (whose cones need auxiliary variables) take clarabel's
one-at-a-time path.
"""
from __future__ import annotations

from collections.abc import Sequence

from graspcli.closure.force_closure import ClosureResult, force_closure, force_closure_group, kernel_shape
from graspcli.wrench.system import WrenchSystem


def _shape(system: WrenchSystem) -> tuple | None:
    """The group key of a system, or None when it takes the one-at-a-time path."""
    if not kernel_shape(system):
        return None
    return (system.planar, tuple(c.model for c in system.contacts))


def force_closure_stack(systems: Sequence[WrenchSystem]) -> list[ClosureResult]:
    """One :class:`ClosureResult` per wrench system, in input order: :func:`force_closure`'s, grouped by shape.

    Parameters
    ----------
    systems : sequence of WrenchSystem, length n
        The grasps of one unit; they may differ in contact count and model.

    Returns
    -------
    list of ClosureResult, length n
    """
    systems = list(systems)
    out: list[ClosureResult | None] = [None] * len(systems)
    groups: dict[tuple, list[int]] = {}
    for i, s in enumerate(systems):
        key = _shape(s)
        if key is None:
            out[i] = force_closure(s)
        else:
            groups.setdefault(key, []).append(i)
    for idx in groups.values():
        for i, result in zip(idx, force_closure_group([systems[i] for i in idx])):
            out[i] = result
    return out  # type: ignore[return-value]


__all__ = ["force_closure_stack"]
