"""Checks shared by the legged and cable specs (the ``forces:`` section, names)."""
from __future__ import annotations

import difflib
from collections.abc import Mapping, Sequence

from graspcli.errors import Problem
from graspcli.spec.schema import _fmt


def check_objective(
    objective: str,
    method: str | None,
    allowed: Sequence[str],
    path: str,
    problems: list[Problem],
    aliases: Mapping[str, str] | None = None,
    *,
    cable: bool = True,
) -> None:
    """``forces.objective`` must be one of ``allowed`` (or an alias of one); ``forces.method`` must exist and solve it.

    The aliases of :mod:`graspcli.spec.objectives` (``min_sum`` for
    ``min_normal_sum``, ...) are accepted for every system; ``aliases`` adds
    others. ``cable=False`` refuses the cable-only objectives. A method that
    does not solve the objective is answered with the methods that do.
    """
    from graspcli.spec.names import CABLE_ONLY_OBJECTIVES, METHOD_OBJECTIVES, methods_for
    from graspcli.spec.objectives import OBJECTIVE_ALIASES, canonical_objective

    core = (aliases or {}).get(objective) or canonical_objective(objective)
    if not cable:
        if core in CABLE_ONLY_OBJECTIVES:
            rest = [o for o in allowed if o not in CABLE_ONLY_OBJECTIVES]
            problems.append(Problem(path, "forces.objective", f"objective {objective!r} is for cable robots "
                                    f"(frictionless force sources); expected one of {', '.join(rest)}"))
            return
        allowed = [o for o in allowed if o not in CABLE_ONLY_OBJECTIVES]
    if core not in allowed:
        near = difflib.get_close_matches(objective, [*allowed, *OBJECTIVE_ALIASES], n=1)
        hint = f" (did you mean {near[0]!r}?)" if near else ""
        problems.append(Problem(path, "forces.objective", f"unknown objective {_fmt(objective, 80)}; expected one of {', '.join(allowed)}{hint}"))
        return
    if method is None:
        return
    solves = METHOD_OBJECTIVES.get(method)
    if solves is None:
        problems.append(Problem(path, "forces.method", f"unknown method {_fmt(method, 80)}; available: {', '.join(METHOD_OBJECTIVES)}"))
    elif core not in solves:
        problems.append(Problem(path, "forces.method", f"method {method!r} does not solve {objective!r} (it solves "
                                f"{', '.join(solves)}); methods that do: {', '.join(methods_for(core)) or 'none'}"))


def check_unique(names: Sequence[str], where: str, path: str, problems: list[Problem]) -> None:
    """Each name once: ``where[i].name`` is reported for every repeat."""
    seen: dict[str, int] = {}
    for i, n in enumerate(names):
        if n in seen:
            problems.append(Problem(path, f"{where}[{i}].name", f"name {n!r} is already used by {where}[{seen[n]}]"))
        else:
            seen[n] = i
