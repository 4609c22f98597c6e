"""Objective names, the same words for every system.

The force core knows each objective by one name (:data:`graspcli.forces.program.OBJECTIVES`).
A spec of any system may also use an alias (:data:`OBJECTIVE_ALIASES`): ``min_sum`` is Σ fn
for a grasp's contacts, a robot's feet and a cable robot's tensions alike. A record holds the
canonical name, and a report writes the name its system uses for it (:func:`report_name`): the
core's name, except that a cable robot's Σ fn is its tension sum ``min_sum`` (the normal force of
a cable is its tension).
"""
from __future__ import annotations

#: alias → the core's name; accepted in every system's ``forces.objective``
OBJECTIVE_ALIASES: dict[str, str] = {
    "min_sum": "min_normal_sum",
    "min_max": "min_max_normal",
}

#: system → {core name: the name its reports give it}, where that differs from the core's
REPORT_NAMES: dict[str, dict[str, str]] = {
    "cable": {"min_normal_sum": "min_sum"},
}


def canonical_objective(name: str) -> str:
    """The force core's name of objective ``name`` (an alias resolved; anything else unchanged)."""
    return OBJECTIVE_ALIASES.get(name, name)


def report_name(name: str, system: str) -> str:
    """What a ``system`` report calls the objective ``name`` (an alias or the core's name)."""
    core = canonical_objective(name)
    return REPORT_NAMES.get(system, {}).get(core, core)


def aliases_of(core: str) -> tuple[str, ...]:
    """The aliases of the core's objective ``core``, in table order."""
    return tuple(a for a, c in OBJECTIVE_ALIASES.items() if c == core)
