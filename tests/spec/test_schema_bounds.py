"""The spec schema states the ranges `graspcli validate` checks on each field, and no other.

Three checks: named fields carry their bounds in ``graspcli schema spec``; every bound the schema states
agrees with validation at its edge (a drift test: each bounded field is set to values at, just inside and
just outside each bound, and JSON Schema's verdict on the field must be the loader's); and shipped specs
pass the schema while specs with a value out of range fail both.
"""
from __future__ import annotations

import copy
import functools
import math
from pathlib import Path
from typing import Any

import pytest
import yaml

from graspcli.errors import SpecError
from graspcli.spec import SYSTEMS
from graspcli.spec.json_schema import SPEC_SYSTEMS, spec_schema
from graspcli.tol import (MAX_ABS_NUMBER, MAX_CANDIDATES, MAX_CONE_EDGES, MAX_CONTACTS, MAX_LENGTH, MAX_MASS, MAX_MU,
                          MIN_MU, MIN_SIZE, MAX_WORKSPACE_POINTS)

from conftest import SPECS

jsonschema = pytest.importorskip("jsonschema")

BOUND_KEYS = ("minimum", "exclusiveMinimum", "maximum", "exclusiveMaximum")


@functools.cache
def schema_of(system: str) -> dict[str, Any]:
    return spec_schema(system)


def resolve(s: dict[str, Any], root: dict[str, Any]) -> dict[str, Any]:
    while "$ref" in s:
        s = root["$defs"][s["$ref"].rsplit("/", 1)[-1]]
    return s


def branches(s: dict[str, Any], root: dict[str, Any]) -> list[dict[str, Any]]:
    """The non-null alternatives of ``s`` (an Optional's anyOf, a weight's number-vector-matrix), resolved."""
    s = resolve(s, root)
    if "anyOf" in s and "type" not in s:
        return [b for alt in s["anyOf"] for b in branches(alt, root)]
    return [] if s.get("type") == "null" else [s]


def field_schema(system: str, path: str) -> dict[str, Any]:
    """The (non-null) schema of ``path`` (``sampling.candidates``, ``contacts[].mu``) in ``system``'s spec schema."""
    root = schema_of(system)
    s = resolve(root, root)
    for key in path.split("."):
        many = key.endswith("[]")
        (s,) = [b for b in branches(s, root) if b.get("type") == "object"]
        s = s["properties"][key.removesuffix("[]")]
        if many:
            (s,) = [b for b in branches(s, root) if b.get("type") == "array"]
            s = s["items"]
    (s,) = branches(s, root)
    return s


# -- 1. named fields state their bounds ---------------------------------------------------------------------

STATED = [
    ("grasp", "sampling.candidates", {"type": "integer", "minimum": 1, "maximum": MAX_CANDIDATES}),
    ("grasp", "sampling.keep", {"type": "integer", "minimum": 1, "maximum": MAX_CANDIDATES}),
    ("grasp", "sampling.fingers", {"type": "integer", "minimum": 1, "maximum": MAX_CONTACTS}),
    ("grasp", "sampling.seed", {"type": "integer", "minimum": 0, "maximum": 2**63 - 1}),
    ("grasp", "sampling.finger_radius", {"type": "number", "minimum": 0, "maximum": MAX_LENGTH}),
    ("grasp", "analysis.cone_edges", {"type": "integer", "minimum": 3, "maximum": MAX_CONE_EDGES}),
    ("grasp", "analysis.robust.quantile", {"type": "number", "exclusiveMinimum": 0, "maximum": 0.5}),
    ("grasp", "analysis.robust.samples", {"type": "integer", "minimum": 1}),
    ("grasp", "defaults.mu", {"type": "number", "minimum": MIN_MU, "maximum": MAX_MU}),
    ("grasp", "contacts[].mu", {"type": "number", "minimum": MIN_MU, "maximum": MAX_MU}),
    ("grasp", "contacts[].mu_torsion", {"type": "number", "minimum": 0, "maximum": MAX_LENGTH}),
    ("grasp", "object.mass", {"type": "number", "exclusiveMinimum": 0, "maximum": MAX_MASS}),
    ("grasp", "object.scale", {"type": "number", "exclusiveMinimum": 0, "maximum": MAX_LENGTH}),
    ("grasp", "object.normal_tolerance", {"type": "number", "exclusiveMinimum": 0, "maximum": 180}),
    ("grasp", "forces.max_normal_force", {"type": "number", "exclusiveMinimum": 0, "maximum": MAX_ABS_NUMBER}),
    ("grasp", "forces.friction_margin", {"type": "number", "exclusiveMinimum": 0, "maximum": 1}),
    ("grasp", "synthesis.max_iterations", {"type": "integer", "minimum": 1}),
    ("legged", "body.mass", {"type": "number", "exclusiveMinimum": 0, "maximum": MAX_MASS}),
    ("legged", "feet[].mu", {"type": "number", "minimum": MIN_MU}),
    ("legged", "forces.min_normal_force", {"type": "number", "minimum": 0}),
    ("cable", "cables[].min_tension", {"type": "number", "minimum": 0, "maximum": MAX_ABS_NUMBER}),
    ("cable", "cables[].max_tension", {"type": "number", "exclusiveMinimum": 0}),
    ("cable", "pose.angle", {"type": "number", "minimum": -MAX_ABS_NUMBER, "maximum": MAX_ABS_NUMBER}),
    ("cable", "workspace.cable_diameter", {"type": "number", "minimum": 0}),
    ("kinematics", "rolling.step", {"type": "number", "exclusiveMinimum": 0}),
    ("kinematics", "synergies.components", {"type": "integer", "minimum": 1}),
    ("kinematics", "contacts[].mu", {"type": "number", "minimum": MIN_MU, "maximum": MAX_MU}),
]

STATED_VECTORS = [
    ("grasp", "contacts[].position", {"minItems": 2, "maxItems": 3}, {"minimum": -MAX_LENGTH, "maximum": MAX_LENGTH}),
    ("grasp", "contacts[].normal", {"minItems": 2, "maxItems": 3}, {"minimum": -MAX_ABS_NUMBER}),
    ("grasp", "contacts[].size", {"minItems": 2, "maxItems": 2}, {"minimum": MIN_SIZE, "maximum": MAX_LENGTH}),
    ("grasp", "contacts[].edge", {"minItems": 3, "maxItems": 3}, {}),
    ("grasp", "object.center_of_mass", {"minItems": 2, "maxItems": 3}, {"minimum": -MAX_LENGTH}),
    ("grasp", "object.shape.box", {"minItems": 2, "maxItems": 3}, {"exclusiveMinimum": 0}),
    ("grasp", "object.shape.cylinder", {"minItems": 2, "maxItems": 2}, {"exclusiveMinimum": 0}),
    ("grasp", "task.gravity", {"minItems": 2, "maxItems": 3}, {"minimum": -MAX_LENGTH}),
    ("grasp", "contacts[].torque_limits", {"minItems": 1}, {}),
    ("legged", "feet[].torque_limits", {}, {"minItems": 2, "maxItems": 2}),
    ("cable", "pose.rpy", {"minItems": 3, "maxItems": 3}, {}),
    ("cable", "cables[].anchor", {"minItems": 2, "maxItems": 3}, {"minimum": -MAX_LENGTH, "maximum": MAX_LENGTH}),
    ("kinematics", "rolling.finger.ellipsoid", {"minItems": 3, "maxItems": 3}, {"exclusiveMinimum": 0}),
    ("kinematics", "rolling.start.finger", {"minItems": 2, "maxItems": 2}, {}),
]


@pytest.mark.parametrize("system,path,bounds", STATED, ids=lambda x: x if isinstance(x, str) else "")
def test_the_schema_states_a_numbers_range(system, path, bounds):
    s = field_schema(system, path)
    assert {k: s.get(k) for k in bounds} == bounds, s


@pytest.mark.parametrize("system,path,shape,entries", STATED_VECTORS, ids=lambda x: x if isinstance(x, str) else "")
def test_the_schema_states_a_vectors_lengths_and_entries(system, path, shape, entries):
    s = field_schema(system, path)
    assert s["type"] == "array"
    assert {k: s.get(k) for k in shape} == shape, s
    assert {k: s["items"].get(k) for k in entries} == entries, s


def test_wrenches_are_three_or_six_numbers_and_grid_axes_lo_hi_count():
    wrench = field_schema("grasp", "task.wrench")
    assert wrench["anyOf"] == [{"minItems": 3, "maxItems": 3}, {"minItems": 6, "maxItems": 6}]
    axis = field_schema("cable", "workspace.grid.x")
    assert axis["items"] is False and [e["type"] for e in axis["prefixItems"]] == ["number", "number", "integer"]
    assert axis["prefixItems"][2] == {"type": "integer", "minimum": 1, "maximum": MAX_WORKSPACE_POINTS}
    limit = field_schema("grasp", "contacts[].torque_limits")["items"]["items"]
    assert limit["type"] == ["number", "null"]  # null: no limit on that side


def test_the_schema_says_where_ranges_set_by_another_value_are_checked():
    for system in (None, *SPEC_SYSTEMS):
        text = spec_schema(system)["description"]
        assert "checked by validate only" in text and "mu_torsion" in text and "planar" in text


# -- 2. every stated bound is validation's, at its edge --------------------------------------------------------

#: base documents of each system, the cheapest to load first; the drift test sets a field in the first one that
#: holds its section (and whose loading then agrees with the schema at every edge)
BASES = {
    "grasp": ["mls-soft-box", "patch-pad-box", "planar-disk-three-point", "cube-four-point", "box-friction-margin",
              "mls-scara-box", "sampling/box-antipodal", "sampling/ellipsoid-synthesis", "sampling/cylinder-antipodal",
              "sampling/polyhedron-surface", "cylinder-three-soft", "sampling/box-revolute-gripper"],
    "legged": ["quadruped-stand", "legged-biped-patch", "quadruped-friction-margin", "hexapod-slope"],
    "cable": ["planar-four-cable", "cable-planar-capacity", "cable-eight-orientation", "eight-cable-crossed"],
    "kinematics": ["kinematics/sphere-on-sphere", "kinematics/ellipsoid-on-torus", "kinematics/sphere-on-plane",
                   "kinematics/mls-scara-box-roll", "kinematics/anthropomorphic-synergies"],
}

#: further bases: a shipped spec with sections it lacks ({path: value} set on a copy), for the fields no shipped
#: spec holds
VARIANTS = {
    "grasp": [
        ("mls-soft-box", {"analysis.robust": {"samples": 10}, "object.surface_tolerance": 0.001,
                          "object.normal_tolerance": 30.0, "object.torque_length": 0.05, "object.center_of_mass": [0, 0, 0],
                          "forces.max_normal_force": 20.0, "forces.torque_band": 0.1, "forces.friction_margin": 0.9,
                          "analysis.task_wrenches": [[0, 0, 1, 0, 0, 0]]}),
        ("mls-soft-box", {"analysis.task_matrix": [[1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0], [0, 0, 1, 0, 0, 0],
                                                   [0, 0, 0, 1, 0, 0], [0, 0, 0, 0, 1, 0], [0, 0, 0, 0, 0, 1]]}),
        ("mls-soft-box", {"forces.objective": "barrier", "forces.C": 1.0, "forces.Wp": 1.0, "forces.Wb": 1.0}),
        ("mls-soft-box", {"contacts[0].jacobian": [[1, 0], [0, 1], [0, 0]], "contacts[0].torque_limits": [[-1, 1], [-1, 1]]}),
        ("sampling/box-antipodal", {"sampling.max_draws": 1000}),
        ("sampling/box-antipodal", {"object.shape": {"ellipsoid": [0.1, 0.06, 0.04]}}),
        ("planar-disk-three-point", {"object.shape": {"rectangle": [0.08, 0.08]}, "object.surface_tolerance": 1.0,
                                     "object.normal_tolerance": 180.0}),
        ("planar-disk-three-point", {"object.shape": {"ellipse": [0.04, 0.04]}}),
        ("mls-scara-box", {"object_pose": {"position": [0, 0, 0], "rpy": [0, 0, 0]}}),
    ],
    "legged": [
        ("quadruped-stand", {"forces.min_normal_force": 1.0, "forces.friction_margin": 0.9}),
    ],
    "cable": [
        ("eight-cable-crossed", {"workspace.wrench_set": {"min": [0, 0, 0, 0, 0, 0], "max": [1, 1, 1, 0, 0, 0]}}),
        ("eight-cable-crossed", {"workspace.wrench_set": {"wrenches": [[0, 0, 1, 0, 0, 0]]}}),
        ("cable-planar-capacity", {"workspace.orientations": {"angle": [0, 0.1, 2]}}),
        ("cable-eight-orientation", {
            "platform.shape": {"box": [0.24, 0.24, 0.12]}, "workspace.criteria": ["wrench_feasible", "interference_free"],
            "workspace.cable_diameter": 0.008,
            "workspace.obstacles": [{"name": "crate", "shape": {"box": [0.8, 0.6, 0.5]}, "scale": 1.0,
                                     "pose": {"position": [1.2, -0.9, 0.25], "rpy": [0, 0, 0.5]}}]}),
        ("cable-planar-capacity", {
            "platform.shape": {"disk": 0.05}, "workspace.criteria": ["wrench_feasible", "interference_free"],
            "workspace.obstacles": [{"name": "post", "shape": {"disk": 0.1}, "pose": {"position": [0.9, 0.9], "angle": 0.5}}]}),
    ],
    "kinematics": [],
}

#: problems at a field that the schema does not state: rules set by another value of the spec (a point a
#: million metres out is off the object's surface; a planar spec takes 2-vectors), rules between the entries of
#: one value (lo <= hi) and a direction's not being zero. A value the schema accepts may meet them in every base.
OTHER_VALUES = (
    # set by planar, the system, the model or the object
    "(the spec is spatial)", "(the spec is planar)", "(planar: [a, b])", "is a planar shape (set 'planar: true')",
    " x n or ", "the wrench dimension", "over the rows of P", "from the object's surface", "after scale",
    "within a factor", "expected a positive length for model", "expected mu_torsion of at least", "coordinates in the",
    "one per jacobian column", "one per joint",
    # a kinematics spec is spatial (its object's centre of mass a 3-vector; its ObjectModel is the grasp's)
    "expected a 3-vector, got 2 numbers",
    # between two values or entries
    "expected at most max_tension", "expected at most max_normal_force", "expected lo <= hi",
    "a count of 1 takes lo == hi", "expected R > r", "not a mix", "one common, non-zero length", "positive definite",
    # a direction
    "expected a non-zero",
    # a step of 5e-324 s overflows the count of integration steps over the profile's duration
    "cannot convert float infinity to integer",
)


def _spec_path(name: str) -> Path:
    return SPECS / f"{name}.yaml"


def _parse(path: str) -> list[str | int]:
    out: list[str | int] = []
    for part in path.split("."):
        key, _, index = part.partition("[")
        out.append(key)
        if index:
            out.append(int(index.rstrip("]")))
    return out


def _assign(doc: dict, path: str, value: Any) -> None:
    *head, last = _parse(path)
    for key in head:
        doc = doc[key]
    doc[last] = value


@functools.cache
def bases(system: str) -> tuple[tuple[str, dict], ...]:
    out = [(name, yaml.safe_load(_spec_path(name).read_text())) for name in BASES[system]]
    for name, edits in VARIANTS[system]:
        doc = yaml.safe_load(_spec_path(name).read_text())
        for path, value in edits.items():
            _assign(doc, path, value)
        out.append((f"{name} + {', '.join(edits)}", doc))
    for label, doc in out:  # every base is a valid spec
        assert problems_of(system, doc, label.split(" + ")[0]) == [], label
    return tuple(out)


def problems_of(system: str, doc: dict, name: str) -> list[tuple[str, str]]:
    """(field, message) of every problem validation finds in ``doc``, read as the spec file ``name``.

    The system's loader is what :func:`graspcli.spec.load_spec` (and ``graspcli validate``) runs on the
    file's mapping; the path makes the spec's relative file names resolve as the shipped spec's do.
    """
    try:
        SYSTEMS[system](copy.deepcopy(doc), str(_spec_path(name)), "0" * 64)
    except SpecError as exc:
        return [(p.field, p.message) for p in exc.problems]
    except (OverflowError, RecursionError, FloatingPointError) as exc:  # as load_spec reports them
        return [("", repr(exc))]
    return []


def bounded_fields(system: str) -> list[tuple[str, dict, str]]:
    """(field path, its schema, its section's model) of every field whose schema states a range or a length."""
    root = schema_of(system)
    out: list[tuple[str, dict, str]] = []

    def states(s: dict) -> bool:
        return any(k in s for k in (*BOUND_KEYS, "minItems", "maxItems", "prefixItems")) or (
            s.get("type") == "array" and isinstance(s.get("items"), dict) and any(states(b) for b in branches(s["items"], root)))

    def numeric(s: dict) -> bool:
        return s.get("type") in ("number", "integer", ["number", "null"], ["integer", "null"]) or (
            s.get("type") == "array" and (s.get("prefixItems") or any(numeric(b) for b in branches(s.get("items") or {}, root))))

    def walk(model: dict, prefix: str, seen: tuple) -> None:
        for key, prop in model.get("properties", {}).items():
            path = f"{prefix}{key}"
            leaves = [b for b in branches(prop, root) if numeric(b)]
            if any(states(b) for b in leaves):
                out.append((path, prop, model.get("title", "")))
            for b in branches(prop, root):
                if b.get("type") == "object" and "properties" in b and b.get("title") not in seen:
                    walk(b, f"{path}.", (*seen, b.get("title")))
                elif b.get("type") == "array" and isinstance(b.get("items"), dict):
                    for item in branches(b["items"], root):
                        if item.get("type") == "object" and "properties" in item and item.get("title") not in seen:
                            walk(item, f"{path}[0].", (*seen, item.get("title")))

    walk(resolve(root, root), "", ())
    return out


def _step(x: float | int, direction: int, integer: bool) -> float | int:
    return x + direction if integer else math.nextafter(x, direction * math.inf)


def _inside(s: dict) -> float | int:
    """A number inside the range ``s`` states."""
    for x in (1, 0.5, 0.25, 0.01, 0, -1):
        if jsonschema.Draft202012Validator(s).is_valid(x):
            return x
    lo = s.get("minimum", s.get("exclusiveMinimum"))
    return lo + 1 if s.get("type") == "integer" else _step(lo, 1, False)


def _filler(s: dict, root: dict) -> Any:
    """A value the schema ``s`` (a number or a vector of numbers) accepts."""
    (s,) = branches(s, root)[:1] or [{}]
    if s.get("type") != "array":
        return _inside(s)
    if "prefixItems" in s:
        return [_filler(e, root) for e in s["prefixItems"]]
    lengths = [alt["minItems"] for alt in s.get("anyOf", [])] or [max(s.get("minItems", 1), 1)]
    return [_filler(s["items"], root)] * lengths[0]


LONGEST_TRIED = 64


def edge_values(s: dict, base: Any, root: dict) -> list[Any]:
    """Values at, just inside and just outside each bound ``s`` states, the rest taken from ``base``."""
    out: list[Any] = []
    for b in branches(s, root):
        if b.get("type") != "array":
            integer = b.get("type") in ("integer", ["integer", "null"])
            for key in BOUND_KEYS:
                if key in b:
                    out += [b[key], _step(b[key], -1, integer), _step(b[key], 1, integer)]
            continue
        v = base if isinstance(base, list) and jsonschema.Draft202012Validator({**b, "$defs": root["$defs"]}).is_valid(base) \
            else _filler(b, root)
        v = list(v)
        entries = b.get("prefixItems") or [b["items"]]
        if not v:
            v = [_filler(b["items"], root)]
        ends = {n for alt in b.get("anyOf", []) for n in (alt["minItems"], alt["maxItems"])}
        # (a list's length limit of pydantic's Field(max_length), as analysis.task_wrenches' 10000, is its maxItems
        # by construction: only the lengths of vectors are tried)
        ends |= {b[k] for k in ("minItems", "maxItems") if k in b and b[k] <= LONGEST_TRIED}
        if "prefixItems" in b:
            ends.add(len(b["prefixItems"]))
        for n in sorted({m for e in ends for m in (e - 1, e, e + 1) if m >= 0}):
            out.append((v + [v[-1]] * n)[:n])
        for i, entry in enumerate(entries):
            for x in edge_values(entry, v[i], root):
                w = copy.deepcopy(v)
                w[i] = x
                out.append(w)
    return out


#: sections of which a spec gives exactly one key: a field set there replaces the others
ONE_KEY_SECTIONS = ("ShapeModel", "SurfaceModel")


def _set(doc: dict, path: str, value: Any, section: str) -> bool:
    """Set ``path`` in ``doc`` to ``value``; False when ``doc`` has no section to hold it."""
    *head, last = _parse(path)
    node: Any = doc
    for key in head:
        if isinstance(key, int):
            if not isinstance(node, list) or len(node) <= key:
                return False
        elif not isinstance(node, dict) or key not in node:
            return False
        node = node[key]
    if not isinstance(node, dict):
        return False
    if section in ONE_KEY_SECTIONS:
        node.clear()
    node[last] = value
    return True


def _at(field: str, path: str) -> bool:
    return field in ("", path) or field.startswith((f"{path}.", f"{path}["))


def _current(doc: dict, path: str) -> Any:
    node: Any = doc
    for key in _parse(path):
        try:
            node = node[key]
        except (KeyError, IndexError, TypeError):
            return None
    return node


def refusal(system: str, label: str, doc: dict, path: str, value: Any, section: str) -> str | None:
    """Validation's first problem at ``path`` once it is set to ``value`` in ``doc`` (None: accepted)."""
    trial = copy.deepcopy(doc)
    assert _set(trial, path, value, section)
    found = [m for f, m in problems_of(system, trial, label.split(" + ")[0]) if _at(f, path)]
    return found[0] if found else None


CASES = [(system, path, prop, section) for system in SPEC_SYSTEMS for path, prop, section in bounded_fields(system)]


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")  # (the 5e-324 s step above)
@pytest.mark.parametrize("system,path,prop,section", CASES, ids=[f"{c[0]}:{c[1]}" for c in CASES])
def test_a_stated_bound_is_where_validation_refuses(system, path, prop, section):
    """Each value the schema refuses at ``path`` is refused by validation in every base spec that holds the field;
    each value it accepts is accepted in some base (the field's own range passes; one set by another value of
    the spec, OTHER_VALUES, may still refuse it in a base)."""
    root = schema_of(system)
    verdict = jsonschema.Draft202012Validator({**prop, "$defs": root["$defs"]})
    # a value is accepted in some base that holds the field's section; refused in every base that gives the field
    # (valid with it: no sibling key missing or in the way), or that holds the section when none gives it
    holders = [(label, doc) for label, doc in bases(system) if _set(copy.deepcopy(doc), path, None, section)]
    assert holders, f"no base spec holds {path}: add one to VARIANTS"
    givers = [(label, doc) for label, doc in holders if _current(doc, path) is not None] or holders
    values: dict[str, Any] = {}
    for _, doc in holders:
        for v in edge_values(prop, _current(doc, path), root):
            values.setdefault(repr(v), v)
    wrong = []
    for shown, value in values.items():
        if verdict.is_valid(value):
            why = []
            for label, doc in holders:
                msg = refusal(system, label, doc, path, value, section)
                if msg is None or any(o in msg for o in OTHER_VALUES):
                    break
                why.append(f"{label}: {msg}")
            else:
                wrong.append(f"{path} = {shown}: the schema accepts it, validation refuses it in every base ({why[0]})")
        else:
            for label, doc in givers:
                if refusal(system, label, doc, path, value, section) is None:
                    wrong.append(f"{path} = {shown}: the schema refuses it, validation accepts it in {label}")
                    break
    assert not wrong, "\n".join(wrong[:12])


def test_the_drift_test_sees_every_bounded_field_of_every_system():
    paths = {system: {p for s, p, _, _ in CASES if s == system} for system in SPEC_SYSTEMS}
    assert {"sampling.candidates", "analysis.cone_edges", "object.mass", "contacts[0].mu", "object.shape.box",
            "analysis.robust.quantile", "forces.C"} <= paths["grasp"]
    assert {"body.mass", "feet[0].mu", "feet[0].torque_limits"} <= paths["legged"]
    assert {"workspace.grid.x", "cables[0].max_tension", "pose.rpy", "workspace.wrench_set.min"} <= paths["cable"]
    assert {"rolling.step", "rolling.object.torus", "synergies.components"} <= paths["kinematics"]


def test_defaults_lie_in_their_stated_ranges():
    for system in SPEC_SYSTEMS:
        root = schema_of(system)
        for path, prop, _ in bounded_fields(system):
            if prop.get("default") is not None:
                v = jsonschema.Draft202012Validator({**prop, "$defs": root["$defs"]})
                assert v.is_valid(prop["default"]), (system, path, prop["default"])


# -- 3. shipped specs pass the schema; values out of range fail the schema and validate -----------------------

OUT_OF_RANGE = [
    ("mls-soft-box", "analysis.cone_edges", 2),
    ("mls-soft-box", "defaults.mu", -0.5),
    ("mls-soft-box", "object.mass", -1),
    ("mls-soft-box", "contacts[0].mu", 101),
    ("mls-soft-box", "object.scale", 0),
    ("sampling/box-antipodal", "sampling.candidates", 0),
    ("sampling/box-antipodal", "sampling.finger_radius", -0.01),
    ("sampling/box-antipodal", "sampling.seed", -1),
    ("sampling/box-antipodal", "object.shape.box", [0.1, 0, 0.04]),
    ("quadruped-stand", "body.mass", 0),
    ("planar-four-cable", "cables[0].min_tension", -5),
    ("planar-four-cable", "workspace.grid.x", [-0.5, 0.5, 0]),
    ("kinematics/sphere-on-sphere", "rolling.step", 0),
]


@functools.cache
def _validator(system: str):
    return jsonschema.Draft202012Validator(spec_schema(system))


@pytest.mark.parametrize("path", sorted(SPECS.rglob("*.yaml")), ids=lambda p: str(p.relative_to(SPECS)))
def test_shipped_specs_pass_the_schema(path):
    doc = yaml.safe_load(path.read_text())
    assert [e.message for e in _validator(doc.get("system", "grasp")).iter_errors(doc)] == []
    assert [e.message for e in jsonschema.Draft202012Validator(spec_schema()).iter_errors(doc)] == []


@pytest.mark.parametrize("name,path,value", OUT_OF_RANGE, ids=[f"{p}={v}" for _, p, v in OUT_OF_RANGE])
def test_a_value_out_of_range_fails_the_schema_and_validate(name, path, value, tmp_path):
    from graspcli.spec import load_spec

    doc = yaml.safe_load(_spec_path(name).read_text())
    system = doc.get("system", "grasp")
    _assign(doc, path, value)
    assert list(_validator(system).iter_errors(doc)), f"the schema accepts {path}: {value!r}"
    assert list(jsonschema.Draft202012Validator(spec_schema()).iter_errors(doc))
    assert any(_at(f, path) for f, _ in problems_of(system, doc, name))
    if "mesh" not in str(doc) and "hand" not in doc:  # through the file, as graspcli validate reads it
        f = tmp_path / "s.yaml"
        f.write_text(yaml.safe_dump(doc))
        with pytest.raises(SpecError) as err:
            load_spec(f)
        assert any(_at(p.field, path) for p in err.value.problems)
