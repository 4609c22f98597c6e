"""Specs in: YAML → validated frozen records, every error located.

``load_spec(path)`` reads one spec file and returns the record of its
``system`` (grasp, legged, cable, kinematics), or raises :class:`~graspcli.errors.SpecError`
with one problem per line.
"""
from __future__ import annotations

import difflib
from collections.abc import Callable
from pathlib import Path
from typing import Any

from graspcli.errors import Problem, SpecError
from graspcli.spec.yamlio import load_yaml_digest, read_spec_bytes


# Each system's schema is imported when a spec of that system is read: building the pydantic models of
# the other three costs about a quarter of ``graspcli validate``'s start-up on a grasp spec (measured
# with ``python -X importtime``), so the loaders are plain function-level imports, not module-level ones.

def _load_grasp(raw: dict[str, Any], path: str, sha: str) -> Any:
    """Validate a ``system: grasp`` document (see :func:`graspcli.spec.grasp.load_grasp`)."""
    from graspcli.spec.grasp import load_grasp

    return load_grasp(raw, path, sha)


def _load_legged(raw: dict[str, Any], path: str, sha: str) -> Any:
    """Validate a ``system: legged`` document (see :func:`graspcli.spec.legged.load_legged`)."""
    from graspcli.spec.legged import load_legged

    return load_legged(raw, path, sha)


def _load_cable(raw: dict[str, Any], path: str, sha: str) -> Any:
    """Validate a ``system: cable`` document (see :func:`graspcli.spec.cable.load_cable`)."""
    from graspcli.spec.cable import load_cable

    return load_cable(raw, path, sha)


def _load_kinematics(raw: dict[str, Any], path: str, sha: str) -> Any:
    """Validate a ``system: kinematics`` document (see :func:`graspcli.spec.kinematics.load_kinematics`)."""
    from graspcli.spec.kinematics import load_kinematics

    return load_kinematics(raw, path, sha)


#: system name → loader taking (raw mapping, file path, sha256 of the file's bytes) and returning its record
SYSTEMS: dict[str, Callable[[dict[str, Any], str, str], Any]] = {
    "grasp": _load_grasp,
    "legged": _load_legged,
    "cable": _load_cable,
    "kinematics": _load_kinematics,
}


def load_spec(path: str | Path) -> Any:
    """Read and validate one spec file; the record type depends on its ``system`` key.

    Parameters
    ----------
    path : the YAML spec file.

    Returns
    -------
    GraspSpec, LeggedSpec, CableSpec or KinematicsSpec, by ``system`` (default ``grasp``).

    Raises
    ------
    SpecError
        every problem found, each with the file and its field path (``system``, ``name`` when the
        spec has no ``name:`` and the file's stem cannot be a report name, ``contacts[2].normal``, ...).
    """
    p = str(path)
    raw, sha = load_yaml_digest(path)
    if "fingers" in raw and "system" not in raw:  # no spec has fingers: at the top, every hand file does
        raise SpecError(Problem(p, "", "this is a hand file (it has fingers:), not a spec; name it from a spec's hand:"))
    if raw.get("name") is None:  # the report name is the file's stem: it passes a name:'s checks, before any work
        from graspcli.spec.schema import stem_problem

        problem = stem_problem(p)
        if problem is not None:
            raise SpecError(problem)
    system = raw.get("system", "grasp")
    if not isinstance(system, str) or system not in SYSTEMS:
        from graspcli.spec.schema import _fmt

        msg = f"expected one of {', '.join(repr(s) for s in SYSTEMS)}; got {_fmt(system)}"
        if isinstance(system, str):
            near = difflib.get_close_matches(system, list(SYSTEMS), n=1)
            if near:
                msg += f" (did you mean {near[0]!r}?)"
        raise SpecError(Problem(p, "system", msg))
    try:
        return SYSTEMS[system](raw, p, sha)
    except SpecError as exc:
        raise exc.with_path(p) from None
    except (OverflowError, RecursionError, FloatingPointError) as exc:
        # numbers beyond what the checks bound; the limits should catch them first
        raise SpecError(Problem(p, "", f"a value is out of range: {type(exc).__name__}: {str(exc)[:200]}")) from None


__all__ = ["load_spec", "read_spec_bytes", "SYSTEMS"]
