"""Systems: map a validated spec onto wrench systems and the results onto a :class:`SystemResult`.

:func:`run` (``run(spec, command=..., seed=...)``) is the one dispatcher
(:mod:`graspcli.systems.dispatch`), :func:`run_many` its batched form (a
module's own ``run_many`` computes a stack of its specs at once): it picks the module for the record's
``system`` (and, for a grasp, where its contacts come from: explicit, sampled
or synthesised) and returns that module's ``SystemResult`` (report, side
tables, hand profile). No system touches files.

The system modules import the whole numerical core (scipy, clarabel, the
compiled kernels' drivers, python-fcl); they load on the first :func:`run`, so
that ``graspcli --help``, ``validate`` and ``merge`` start without them.
"""
from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from graspcli.systems.result import SystemResult, Table


def run(spec: Any, *, command: str = "analyze", seed: int | None = None, **extra: Any) -> SystemResult:
    """The :class:`SystemResult` of ``spec`` for ``command``; see :func:`graspcli.systems.dispatch.run`."""
    from graspcli.systems import dispatch  # the numerical core, on first use (start-up time)

    return dispatch.run(spec, command=command, seed=seed, **extra)


def run_many(specs: Sequence[Any], *, command: str = "analyze",
             seeds: Sequence[int | None] | None = None) -> list[SystemResult | Exception]:
    """Each spec's :class:`SystemResult` or its own exception, batched per system module.

    See :func:`graspcli.systems.dispatch.run_many`.
    """
    from graspcli.systems import dispatch  # the numerical core, on first use (start-up time)

    return dispatch.run_many(specs, command=command, seeds=seeds)


__all__ = ["SystemResult", "Table", "run", "run_many"]
