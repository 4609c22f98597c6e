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
    """``forces.objective`` must be one of ``allowed``; ``forces.method`` must exist and solve it.

    ``aliases`` maps a spec's name of an objective to the force program's
    (e.g. a cable's ``min_sum`` is ``min_normal_sum``); ``cable=False``
    refuses the cable-only objectives.
    """
    from graspcli.forces.program import CABLE_ONLY_OBJECTIVES
    from graspcli.forces.methods import METHODS

    if not cable:
        if objective in CABLE_ONLY_OBJECTIVES:
            rest = [o for o in allowed if o not in CABLE_ONLY_OBJECTIVES]
            problems.append(Problem(path, "forces.objective", f"objective {objective!r} is for cable robots "
                                    f"(frictionless force sources); expected one of {', '.join(rest)}"))
            return
        allowed = [o for o in allowed if o not in CABLE_ONLY_OBJECTIVES]
    if objective not in allowed:
        near = difflib.get_close_matches(objective, list(allowed), n=1)
        hint = f" (did you mean {near[0]!r}?)" if near else ""
        problems.append(Problem(path, "forces.objective", f"unknown objective {_fmt(objective, 80)}; expected one of {', '.join(allowed)}{hint}"))
        return
    if method is None:
        return
    entry = METHODS.get(method)
    program_objective = (aliases or {}).get(objective, objective)
    if entry is None:
        problems.append(Problem(path, "forces.method", f"unknown method {_fmt(method, 80)}; available: {', '.join(METHODS)}"))
    elif program_objective not in entry.objectives:
        problems.append(Problem(path, "forces.method", f"method {method!r} does not solve {objective!r} (it solves {', '.join(entry.objectives)})"))


def check_unique(names: Sequence[str], where: str, path: str, problems: list[Problem]) -> None:
    """Each name once: ``where[i].name`` is reported for every repeat."""
    seen: dict[str, int] = {}
    for i, n in enumerate(names):
        if n in seen:
            problems.append(Problem(path, f"{where}[{i}].name", f"name {n!r} is already used by {where}[{seen[n]}]"))
        else:
            seen[n] = i
