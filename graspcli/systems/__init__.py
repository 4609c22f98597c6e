"""Systems: map a validated spec onto wrench systems and results onto report fields.

``run(spec, command, seed)`` dispatches on the record's ``system``; each
system module exposes ``run(spec, *, command, seed) -> dict`` returning the
report body (contract §4) and never touches files.
"""
from __future__ import annotations

from importlib import import_module
from typing import Any

from graspcli.errors import Problem, SpecError

#: A system returns a hardware profile (a grasp naming a hand) under this key
#: of its report dict; the batch runner pops it and writes NAME.profile.yaml.
PROFILE_KEY = "_profile"

#: system name → module exposing run(spec, *, command, seed)
RUNNERS: dict[str, str] = {
    "grasp": "graspcli.systems.grasp",
    "legged": "graspcli.systems.legged",
    "cable": "graspcli.systems.cable",
    "kinematics": "graspcli.systems.kinematics",
}

#: The commands each system runs under; any other is refused with one line naming them.
COMMANDS: dict[str, tuple[str, ...]] = {
    "grasp": ("analyze", "optimize"),
    "legged": ("analyze", "optimize"),
    "cable": ("analyze", "optimize"),
    "kinematics": ("kinematics",),
}


def run(spec: Any, *, command: str = "analyze", seed: int | None = None, **extra: Any) -> dict:
    """The report dict of ``spec`` for ``command`` (``analyze``, ``optimize`` or ``kinematics``).

    ``extra`` carries system-specific inputs of a split run (e.g. the
    candidate ``evaluations`` of a sampled grasp spec).

    Raises
    ------
    SpecError
        When the spec's system does not run under ``command`` (an input
        error: the line names the command that runs it).
    """
    allowed = COMMANDS[spec.system]
    if command not in allowed:
        runs = " or ".join(f"'graspcli {c}'" for c in allowed)
        raise SpecError(Problem(spec.source.path, "system",
                                f"a {spec.system!r} spec runs with {runs}, not 'graspcli {command}'"))
    return import_module(RUNNERS[spec.system]).run(spec, command=command, seed=seed, **extra)


__all__ = ["RUNNERS", "COMMANDS", "PROFILE_KEY", "run"]
