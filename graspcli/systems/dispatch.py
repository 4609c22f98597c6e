"""The dispatcher: a validated spec's record → the system module that computes it → its :class:`SystemResult`."""
from __future__ import annotations

from collections.abc import Callable
from typing import Any

from graspcli.errors import Problem, SpecError
from graspcli.systems import cable, grasp, kinematics, legged, sampled, synthesized
from graspcli.systems.result import SystemResult, Table

#: The commands each system runs under; any other is refused with one line naming them.
COMMANDS: dict[str, tuple[str, ...]] = {
    "grasp": ("analyze", "optimize"),
    "legged": ("analyze", "optimize"),
    "cable": ("analyze", "optimize"),
    "kinematics": ("kinematics",),
}


def runner(spec: Any) -> Callable[..., SystemResult]:
    """The ``run(spec, *, command, seed, ...)`` of the module that computes ``spec``.

    A grasp spec goes to :mod:`~graspcli.systems.grasp` (explicit contacts),
    :mod:`~graspcli.systems.sampled` (``sampling:``) or
    :mod:`~graspcli.systems.synthesized` (``synthesis:``).
    """
    if spec.system == "grasp":
        if spec.contacts is not None:
            return grasp.run
        return sampled.run if spec.sampling is not None else synthesized.run
    return {"legged": legged.run, "cable": cable.run, "kinematics": kinematics.run}[spec.system]


def run(spec: Any, *, command: str = "analyze", seed: int | None = None, **extra: Any) -> SystemResult:
    """The :class:`SystemResult` of ``spec`` for ``command`` (``analyze``, ``optimize`` or ``kinematics``).

    ``extra`` carries system-specific inputs of a split run (the candidate
    ``evaluations`` of a sampled grasp spec).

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
    return runner(spec)(spec, command=command, seed=seed, **extra)


__all__ = ["COMMANDS", "run", "runner"]
