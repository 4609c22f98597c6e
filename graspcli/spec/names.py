"""The words a spec may use for the core's objectives, force methods and quality metrics.

Validation checks a spec's ``forces.objective``, ``forces.method`` and
``analysis.quality`` against these names without importing the numerical
core: importing :mod:`graspcli.forces` and :mod:`graspcli.quality` (and the
wrench, conic and closure packages under them) is a sixth of ``graspcli
validate``'s start-up, and validating needs the names only. The core's
registries stay the one definition of what each name does
(:data:`graspcli.forces.program.OBJECTIVES`, :data:`graspcli.forces.methods.METHODS`,
:data:`graspcli.quality.METRICS`); ``tests/spec/test_names.py`` holds every
table here equal to them, order included (the order is the one error
messages list them in), so a name added to the core fails that test until
it is named here too.
"""
from __future__ import annotations

#: The force objectives, in the order :data:`graspcli.forces.program.OBJECTIVES` lists them.
OBJECTIVES: tuple[str, ...] = (
    "min_normal_sum", "min_max_normal", "min_norm", "closed_form", "analytic_center", "barrier", "internal_scaling",
)

#: Objectives for cable robots only (:data:`graspcli.forces.program.CABLE_ONLY_OBJECTIVES`).
CABLE_ONLY_OBJECTIVES: tuple[str, ...] = ("closed_form",)

_LMI = ("analytic_center", "barrier")

#: method → the objectives it solves, in the order of :data:`graspcli.forces.methods.METHODS`.
METHOD_OBJECTIVES: dict[str, tuple[str, ...]] = {
    "clarabel": ("min_normal_sum", "min_max_normal", "min_norm", "analytic_center"),
    "newton": _LMI,
    "interior_point": _LMI,
    "dikin": _LMI,
    "gradient_flow": _LMI,
    "batched": ("min_normal_sum", "min_norm", *_LMI),
    "generalized_inverse": ("internal_scaling",),
    "closed_form": ("closed_form",),
}


def methods_for(objective: str) -> list[str]:
    """Names of the methods that solve ``objective`` (:func:`graspcli.forces.methods.methods_for`)."""
    return [m for m, objectives in METHOD_OBJECTIVES.items() if objective in objectives]


#: The base metrics every robust_X is made of, in registry order (:data:`graspcli.quality.BASE_METRICS`
#: without the friction metrics, which are registered after p_force_closure).
_BASE: tuple[str, ...] = (
    "epsilon_l1", "epsilon_linf", "volume_l1", "volume_linf", "epsilon_l1_exact",
    "min_singular", "isotropy", "ellipsoid_volume", "psi", "analytic_center_lb",
    "task_l1", "task_linf", "external_margin_l1", "external_margin_linf",
    "contact_area", "centroid_distance", "max_normal_angle",
)
_FRICTION: tuple[str, ...] = ("min_friction", "margin_load_scale")

#: Every metric name, in the order of :data:`graspcli.quality.METRICS`.
METRICS: tuple[str, ...] = (
    *_BASE, *(f"robust_{m}" for m in _BASE), "p_force_closure", *_FRICTION, *(f"robust_{m}" for m in _FRICTION),
)

#: The metrics of a spec that names none (:data:`graspcli.quality.DEFAULT_METRICS`).
DEFAULT_METRICS: tuple[str, ...] = ("epsilon_l1", "min_singular", "isotropy", "volume_l1")

#: Base metrics that need a non-zero external wrench (:data:`graspcli.quality.NEEDS_EXTERNAL_WRENCH`).
NEEDS_EXTERNAL_WRENCH: frozenset[str] = frozenset({"external_margin_l1", "external_margin_linf", "margin_load_scale"})

#: Base metrics defined only through the contacts' LMI blocks (:data:`graspcli.quality.NEEDS_LMI`).
NEEDS_LMI: frozenset[str] = frozenset({"analytic_center_lb"})


def base_metric(name: str) -> str:
    """The base metric behind ``name`` (``robust_X`` → ``X``), as :func:`graspcli.quality.base_metric`."""
    return name[len("robust_"):] if name.startswith("robust_") else name
