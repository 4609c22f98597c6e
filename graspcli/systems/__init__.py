"""Systems: map a validated spec onto wrench systems and results onto report fields.

``run(spec, command, seed)`` dispatches on the record's ``system``; each
system module exposes ``run(spec, *, command, seed) -> dict`` returning the
report body (contract §4) and never touches files.
"""
from __future__ import annotations

from importlib import import_module
from typing import Any

#: A system returns a hardware profile (a grasp naming a hand) under this key
#: of its report dict; the batch runner pops it and writes NAME.profile.yaml.
PROFILE_KEY = "_profile"

#: system name → module exposing run(spec, *, command, seed)
RUNNERS: dict[str, str] = {
    "grasp": "graspcli.systems.grasp",
    "legged": "graspcli.systems.legged",
    "cable": "graspcli.systems.cable",
}


def run(spec: Any, *, command: str = "analyze", seed: int | None = None, **extra: Any) -> dict:
    """The report dict of ``spec`` for ``command`` (``analyze`` or ``optimize``).

    ``extra`` carries system-specific inputs of a split run (e.g. the
    candidate ``evaluations`` of a sampled grasp spec).
    """
    return import_module(RUNNERS[spec.system]).run(spec, command=command, seed=seed, **extra)


__all__ = ["RUNNERS", "PROFILE_KEY", "run"]
