"""Grasp quality metrics: one function per metric, one registry of names.

Every metric takes a :class:`QualityContext` (the wrench system plus the
analysis options) and returns a float, or ``None`` where the metric is
undefined for that grasp (written as null). ``METRICS`` maps the
contract's names (``analysis.quality``) to them, ``HIGHER_IS_BETTER`` gives
each one's sense, and :func:`rank` orders grasps by one of them (``analyze``
ranks by the first listed). Families, one module each: ``wrench_space``,
``algebraic``, ``task``, ``geometric``, ``robust``. Every base metric ``X``
also has ``robust_X``, its mean over perturbed grasps.
"""
from __future__ import annotations

from collections.abc import Callable, Sequence

from graspcli.quality import algebraic, geometric, robust, task, wrench_space
from graspcli.quality.friction_margin import margin_load_scale
from graspcli.quality.min_friction import min_friction
from graspcli.quality.context import QualityContext, RobustSettings
from graspcli.wrench.system import WrenchSystem

Metric = Callable[[QualityContext], "float | None"]


def _epsilon_l1_exact(ctx: QualityContext) -> float:
    closed, x = ctx.closure()
    br = wrench_space.epsilon_l1_exact_bracket(ctx.system, x if closed else None)
    ctx.evidence()["epsilon_l1_exact"] = {
        "force_closure": bool(closed),
        "lower": br.lower,
        "upper": br.upper,
        "converged": br.converged,
        "tolerance": wrench_space.EXACT_GAP_TOL,
        "points": br.points,
    }
    return br.lower if br.lower > wrench_space.HULL_INTERIOR_TOL else 0.0


def _volume_linf(ctx: QualityContext) -> float | None:
    v = wrench_space.volume_linf(ctx.system, ctx.cone_edges)
    if v is None:
        from graspcli.quality.minkowski import tile_count

        polytopes = wrench_space.linf_polytopes(ctx.system, ctx.cone_edges)
        count = tile_count(polytopes, ctx.system.p)  # exact Python integer, any size
        ctx.evidence()["volume_linf"] = {
            "status": "declined",
            # beyond 2^53 a JSON number is a float anyway; beyond 1e300 it is reported as 1e300 (a lower bound)
            "face_tuples": count if count < 2**53 else float(min(count, 10**300)),
            "limit": wrench_space.VOLUME_LINF_MAX_TUPLES,
        }
    return v


def bracketed_epsilon_l1(ctx: QualityContext, bracket, points: int) -> None:
    """Record in ``ctx``'s evidence that ε is the lower end of the search's ``bracket`` over ``points`` primitives."""
    ctx.evidence()["epsilon_l1"] = {"status": "bracket", "lower": float(bracket.lower), "upper": float(bracket.upper),
                                    "primitive_wrenches": int(points), "limit": wrench_space.HULL_FALLBACK_MAX_POINTS}


def _epsilon_l1(ctx: QualityContext) -> float:
    W = wrench_space.primitive_wrenches(ctx.system, ctx.cone_edges)
    eps, bracket = wrench_space.epsilon_with_bracket(W)
    if bracket is not None:
        bracketed_epsilon_l1(ctx, bracket, W.shape[0])
    return eps


def epsilon_linf_value(ctx: QualityContext, blocks: list) -> float:
    """ε_∞ of the per-contact primitive ``blocks``; where it is the search's certified lower end, the bracket and the
    vertex enumeration's refused candidate count go into ``ctx``'s evidence."""
    eps, bracket, candidates = wrench_space.epsilon_linf_with_bracket(blocks)
    if bracket is not None:
        ctx.evidence()["epsilon_linf"] = {"status": "bracket", "lower": float(bracket.lower),
                                          "upper": float(bracket.upper), "minkowski_points": int(candidates),
                                          "limit": wrench_space.MINKOWSKI_FALLBACK_MAX_POINTS}
    return eps


def declined_volume_l1(ctx: QualityContext, points: int) -> None:
    """Say in ``ctx``'s evidence why volume_l1 is None: ``points`` primitive wrenches, above the limit."""
    ctx.evidence()["volume_l1"] = {"status": "declined", "primitive_wrenches": int(points),
                                   "limit": wrench_space.VOLUME_L1_MAX_POINTS}


def _volume_l1(ctx: QualityContext) -> float | None:
    W = wrench_space.primitive_wrenches(ctx.system, ctx.cone_edges)
    v = wrench_space.volume_of_primitives(W)
    if v is None:
        declined_volume_l1(ctx, W.shape[0])
    return v


def _analytic_center(ctx: QualityContext) -> float | None:
    closed, x = ctx.closure()
    return algebraic.analytic_center_lb(ctx.system, x if closed else None, ctx.task_matrix, ctx.seed)


def _task(norm: str) -> Metric:
    return lambda ctx: task.task_scale(ctx.system, ctx.cone_edges, norm, ctx.task_matrix, ctx.task_wrenches)


def _external(norm: str) -> Metric:
    return lambda ctx: task.external_margin(ctx.system, ctx.cone_edges, norm)


#: name → (metric, higher is better)
_BASE: dict[str, tuple[Metric, bool]] = {
    # wrench space (linearised cones unless named exact)
    "epsilon_l1": (_epsilon_l1, True),
    "epsilon_linf": (lambda ctx: epsilon_linf_value(ctx, wrench_space.contact_primitives(ctx.system, ctx.cone_edges)),
                     True),
    "volume_l1": (_volume_l1, True),
    "volume_linf": (_volume_linf, True),
    "epsilon_l1_exact": (_epsilon_l1_exact, True),
    # algebraic
    "min_singular": (lambda ctx: algebraic.min_singular(ctx.system), True),
    "isotropy": (lambda ctx: algebraic.isotropy(ctx.system), True),
    "ellipsoid_volume": (lambda ctx: algebraic.ellipsoid_volume(ctx.system), True),
    "psi": (lambda ctx: algebraic.psi(ctx.system), False),
    "analytic_center_lb": (_analytic_center, False),
    # task oriented
    "task_l1": (_task("l1"), True),
    "task_linf": (_task("linf"), True),
    "external_margin_l1": (_external("l1"), True),
    "external_margin_linf": (_external("linf"), True),
    # geometric
    "contact_area": (lambda ctx: geometric.contact_area(ctx.system), True),
    "centroid_distance": (lambda ctx: geometric.centroid_distance(ctx.system), False),
    "max_normal_angle": (lambda ctx: geometric.max_normal_angle(ctx.system), False),
}

#: Friction metrics: the critical friction coefficient and the load held at the friction margin. Registered
#: after every other metric (and p_force_closure), so that the existing table columns keep their order.
_FRICTION: dict[str, tuple[Metric, bool]] = {
    "min_friction": (min_friction, False),
    "margin_load_scale": (lambda ctx: margin_load_scale(ctx.system, ctx.friction_margin, ctx.max_normal_force,
                                                        ctx.evidence().setdefault("margin_load_scale", {})), True),
}

#: Base metrics that need the external wrench to be non-zero.
NEEDS_EXTERNAL_WRENCH: frozenset[str] = frozenset({"external_margin_l1", "external_margin_linf", "margin_load_scale"})

#: Base metrics defined only through the contacts' LMI blocks (no soft-linear).
NEEDS_LMI: frozenset[str] = frozenset({"analytic_center_lb"})


def _robust(name: str) -> Metric:
    metric, higher_is_better = _BASE[name]
    return lambda ctx: robust.robust_metric(ctx, name, metric, higher_is_better)["mean"]


METRICS: dict[str, Metric] = {name: fn for name, (fn, _) in _BASE.items()}
HIGHER_IS_BETTER: dict[str, bool] = {name: hib for name, (_, hib) in _BASE.items()}
BASE_METRICS: tuple[str, ...] = tuple(_BASE)
for _name in BASE_METRICS:
    METRICS[f"robust_{_name}"] = _robust(_name)
    HIGHER_IS_BETTER[f"robust_{_name}"] = HIGHER_IS_BETTER[_name]
METRICS["p_force_closure"] = robust.p_force_closure
HIGHER_IS_BETTER["p_force_closure"] = True
_BASE.update(_FRICTION)
BASE_METRICS += tuple(_FRICTION)
for _name, (_fn, _hib) in _FRICTION.items():
    METRICS[_name], HIGHER_IS_BETTER[_name] = _fn, _hib
for _name in _FRICTION:
    METRICS[f"robust_{_name}"] = _robust(_name)
    HIGHER_IS_BETTER[f"robust_{_name}"] = HIGHER_IS_BETTER[_name]

DEFAULT_METRICS: tuple[str, ...] = ("epsilon_l1", "min_singular", "isotropy", "volume_l1")


def base_metric(name: str) -> str:
    """The base metric behind ``name`` (``robust_X`` → ``X``)."""
    return name[len("robust_"):] if name.startswith("robust_") else name


def is_robust(name: str) -> bool:
    """Whether ``name`` is evaluated over perturbed grasps."""
    return name.startswith("robust_") or name == "p_force_closure"


def evaluate(names: Sequence[str], ctx: QualityContext) -> dict[str, float | None]:
    """Evaluate the named metrics; unknown names raise KeyError with the known list."""
    out: dict[str, float | None] = {}
    for name in names:
        try:
            fn = METRICS[name]
        except KeyError:
            raise KeyError(f"unknown quality metric {name!r}; known: {', '.join(sorted(METRICS))}") from None
        v = fn(ctx)
        out[name] = None if v is None else float(v)
    return out


def rank(qualities: Sequence[dict], metric: str) -> list[int]:
    """Indices of ``qualities`` (one quality dict per grasp), best first by ``metric``.

    Undefined values (missing or None) come last; ties keep the input order.
    """
    sign = -1.0 if HIGHER_IS_BETTER[metric] else 1.0

    def key(i: int):
        v = qualities[i].get(metric)
        return (1, 0.0, i) if v is None else (0, sign * float(v), i)

    return sorted(range(len(qualities)), key=key)


__all__ = [
    "METRICS",
    "HIGHER_IS_BETTER",
    "BASE_METRICS",
    "DEFAULT_METRICS",
    "NEEDS_EXTERNAL_WRENCH",
    "NEEDS_LMI",
    "QualityContext",
    "RobustSettings",
    "base_metric",
    "evaluate",
    "is_robust",
    "rank",
    "WrenchSystem",
]
