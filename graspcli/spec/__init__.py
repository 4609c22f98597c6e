"""Specs in: YAML → validated frozen records, every error located.

``load_spec(path)`` reads one spec file and returns the record of its
``system`` (grasp, legged, cable, kinematics), or raises :class:`~graspcli.errors.SpecError`
with one problem per line.
"""
from __future__ import annotations

import difflib
from importlib import import_module
from pathlib import Path
from typing import Any

from graspcli.errors import Problem, SpecError
from graspcli.spec.yamlio import load_yaml_digest, read_spec_bytes

#: system name → "module:function" taking (raw dict, path, sha256)
SYSTEMS: dict[str, str] = {
    "grasp": "graspcli.spec.grasp:load_grasp",
    "legged": "graspcli.spec.legged:load_legged",
    "cable": "graspcli.spec.cable:load_cable",
    "kinematics": "graspcli.spec.kinematics:load_kinematics",
}


def load_spec(path: str | Path) -> Any:
    """Read and validate one spec file; the record type depends on ``system``."""
    p = str(path)
    raw, sha = load_yaml_digest(path)
    if raw.get("name") is None:  # the report name is the file's stem: it must fit the output files' names
        from graspcli.spec.schema import check_name_length

        try:
            check_name_length(Path(p).stem)
        except ValueError as exc:
            raise SpecError(Problem(p, "name", f"the file's stem is too long for a report name; set 'name:' ({exc})")) from None
    system = raw.get("system", "grasp")
    if not isinstance(system, str) or system not in SYSTEMS:
        from graspcli.spec.schema import _fmt

        msg = f"expected one of {', '.join(repr(s) for s in SYSTEMS)}; got {_fmt(system)}"
        if isinstance(system, str):
            near = difflib.get_close_matches(system, list(SYSTEMS), n=1)
            if near:
                msg += f" (did you mean {near[0]!r}?)"
        raise SpecError(Problem(p, "system", msg))
    mod, fn = SYSTEMS[system].split(":")
    try:
        return getattr(import_module(mod), fn)(raw, p, sha)
    except SpecError as exc:
        raise exc.with_path(p) from None
    except (OverflowError, RecursionError, FloatingPointError) as exc:
        # numbers beyond what the checks bound; the limits should catch them first
        raise SpecError(Problem(p, "", f"a value is out of range: {type(exc).__name__}: {str(exc)[:200]}")) from None


__all__ = ["load_spec", "read_spec_bytes", "SYSTEMS"]
