"""JSON Schemas (Draft 2020-12) of the files graspcli reads and writes.

The spec and hand schemas are generated from the very pydantic models that
validate those files (:mod:`graspcli.spec.grasp`, ``legged``, ``cable``,
``kinematics``, ``hand``), so an editor that checks a file against them
accepts what ``graspcli validate`` accepts, short of the checks no schema can
express (a normal that is not zero, a mesh that exists, a method that solves
the objective). The ranges of numbers and the lengths of vectors come from the
records their checks read (:class:`~graspcli.spec.schema.NumberRange`,
:class:`~graspcli.spec.schema.VectorRange`); a range that depends on another
value is left to ``validate`` (:data:`RANGES_NOTE`). The report schema is written here by hand: it pins the keys
of contract §4 and their types and lets reports grow (every object admits
further keys); the tests check it against every shipped report.
"""
from __future__ import annotations

from typing import Any

DRAFT = "https://json-schema.org/draft/2020-12/schema"

#: the ``system`` values of specs, in the order the schemas list them (a spec without one is a grasp)
SPEC_SYSTEMS = ("grasp", "legged", "cable", "kinematics")

#: what a spec schema says of its ranges: each number's and vector's own, not those set by another value
RANGES_NOTE = ("Numbers and vectors carry the ranges and lengths `graspcli validate` checks on them; a range set by "
               "another value is checked by validate only: the vector lengths `planar` picks (2 or 3, 3 or 6), "
               "shape sizes after `object.scale`, `torque_length` against the object's reach, the `mu_torsion` of a "
               "torsional model, `sampling.fingers` >= 2 for antipodal sampling, lo <= hi and min <= max pairs.")


def _spec_models() -> dict[str, type]:
    # the models are built on import (a quarter of validate's start-up each): only when a schema is asked for
    from graspcli.spec.cable import CableModel
    from graspcli.spec.grasp import GraspModel
    from graspcli.spec.kinematics import KinematicsModel
    from graspcli.spec.legged import LeggedModel

    return {"grasp": GraspModel, "legged": LeggedModel, "cable": CableModel, "kinematics": KinematicsModel}


def _models_schema(models: list[type]) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """(a ``$ref`` per model, the shared ``$defs``): one definition per model class, names made unique."""
    from pydantic.json_schema import models_json_schema

    refs, top = models_json_schema([(m, "validation") for m in models], ref_template="#/$defs/{model}")
    return [refs[(m, "validation")] for m in models], top.get("$defs", {})


def _system_switch(refs: dict[str, dict[str, Any]]) -> list[dict[str, Any]]:
    """``if system is X then X's schema`` for each system; no ``system`` key means a grasp."""
    out = []
    for system, ref in refs.items():
        cond: dict[str, Any] = {"properties": {"system": {"const": system}}}
        if system != "grasp":
            cond["required"] = ["system"]
        out.append({"if": cond, "then": ref})
    return out


def spec_schema(system: str | None = None) -> dict[str, Any]:
    """The JSON Schema of a spec file; of one ``system``'s specs, or of any spec (chosen by its ``system`` key).

    Raises
    ------
    ValueError
        ``system`` is not one of :data:`SPEC_SYSTEMS`.
    """
    models = _spec_models()
    if system is not None and system not in models:
        raise ValueError(f"unknown system {system!r}; expected one of {', '.join(models)}")
    chosen = {system: models[system]} if system else models
    refs, defs = _models_schema(list(chosen.values()))
    title = f"graspcli {system} spec" if system else "graspcli spec"
    head: dict[str, Any] = {"$schema": DRAFT, "title": title}
    if system:
        return {**head, "description": RANGES_NOTE, **refs[0], "$defs": defs}
    return {
        **head,
        "description": f"A graspcli spec: its `system` key (default grasp) chooses the schema it follows. {RANGES_NOTE}",
        "type": "object",
        "properties": {"system": {"enum": list(SPEC_SYSTEMS)}},
        "allOf": _system_switch(dict(zip(chosen, refs))),
        "$defs": defs,
    }


def hand_schema() -> dict[str, Any]:
    """The JSON Schema of a hand file (``hands/*.yaml``, contract §2.4)."""
    from graspcli.spec.hand import HandModel

    refs, defs = _models_schema([HandModel])
    return {"$schema": DRAFT, "title": "graspcli hand", **refs[0], "$defs": defs}


# -- reports ------------------------------------------------------------------

_NUM = {"type": "number"}
_VEC = {"type": "array", "items": _NUM}
_MAT = {"type": "array", "items": _VEC}
_NUM_OR_NULL = {"type": ["number", "null"]}
_OPEN = {"type": "object"}


def _obj(required: list[str], **props: Any) -> dict[str, Any]:
    """An object with these typed ``props`` (``required`` of them present) that admits further keys."""
    return {"type": "object", "required": required, "properties": props}


def _objective_names() -> list[str]:
    from graspcli.spec.names import OBJECTIVES
    from graspcli.spec.objectives import REPORT_NAMES

    names = list(OBJECTIVES)
    for table in REPORT_NAMES.values():
        names.extend(n for n in table.values() if n not in names)
    return names


def _forces() -> dict[str, Any]:
    return _obj(
        ["objective", "status", "value"],
        objective={"enum": _objective_names(), "description": "the core's objective name (a cable report's Σ t: min_sum)"},
        method={"type": ["string", "null"]},
        status={"enum": ["optimal", "infeasible", "failed"]},
        value={**_NUM_OR_NULL, "description": "the objective's value (null unless optimal)"},
        contact_forces={**_MAT, "description": "per contact, the force in the object frame [N]"},
        contact_moments={"type": "array", "items": _NUM_OR_NULL, "description": "per contact, mn about the normal [N·m]"},
        normal_forces={**_VEC, "description": "per contact, fn [N]"},
        friction_use={"type": "array", "items": _NUM_OR_NULL, "description": "per contact, the cone's use in [0, 1]"},
        residual={**_NUM, "description": "‖G x + w_ext‖ [N, N·m]"},
        x=_VEC,
        certificate=_OPEN,
        foot_forces=_MAT,
        tensions={**_VEC, "description": "cable tensions in cable order [N]"},
        torques={"type": ["object", "array"], "description": "joint torques tau = J^T f, per foot or finger [N·m or N]"},
        message={"type": "string"},
    )


def _contact() -> dict[str, Any]:
    return _obj(["position", "normal", "model", "mu"], position=_VEC, normal=_VEC,
                model={"enum": ["frictionless", "point", "soft", "soft-linear"]}, mu=_NUM, mu_torsion=_NUM,
                name={"type": "string"})


def _grasp() -> dict[str, Any]:
    return _obj(["id", "contacts"], id={"type": "integer"}, contacts={"type": "array", "items": {"$ref": "#/$defs/contact"}},
                force_closure={"type": "boolean"}, closure_margin=_NUM, certificate=_OPEN,
                quality={"type": "object", "additionalProperties": _NUM_OR_NULL},
                forces={"$ref": "#/$defs/forces"})


def report_schema(system: str | None = None) -> dict[str, Any]:
    """The JSON Schema of ``NAME.report.json`` (contract §4); of one ``system``'s reports, or of any report.

    A failed report (``status: failed``) holds the common keys and an ``error``
    message; an ``ok`` report also holds its system's keys.

    Raises
    ------
    ValueError
        ``system`` is not one of :data:`SPEC_SYSTEMS`.
    """
    from graspcli import REPORT_FORMAT

    if system is not None and system not in SPEC_SYSTEMS:
        raise ValueError(f"unknown system {system!r}; expected one of {', '.join(SPEC_SYSTEMS)}")
    wrench = {"external_wrench": _VEC, "center_of_mass": _VEC, "torque_length": _NUM_OR_NULL}
    by_system = {
        "grasp": _obj(["grasps", "external_wrench", "center_of_mass", "torque_length"],
                      grasps={"type": "array", "items": {"$ref": "#/$defs/grasp"}}, **wrench),
        "legged": _obj(["forces", "external_wrench"], forces={"$ref": "#/$defs/forces"}, feet={"type": "array"},
                       stability_margin=_NUM_OR_NULL, **wrench),
        "cable": _obj(["forces", "cables", "external_wrench"], forces={"$ref": "#/$defs/forces"},
                      cables={"type": "array"}, workspace=_OPEN, **wrench),
        "kinematics": _obj([], rolling=_OPEN, manipulation=_OPEN, synergies=_OPEN),
    }
    systems = [system] if system else list(SPEC_SYSTEMS)
    ok_rules = [{"if": {"properties": {"system": {"const": s}, "status": {"const": "ok"}}},
                 "then": by_system[s]} for s in systems]
    return {
        "$schema": DRAFT,
        "title": f"graspcli {system} report" if system else "graspcli report",
        "description": "NAME.report.json: strict JSON (no NaN or Infinity), SI units; further keys may be added.",
        "type": "object",
        "required": ["format", "name", "spec", "system", "status"],
        "properties": {
            "format": {"const": REPORT_FORMAT},
            "name": {"type": ["string", "null"]},
            "spec": {"type": "string"},
            "system": {"enum": systems},
            "status": {"enum": ["ok", "failed"]},
            "command": {"enum": ["analyze", "optimize", "kinematics"]},
            "error": {"type": "string"},
            "warnings": {"type": "array", "items": {"type": "string"}},
        },
        "allOf": [{"if": {"properties": {"status": {"const": "failed"}}}, "then": {"required": ["error"]}}, *ok_rules],
        "$defs": {"forces": _forces(), "contact": _contact(), "grasp": _grasp()},
    }
