"""Quality metrics over a stack of grasps (all grasps of a unit of work).

The stack-shaped entry point the pipeline calls, so that a vectorised
implementation can replace the loop without touching its callers. For now it
is a plain loop over :func:`graspcli.quality.evaluate`: the same values, grasp
by grasp, each context keeping its own evidence.
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from graspcli.quality import evaluate
from graspcli.quality.context import QualityContext
from graspcli.typed import FloatArray


def _isotropy(sv: FloatArray) -> FloatArray:
    top = sv[:, 0]
    return np.where(top > 0, sv[:, -1] / np.where(top > 0, top, 1.0), 0.0)


#: Metrics that are functions of the scaled grasp map's singular values alone,
#: as functions of (n, p) singular values (largest first) → (n,) values: the
#: formulas of :mod:`graspcli.quality.algebraic`, row-wise.
SINGULAR_VALUE_METRICS = {
    "min_singular": lambda sv: sv[:, -1],
    "isotropy": _isotropy,
    "ellipsoid_volume": lambda sv: np.prod(sv, axis=1),
}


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


__all__ = ["SINGULAR_VALUE_METRICS", "evaluate_stack"]
