"""Grasp quality metrics: one function per metric, one registry of names.

Every metric takes a :class:`QualityContext` (the wrench system plus the
analysis options) and returns a float. ``METRICS`` maps the contract's names
(``analysis.quality``) to them; ``analyze`` ranks grasps by the first one.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from graspcli.quality import algebraic, wrench_space
from graspcli.wrench.system import WrenchSystem


@dataclass(frozen=True)
class QualityContext:
    """What a metric may look at.

    Attributes
    ----------
    system : WrenchSystem
    cone_edges : int
        Edges E of the linearised cones (contract §4).
    force_closure : bool or None
        The exact-cone verdict, when already known.
    """

    system: WrenchSystem
    cone_edges: int = 8
    force_closure: bool | None = None


Metric = Callable[[QualityContext], float]

METRICS: dict[str, Metric] = {
    "epsilon_l1": lambda ctx: wrench_space.epsilon_l1(ctx.system, ctx.cone_edges),
    "volume_l1": lambda ctx: wrench_space.volume_l1(ctx.system, ctx.cone_edges),
    "min_singular": lambda ctx: algebraic.min_singular(ctx.system),
    "isotropy": lambda ctx: algebraic.isotropy(ctx.system),
    "psi": lambda ctx: algebraic.psi(ctx.system),
}

#: Metrics where larger is better (used for ranking); the others rank ascending.
HIGHER_IS_BETTER: dict[str, bool] = {
    "epsilon_l1": True,
    "volume_l1": True,
    "min_singular": True,
    "isotropy": True,
    "psi": False,
}

DEFAULT_METRICS: tuple[str, ...] = ("epsilon_l1", "min_singular", "isotropy", "volume_l1")


def evaluate(names: tuple[str, ...] | list[str], ctx: QualityContext) -> dict[str, float]:
    """Evaluate the named metrics; unknown names raise KeyError with the known list."""
    out: dict[str, float] = {}
    for name in names:
        try:
            fn = METRICS[name]
        except KeyError:
            raise KeyError(f"unknown quality metric {name!r}; known: {', '.join(sorted(METRICS))}") from None
        out[name] = float(fn(ctx))
    return out


__all__ = ["METRICS", "HIGHER_IS_BETTER", "DEFAULT_METRICS", "QualityContext", "evaluate", "WrenchSystem"]
