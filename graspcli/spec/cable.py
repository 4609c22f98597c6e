"""``system: cable`` specs (contract §2.3): schema and validated records.

Anchors are in the world frame, attachments and the centre of mass in the
platform frame; ``task.wrench`` acts on the platform about its COM in the
platform frame (as a grasp's does in the object frame); gravity is in the
world frame.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any

import numpy as np
from pydantic import BeforeValidator, Field, StrictBool, ValidationError

from graspcli.errors import Problem, SpecError
from graspcli.spec.checks import check_objective, check_unique
from graspcli.spec.grasp import ObjectModel, ShapeModel, TaskModel, _body, _check_dim
from graspcli.spec.objectives import OBJECTIVE_ALIASES, canonical_objective, report_name  # noqa: F401 (aliases: once here)
from graspcli.spec.records import SpecSource
from graspcli.spec.schema import (COORDINATE, NUMBER, VECTOR36, Length, Mass, Name, NonNegative, Number, NumberRange,
                                  Point23, Positive, Strict, String, VectorRange, _fmt, _integer, _number, _vector, choice,
                                  problems_from, stem_problem)
from graspcli.spec.schema import SchemaRef, built
from graspcli.tol import MAX_CAPACITY_FACET_CHOICES, MAX_CONTACTS, MAX_WORKSPACE_POINTS
from graspcli.typed import FloatArray, frozen


#: ``workspace.criteria`` names, in the order their columns are written.
CRITERIA = ("wrench_feasible", "wrench_closure", "interference_free")
#: ``workspace`` keys that ask for the criteria scan (its columns and counts); without any, a scan is the
#: plain wrench-feasible scan at the task wrench.
CRITERIA_KEYS = ("criteria", "wrench_set", "cable_diameter", "obstacles", "orientations")

#: a workspace axis ``[lo, hi, count]``: lo and hi within ±MAX_LENGTH [m or rad], a count of grid points
#: (lo <= hi, and lo == hi for one point, are the check's: they compare two entries)
AXIS_RANGE = VectorRange((COORDINATE, COORDINATE, NumberRange(1, MAX_WORKSPACE_POINTS, integer=True)))
#: ``rpy`` of a pose [rad]: a spatial pose's only (a planar pose takes ``angle``)
RPY = VectorRange(NUMBER, (3,))


def _axis_range(v: Any) -> tuple[float, float, int]:
    """[lo, hi, count] of a workspace grid axis."""
    lo_range, hi_range, count = AXIS_RANGE.entries
    if not isinstance(v, (list, tuple)) or len(v) != len(AXIS_RANGE.entries):
        raise ValueError(f"expected [lo, hi, count], got {_fmt(v)}")
    lo, hi = _number(v[0], lo_range.high), _number(v[1], hi_range.high)
    try:
        n = _integer(v[2])
    except ValueError:
        raise ValueError(f"expected [lo, hi, count] with a whole count, got {_fmt(v)}") from None
    if count.too_low(n):
        raise ValueError(f"expected a count of at least {count.low}, got {n}")
    if count.too_high(n):
        raise ValueError(f"expected a count of at most {count.high} (the workspace grid's limit), got {_fmt(v[2])}")
    if lo > hi:
        raise ValueError(f"expected lo <= hi, got [{lo:g}, {hi:g}, {n}]")
    if n == 1 and lo != hi:
        raise ValueError(f"a count of 1 takes lo == hi, got [{lo:g}, {hi:g}, 1]")
    return lo, hi, n


AxisRange = Annotated[tuple[float, float, int], BeforeValidator(_axis_range), AXIS_RANGE]
Rpy = Annotated[tuple[float, ...], BeforeValidator(_vector), RPY]
#: a wrench [N, N·m] checked against the spec's dimension after validation (3 planar, 6 spatial)
Wrench = Annotated[tuple[float, ...], BeforeValidator(_vector), VECTOR36]


class PlatformModel(Strict):
    """``platform:`` of a cable spec.

    ``mass`` [kg], ``center_of_mass`` (2- or 3-vector) [m], the torque-scaling length ``torque_length`` λ
    [m] and an optional primitive ``shape`` centred on the platform origin (platform frame; tested against
    the cables by the ``interference_free`` criterion); problems are reported at ``platform.<key>``.
    """

    mass: Mass | None = None
    center_of_mass: Point23 | None = None
    torque_length: Length | None = None
    shape: ShapeModel | None = None


class PoseModel(Strict):
    """``pose:`` of the platform in the world.

    ``position`` [m] (2- or 3-vector), ``rpy`` roll-pitch-yaw about fixed x, y, z [rad] in space or ``angle``
    [rad] in the plane; problems at ``pose.<key>``.
    """

    position: Point23
    rpy: Rpy | None = None
    angle: Number | None = None


class TensionDefaultsModel(Strict):
    """``defaults:`` of a cable spec.

    ``min_tension`` ≥ 0 and ``max_tension`` > 0 [N] for every cable that sets neither; problems at
    ``defaults.<key>``.
    """

    min_tension: NonNegative | None = None
    max_tension: Positive | None = None


class CableEntryModel(Strict):
    """One entry of ``cables:``.

    Its world ``anchor`` and platform ``attachment`` points [m] (2- or 3-vectors), an optional ``name`` and
    tension bounds [N] overriding ``defaults``; problems at ``cables[i].<key>``.
    """

    name: Name | None = None
    anchor: Point23
    attachment: Point23
    min_tension: NonNegative | None = None
    max_tension: Positive | None = None


class GridModel(Strict):
    """``workspace.grid:``.

    For each scanned axis a ``[lo, hi, count]`` range of platform positions [m], at most
    ``MAX_WORKSPACE_POINTS`` points in all; problems at ``workspace.grid.x`` (``.y``, ``.z``).
    """

    x: AxisRange | None = None
    y: AxisRange | None = None
    z: AxisRange | None = None


class WrenchSetModel(Strict):
    """``workspace.wrench_set:``.

    The required wrenches, each in the role of ``task.wrench`` (platform frame, about the COM; gravity is
    still added): a box ``min``/``max`` (p-vectors) or a list ``wrenches``; problems at
    ``workspace.wrench_set.<key>``.
    """

    min: Wrench | None = None
    max: Wrench | None = None
    wrenches: list[Wrench] | None = None


class ObstacleModel(Strict):
    """One entry of ``workspace.obstacles:``.

    A primitive ``shape`` (as an object's) or a ``mesh`` file (relative to the spec), its ``scale`` [-] and its
    ``pose`` in the world (``position`` [m], ``rpy``/``angle`` [rad]); problems at ``workspace.obstacles[i].<key>``.
    """

    name: Name | None = None
    shape: ShapeModel | None = None
    mesh: String | None = None
    scale: Length = 1.0
    pose: PoseModel | None = None


class OrientationsModel(Strict):
    """``workspace.orientations:``.

    ``[lo, hi, count]`` ranges [rad] of ``roll``, ``pitch``, ``yaw`` (spatial) or ``angle`` (planar); an angle
    not given stays at the pose's; problems at ``workspace.orientations.<key>``.
    """

    roll: AxisRange | None = None
    pitch: AxisRange | None = None
    yaw: AxisRange | None = None
    angle: AxisRange | None = None


class WorkspaceModel(Strict):
    """``workspace:`` of a cable spec.

    The grid of platform positions scanned (``workspace.grid``); the workspace ``criteria`` (wrench_feasible,
    wrench_closure, interference_free), the required ``wrench_set``, ``cable_diameter`` [m], ``obstacles`` and
    the ``orientations`` scanned at every position.
    """

    grid: GridModel
    criteria: list[String] | None = None
    wrench_set: WrenchSetModel | None = None
    cable_diameter: NonNegative | None = None
    obstacles: Annotated[list[ObstacleModel], Field(max_length=MAX_CONTACTS)] | None = None
    orientations: OrientationsModel | None = None


@dataclass(frozen=True)
class Obstacle:
    """A fixed body the cables must not cross.

    Attributes
    ----------
    name : str
    body : Box | Sphere | Cylinder | Ellipsoid | MeshBody
        In its own frame (planar primitives have d = 2).
    rotation : (d, d) float
        Body → world.
    position : (d,) float
        Its origin in the world [m].
    """

    name: str
    body: Any
    rotation: FloatArray
    position: FloatArray


@dataclass(frozen=True)
class WorkspaceCriteria:
    """What a criteria scan decides at every pose (``workspace`` with any of :data:`CRITERIA_KEYS`).

    Attributes
    ----------
    criteria : tuple of str
        In :data:`CRITERIA` order.
    wrench_set : (V, p) float
        Task wrenches the robot must resist, each added to gravity (platform frame, about the COM) [N, N·m]:
        the box's vertices or the listed wrenches; the spec's task wrench by default.
    wrench_set_box : ((p,), (p,)) float or None
        The box ``(min, max)`` when the set was given as one.
    cable_diameter : float
        [m]
    obstacles : tuple of Obstacle
    platform_shape : primitive or None
        Platform frame, centred on the platform origin.
    orientations : tuple of (lo, hi, count) or None
        (roll, pitch, yaw) or (angle,) ranges [rad]; an angle not scanned is the pose's (count 1).
    """

    criteria: tuple[str, ...]
    wrench_set: FloatArray
    wrench_set_box: tuple[FloatArray, FloatArray] | None
    cable_diameter: float
    obstacles: tuple[Obstacle, ...]
    platform_shape: Any
    orientations: tuple[tuple[float, float, int], ...] | None


class CableForcesModel(Strict):
    """``forces:`` of a cable spec.

    The tension ``objective`` (default ``min_norm``) and an optional solver ``method``, both checked against
    the force methods' table; problems at ``forces.objective`` and ``forces.method``.
    """

    objective: String = "min_norm"
    method: String | None = None


class CableModel(Strict):
    """A whole ``system.

    Cable`` document: ``platform``, ``pose``, ``defaults``, ``cables`` (at most ``MAX_CONTACTS``), ``task``,
    ``forces`` and an optional ``workspace`` scan. Unknown keys are refused; each problem is located at its
    field path (``cables[2].anchor``).
    """

    system: choice("cable")
    schema_: SchemaRef = None
    name: Name | None = None
    planar: StrictBool = False
    platform: PlatformModel | None = None
    pose: PoseModel
    defaults: TensionDefaultsModel | None = None
    cables: Annotated[list[CableEntryModel], Field(max_length=MAX_CONTACTS)]
    task: TaskModel | None = None
    forces: CableForcesModel | None = None
    workspace: WorkspaceModel | None = None


@dataclass(frozen=True)
class CableSpec:
    """A validated ``system: cable`` spec.

    Attributes
    ----------
    anchors : (k, d) float
        World frame [m].
    attachments : (k, d) float
        Platform frame [m].
    names : tuple of str
    t_min, t_max : (k,) float
        Tension bounds [N] (t_max may be +inf).
    mass : float or None
        [kg]
    center_of_mass : (d,) float
        Platform frame; the torque reference point [m].
    torque_length : float or None
        λ [m] when given.
    position : (d,) float
        Platform origin in the world [m].
    orientation : (3,) or (1,) float
        rpy [rad] (planar: the angle).
    rotation : (d, d) float
        Platform → world.
    gravity : (d,) float
        World frame [m/s²].
    task_wrench : (p,) float
        Platform frame, about the COM [N, N·m].
    objective : str
        As named in the spec (``min_sum``, ...).
    program_objective : str
        The force core's name for it.
    dof : (int, int)
        (translational, rotational) degrees of freedom the cables act on.
    workspace : tuple of (lo, hi, count) or None
        Grid axes (x, y[, z]); an axis not given stays at the pose's value.
    criteria : WorkspaceCriteria or None
        The criteria scan, when the spec's ``workspace`` asks for it.
    """

    source: SpecSource
    planar: bool
    anchors: FloatArray
    attachments: FloatArray
    names: tuple[str, ...]
    t_min: FloatArray
    t_max: FloatArray
    mass: float | None
    center_of_mass: FloatArray
    torque_length: float | None
    position: FloatArray
    orientation: FloatArray
    rotation: FloatArray
    gravity: FloatArray
    task_wrench: FloatArray
    objective: str
    program_objective: str
    method: str | None
    dof: tuple[int, int]
    workspace: tuple[tuple[float, float, int], ...] | None = None
    warnings: tuple[str, ...] = ()
    criteria: WorkspaceCriteria | None = None
    system: str = "cable"

    @property
    def name(self) -> str:
        """The report name: the spec's ``name:``, else its file's stem."""
        return self.source.name


def _orientation(pose: PoseModel, planar: bool, path: str, problems: list[Problem]) -> FloatArray | None:
    from graspcli.geometry.se3 import planar_rotation, rpy_matrix

    if planar:
        if pose.rpy is not None:
            problems.append(Problem(path, "pose.rpy", "a planar pose takes 'angle' (rad), not 'rpy'"))
            return None
        return planar_rotation(pose.angle or 0.0)
    if pose.angle is not None:
        problems.append(Problem(path, "pose.angle", "a spatial pose takes 'rpy' (rad), not 'angle'"))
        return None
    if pose.rpy is not None and len(pose.rpy) not in RPY.lengths:
        problems.append(Problem(path, "pose.rpy", f"expected [roll, pitch, yaw] (3 numbers, rad), got {len(pose.rpy)} numbers"))
        return None
    return rpy_matrix(pose.rpy or (0.0, 0.0, 0.0))


def _workspace(ws: WorkspaceModel | None, planar: bool, position, path: str, problems: list[Problem]):
    if ws is None:
        return None
    axes = ("x", "y") if planar else ("x", "y", "z")
    if planar and ws.grid.z is not None:
        problems.append(Problem(path, "workspace.grid.z", "a planar robot moves in x and y only"))
        return None
    given = [getattr(ws.grid, a) for a in axes]
    if all(g is None for g in given):
        problems.append(Problem(path, "workspace.grid", f"expected at least one axis of {', '.join(axes)}"))
        return None
    out = tuple(g if g is not None else (float(position[i]), float(position[i]), 1) for i, g in enumerate(given))
    total = math.prod(int(n) for _, _, n in out)  # Python integers: an int64 product wraps (2^21·2^21·2^22 → 0)
    if total > MAX_WORKSPACE_POINTS:
        problems.append(Problem(path, "workspace.grid", f"{total} positions exceed the limit of {MAX_WORKSPACE_POINTS}"))
        return None
    return out


def _pose_rotation(pose: PoseModel | None, planar: bool, path: str, where: str, problems: list[Problem]):
    """(rotation, position) of an obstacle's ``pose`` (identity at the origin when absent)."""
    from graspcli.geometry.se3 import planar_rotation, rpy_matrix

    d = 2 if planar else 3
    if pose is None:
        return np.eye(d), np.zeros(d)
    ok = _check_dim(pose.position, d, path, f"{where}.position", problems)
    if planar and pose.rpy is not None:
        problems.append(Problem(path, f"{where}.rpy", "a planar pose takes 'angle' (rad), not 'rpy'"))
        return None
    if not planar and pose.angle is not None:
        problems.append(Problem(path, f"{where}.angle", "a spatial pose takes 'rpy' (rad), not 'angle'"))
        return None
    if not planar and pose.rpy is not None and len(pose.rpy) not in RPY.lengths:
        problems.append(Problem(path, f"{where}.rpy", f"expected [roll, pitch, yaw] (3 numbers, rad), got {len(pose.rpy)} numbers"))
        return None
    if not ok:
        return None
    R = planar_rotation(pose.angle or 0.0) if planar else rpy_matrix(pose.rpy or (0.0, 0.0, 0.0))
    return R, np.array(pose.position, dtype=float)


def _shape_body(shape: ShapeModel, scale: float, mesh: str | None, planar: bool, base: Path, path: str, where: str,
                problems: list[Problem]):
    """A primitive or mesh body through the object's own rules, its problems moved to ``where``."""
    found: list[Problem] = []
    body = _body(built(ObjectModel)(shape=shape, mesh=mesh, scale=scale), planar, base, path, found)
    for pr in found:
        pr.field = where + pr.field[len("object"):] if pr.field.startswith("object") else pr.field
        if pr.message.startswith("expected exactly one of 'mesh' or 'shape'"):
            pr.message = "expected exactly one of 'mesh' or 'shape'"
    problems.extend(found)
    return body


def _check_body_names(obstacles: list[ObstacleModel], cable_names: list[str], platform_shape: bool, path: str,
                      problems: list[Problem]) -> None:
    """Each body the interference scan names, named once.

    The report lists the obstacles by name, and the ``interference`` column names the first pair met as
    ``cable/cable`` or ``cable/body`` (an obstacle, or ``platform`` for the platform's shape): an obstacle's name
    (``obstacle<i>`` when it has none) must differ from every other obstacle's and every cable's, and with a
    platform shape no obstacle or cable may be named ``platform``. Each clash is reported once, where it repeats.
    """
    names = [ob.name or f"obstacle{i}" for i, ob in enumerate(obstacles)]
    check_unique(names, "workspace.obstacles", path, problems)
    why = " (the interference column names cables, obstacles and the platform's shape alike)"
    cable_at: dict[str, int] = {}
    for i, n in enumerate(cable_names):
        cable_at.setdefault(n, i)
    if platform_shape and "platform" in cable_at:
        i = cable_at["platform"]
        problems.append(Problem(path, f"cables[{i}].name", f"name 'platform' is already used by platform.shape{why}"))
    for i, n in enumerate(names):
        if n in names[:i]:  # a repeat: check_unique said so
            continue
        if n == "platform" and platform_shape:
            problems.append(Problem(path, f"workspace.obstacles[{i}].name", f"name 'platform' is already used by platform.shape{why}"))
        elif n in cable_at:
            problems.append(Problem(path, f"workspace.obstacles[{i}].name", f"name {n!r} is already used by cables[{cable_at[n]}]{why}"))


def _criteria(ws: WorkspaceModel, platform: PlatformModel, planar: bool, task_wrench, t_max: list[float], base: Path,
              path: str, problems: list[Problem], files: list[str], cable_names: list[str]) -> WorkspaceCriteria | None:
    """The criteria scan a ``workspace`` asks for (None: it names none of :data:`CRITERIA_KEYS`).

    The files its obstacles read (their meshes) are appended to ``files``, each once, in the order named; the
    names of its bodies are checked against each other and ``cable_names`` (:func:`_check_body_names`).
    """
    asked = any(getattr(ws, key) is not None for key in CRITERIA_KEYS)
    if not asked:
        if platform.shape is not None:
            problems.append(Problem(path, "platform.shape", "the platform's shape is used by the interference_free "
                                                           "workspace criterion: add workspace.criteria"))
        return None
    p = 3 if planar else 6
    n0 = len(problems)
    names = list(ws.criteria) if ws.criteria is not None else ["wrench_feasible"]
    if not names:
        problems.append(Problem(path, "workspace.criteria", f"expected at least one of {', '.join(CRITERIA)}"))
    for i, c in enumerate(names):
        if c not in CRITERIA:
            problems.append(Problem(path, f"workspace.criteria[{i}]", f"expected one of {', '.join(CRITERIA)}, got {c!r}"))
    for i, c in enumerate(names):
        if c in names[:i]:
            problems.append(Problem(path, f"workspace.criteria[{i}]", f"{c!r} is already named at workspace.criteria[{names.index(c)}]"))
    criteria = tuple(c for c in CRITERIA if c in names)
    if "wrench_feasible" in criteria and not all(np.isfinite(t_max)):
        problems.append(Problem(path, "workspace.criteria", "wrench_feasible measures the capacity margin of bounded "
                                                            "tensions: give every cable a max_tension"))
    if "wrench_feasible" in criteria and math.comb(len(t_max), p - 1) > MAX_CAPACITY_FACET_CHOICES:
        problems.append(Problem(path, "workspace.criteria", f"wrench_feasible measures the capacity margin on the "
                                                            f"binom({len(t_max)}, {p - 1}) = {math.comb(len(t_max), p - 1)} facet "
                                                            f"candidates of {len(t_max)} cables, above the limit of "
                                                            f"{MAX_CAPACITY_FACET_CHOICES}"))
    box = None
    wset = ws.wrench_set
    if wset is None:
        wrenches = np.asarray(task_wrench, dtype=float)[None, :]
    elif wset.wrenches is not None and (wset.min is not None or wset.max is not None):
        problems.append(Problem(path, "workspace.wrench_set", "expected either min and max (a box) or wrenches (a list), not both"))
        wrenches = None
    elif wset.wrenches is not None:
        bad = [i for i, w in enumerate(wset.wrenches) if len(w) != p]
        for i in bad:
            problems.append(Problem(path, f"workspace.wrench_set.wrenches[{i}]", f"expected a {p}-vector [N, N·m], got {len(wset.wrenches[i])} numbers"))
        if not wset.wrenches:
            problems.append(Problem(path, "workspace.wrench_set.wrenches", "expected at least one wrench"))
        wrenches = None if bad or not wset.wrenches else np.array(wset.wrenches, dtype=float)
    elif wset.min is not None and wset.max is not None:
        from graspcli.cables.capacity import box_vertices

        ok = _check_dim(wset.min, p, path, "workspace.wrench_set.min", problems)
        ok = _check_dim(wset.max, p, path, "workspace.wrench_set.max", problems) and ok
        wrenches = None
        if ok:
            lo, hi = np.array(wset.min, dtype=float), np.array(wset.max, dtype=float)
            wrong = np.flatnonzero(lo > hi)
            if wrong.size:
                problems.append(Problem(path, "workspace.wrench_set.min", f"expected min <= max in every coordinate, "
                                                                        f"got min > max at index {int(wrong[0])}"))
            else:
                box = (frozen(lo), frozen(hi))
                wrenches = box_vertices(lo, hi)
    else:
        problems.append(Problem(path, "workspace.wrench_set", "expected min and max (a box) or wrenches (a list)"))
        wrenches = None

    interference = "interference_free" in criteria
    for key in ("cable_diameter", "obstacles"):
        if getattr(ws, key) is not None and not interference:
            problems.append(Problem(path, f"workspace.{key}", "used by the interference_free criterion: add it to workspace.criteria"))
    if platform.shape is not None and not interference:
        problems.append(Problem(path, "platform.shape", "used by the interference_free criterion: add it to workspace.criteria"))
    _check_body_names(ws.obstacles or [], cable_names, platform.shape is not None, path, problems)
    obstacles = []
    for i, ob in enumerate(ws.obstacles or ()):
        where = f"workspace.obstacles[{i}]"
        body = _shape_body(ob.shape, ob.scale, ob.mesh, planar, base, path, where, problems)
        if body is not None and ob.mesh is not None:
            for f in (getattr(body, "files", ()) or (str(base / ob.mesh),)):
                if f not in files:  # two obstacles of one mesh: the file once
                    files.append(f)
        rp = _pose_rotation(ob.pose, planar, path, f"{where}.pose", problems)
        if body is not None and rp is not None:
            obstacles.append(Obstacle(ob.name or f"obstacle{i}", body, frozen(rp[0]), frozen(rp[1])))
    platform_shape = None
    if platform.shape is not None:
        platform_shape = _shape_body(platform.shape, 1.0, None, planar, base, path, "platform", problems)

    orientations = None
    if ws.orientations is not None:
        o = ws.orientations
        keys, wrong = (("angle",), ("roll", "pitch", "yaw")) if planar else (("roll", "pitch", "yaw"), ("angle",))
        for key in wrong:
            if getattr(o, key) is not None:
                problems.append(Problem(path, f"workspace.orientations.{key}",
                                        "a planar robot turns by 'angle' only" if planar else "a spatial robot takes roll, pitch and yaw, not 'angle'"))
        given = [getattr(o, key) for key in keys]
        if all(g is None for g in given):
            problems.append(Problem(path, "workspace.orientations", f"expected at least one of {', '.join(keys)}"))
        orientations = tuple(given)  # None entries are filled from the pose by build_cable
    if len(problems) > n0:
        return None
    return WorkspaceCriteria(criteria, frozen(wrenches), box, float(ws.cable_diameter or 0.0), tuple(obstacles),
                             platform_shape, orientations)


def build_cable(model: CableModel, path: str, raw: dict[str, Any], sha: str) -> CableSpec:
    """Check what the schema cannot, resolve defaults, and make the record."""
    from graspcli.spec.names import OBJECTIVES
    from graspcli.wrench.cables import platform_dof, slack_cables

    problems: list[Problem] = []
    planar = model.planar
    d, p = (2, 3) if planar else (3, 6)
    platform = model.platform or built(PlatformModel)()
    _check_dim(platform.center_of_mass, d, path, "platform.center_of_mass", problems)
    pos_ok = _check_dim(model.pose.position, d, path, "pose.position", problems)
    rotation = _orientation(model.pose, planar, path, problems)
    task = model.task or built(TaskModel)()
    _check_dim(task.gravity, d, path, "task.gravity", problems)
    _check_dim(task.wrench, p, path, "task.wrench", problems)
    forces = model.forces or built(CableForcesModel)()
    check_objective(forces.objective, forces.method, list(OBJECTIVES), path, problems)
    program_objective = canonical_objective(forces.objective)

    defaults = model.defaults or built(TensionDefaultsModel)()
    names = [c.name or f"cable{i}" for i, c in enumerate(model.cables)]
    check_unique(names, "cables", path, problems)
    anchors, attachments, lo, hi = [], [], [], []
    unbounded: list[int] = []
    for i, c in enumerate(model.cables):
        where = f"cables[{i}]"
        ok = _check_dim(c.anchor, d, path, f"{where}.anchor", problems)
        ok = _check_dim(c.attachment, d, path, f"{where}.attachment", problems) and ok
        t_lo = c.min_tension if c.min_tension is not None else (defaults.min_tension or 0.0)
        # an explicit null is no upper bound (as a report writes it), not the default: only a key left out takes that
        t_hi = c.max_tension if c.max_tension is not None or "max_tension" in c.model_fields_set else defaults.max_tension
        if t_hi is not None and t_lo > t_hi:
            problems.append(Problem(path, f"{where}.min_tension", f"expected at most max_tension ({t_hi:g} N), got {t_lo:g} N"))
        if t_hi is None:
            unbounded.append(i)
        if ok:
            anchors.append(c.anchor)
            attachments.append(c.attachment)
            lo.append(t_lo)
            hi.append(np.inf if t_hi is None else t_hi)
    if unbounded and program_objective == "closed_form":
        why = "required by objective 'closed_form' (it starts from the medium tension (min + max)/2)"
        if len(unbounded) == len(model.cables):
            problems.append(Problem(path, "defaults.max_tension", why))
        else:
            problems.extend(Problem(path, f"cables[{i}].max_tension", why) for i in unbounded)
    dof = (d, 0)
    if not model.cables:
        problems.append(Problem(path, "cables", "expected at least one cable"))
    elif len(attachments) == len(model.cables):
        dof = platform_dof(attachments)
        n = sum(dof)
        if len(attachments) < n:
            what = f"{dof[0]} translations" + (f", {dof[1]} rotations" if dof[1] else ", attachments in one point")
            problems.append(Problem(path, "cables", f"expected at least {n} cables for a platform with {n} degrees of freedom "
                                                    f"({what}), got {len(attachments)}"))
        if pos_ok and rotation is not None:
            for i in slack_cables(anchors, attachments, model.pose.position, rotation):
                problems.append(Problem(path, f"cables[{i}]", "zero length at the pose: the anchor is where the attachment point is"))
    workspace = _workspace(model.workspace, planar, model.pose.position, path, problems) if pos_ok else None
    criteria = None
    files: list[str] = []  # the files the spec names (obstacle meshes), for the run record and --resume
    if model.workspace is not None:
        wrench = np.array(task.wrench) if task.wrench is not None and len(task.wrench) == p else np.zeros(p)
        criteria = _criteria(model.workspace, platform, planar, wrench, hi, Path(path).parent, path, problems, files, names)
    elif platform.shape is not None:
        problems.append(Problem(path, "platform.shape", "used by the interference_free criterion of a workspace scan"))
    if criteria is not None and criteria.orientations is not None and rotation is not None:
        base_angles = (model.pose.angle or 0.0,) if planar else tuple(model.pose.rpy or (0.0, 0.0, 0.0))
        axes = tuple(g if g is not None else (float(a), float(a), 1) for g, a in zip(criteria.orientations, base_angles))
        criteria = dataclasses.replace(criteria, orientations=axes)
        if workspace is not None:
            total = math.prod(int(n) for _, _, n in (*workspace, *axes))
            if total > MAX_WORKSPACE_POINTS:
                problems.append(Problem(path, "workspace.orientations",
                                        f"{total} poses (positions × orientations) exceed the limit of {MAX_WORKSPACE_POINTS}"))
    if model.name is None and (bad := stem_problem(path)) is not None:  # the stem names the output files
        problems.append(bad)
    if problems:
        raise SpecError(problems)

    hashed: tuple[tuple[str, str], ...] = ()
    if files:
        from graspcli.spec.meshes import changed_message, file_sha256

        read: dict[str, str] = {}  # the obstacles' meshes, hashed from the bytes they were parsed from
        for i, ob in enumerate(criteria.obstacles if criteria is not None else ()):
            for f, digest in getattr(ob.body, "digests", ()):
                if read.setdefault(f, digest) != digest:  # two obstacles of one mesh, replaced between the reads
                    raise SpecError(Problem(path, f"workspace.obstacles[{i}].mesh", changed_message(f)))
        hashed = tuple((f, read[f] if f in read else file_sha256(f)) for f in files)
    gravity = np.array(task.gravity) if task.gravity is not None else (np.array([0.0, -9.81]) if planar else np.array([0.0, 0.0, -9.81]))
    orientation = (model.pose.angle or 0.0,) if planar else (model.pose.rpy or (0.0, 0.0, 0.0))
    return CableSpec(
        source=SpecSource(path=path, name=model.name or Path(path).stem, sha256=sha, files=hashed, raw=raw),
        planar=planar,
        anchors=frozen(anchors),
        attachments=frozen(attachments),
        names=tuple(names),
        t_min=frozen(lo),
        t_max=frozen(hi),
        mass=platform.mass,
        center_of_mass=frozen(platform.center_of_mass if platform.center_of_mass is not None else np.zeros(d)),
        torque_length=platform.torque_length,
        position=frozen(model.pose.position),
        orientation=frozen(orientation),
        rotation=frozen(rotation),
        gravity=frozen(gravity),
        task_wrench=frozen(np.array(task.wrench) if task.wrench is not None else np.zeros(p)),
        objective=report_name(forces.objective, "cable"),
        program_objective=program_objective,
        method=forces.method,
        dof=dof,
        workspace=workspace,
        criteria=criteria,
    )


def load_cable(raw: dict[str, Any], path: str, sha: str) -> CableSpec:
    """Validate a ``system: cable`` mapping ``raw`` read from ``path`` (``sha``: sha256 of the file) into a :class:`CableSpec`.

    Raises
    ------
    SpecError
        every problem found, each located at its field path in ``path``.
    """
    try:
        model = CableModel.model_validate(raw)
    except ValidationError as exc:
        raise SpecError(problems_from(exc, CableModel, path)) from None
    return build_cable(model, path, raw, sha)
