"""Quality metrics over a stack of grasps (all grasps of a unit of work).

The stack-shaped entry point the pipeline calls, so that a vectorised
implementation can replace the loop without touching its callers. For now it
is a plain loop over :func:`graspcli.quality.evaluate`: the same values, grasp
by grasp, each context keeping its own evidence.
"""
from __future__ import annotations

from collections.abc import Sequence

from graspcli.quality import evaluate
from graspcli.quality.context import QualityContext


def evaluate_stack(names: Sequence[str], contexts: Sequence[QualityContext]) -> list[dict[str, float | None]]:
    """The named metrics of every grasp: one ``{name: value or None}`` per context, in input order.

    Parameters
    ----------
    names : sequence of str
        Metric names (``analysis.quality``); an unknown one raises KeyError
        with the known list, as :func:`graspcli.quality.evaluate` does.
    contexts : sequence of QualityContext, length n
        One per grasp (its wrench system, closure verdict and options);
        metrics that leave evidence write it into their own context.

    Returns
    -------
    list of dict, length n
    """
    return [evaluate(names, ctx) for ctx in contexts]


__all__ = ["evaluate_stack"]
