"""``system: cable`` specs (contract §2.3): schema and validated records.

Anchors are in the world frame, attachments and the centre of mass in the
platform frame; ``task.wrench`` acts on the platform about its COM in the
platform frame (as a grasp's does in the object frame); gravity is in the
world frame.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any

import numpy as np
from pydantic import BeforeValidator, Field, StrictBool, ValidationError

from graspcli.errors import Problem, SpecError
from graspcli.spec.checks import check_objective, check_unique
from graspcli.spec.grasp import TaskModel, _check_dim
from graspcli.spec.objectives import OBJECTIVE_ALIASES, canonical_objective, report_name  # noqa: F401 (aliases: once here)
from graspcli.spec.records import SpecSource
from graspcli.spec.schema import (Length, Mass, Name, NonNegative, Number, Point23, Positive, Strict, String, Vector,
                                  _fmt, _integer, _number, choice, problems_from)
from graspcli.spec.schema import SchemaRef
from graspcli.tol import MAX_CONTACTS, MAX_LENGTH, MAX_WORKSPACE_POINTS
from graspcli.typed import FloatArray, frozen


def _axis_range(v: Any) -> tuple[float, float, int]:
    """[lo, hi, count] of a workspace grid axis."""
    if not isinstance(v, (list, tuple)) or len(v) != 3:
        raise ValueError(f"expected [lo, hi, count], got {_fmt(v)}")
    lo, hi = _number(v[0], MAX_LENGTH), _number(v[1], MAX_LENGTH)
    try:
        n = _integer(v[2])
    except ValueError:
        raise ValueError(f"expected [lo, hi, count] with a whole count, got {_fmt(v)}") from None
    if n < 1:
        raise ValueError(f"expected a count of at least 1, got {n}")
    if n > MAX_WORKSPACE_POINTS:
        raise ValueError(f"expected a count of at most {MAX_WORKSPACE_POINTS} (the workspace grid's limit), got {_fmt(v[2])}")
    if lo > hi:
        raise ValueError(f"expected lo <= hi, got [{lo:g}, {hi:g}, {n}]")
    if n == 1 and lo != hi:
        raise ValueError(f"a count of 1 takes lo == hi, got [{lo:g}, {hi:g}, 1]")
    return lo, hi, n


AxisRange = Annotated[tuple[float, float, int], BeforeValidator(_axis_range)]


class PlatformModel(Strict):
    """``platform:`` of a cable spec.

    ``mass`` [kg], ``center_of_mass`` (2- or 3-vector) [m] and the torque-scaling length ``torque_length`` λ
    [m]; problems are reported at ``platform.<key>``.
    """

    mass: Mass | None = None
    center_of_mass: Point23 | None = None
    torque_length: Length | None = None


class PoseModel(Strict):
    """``pose:`` of the platform in the world.

    ``position`` [m] (2- or 3-vector), ``rpy`` roll-pitch-yaw about fixed x, y, z [rad] in space or ``angle``
    [rad] in the plane; problems at ``pose.<key>``.
    """

    position: Point23
    rpy: Vector | None = None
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


class WorkspaceModel(Strict):
    """``workspace:`` of a cable spec.

    The grid of platform positions scanned for wrench feasibility (``workspace.grid``).
    """

    grid: GridModel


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
    if pose.rpy is not None and len(pose.rpy) != 3:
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


def build_cable(model: CableModel, path: str, raw: dict[str, Any], sha: str) -> CableSpec:
    """Check what the schema cannot, resolve defaults, and make the record."""
    from graspcli.forces.program import OBJECTIVES
    from graspcli.wrench.cables import platform_dof, slack_cables

    problems: list[Problem] = []
    planar = model.planar
    d, p = (2, 3) if planar else (3, 6)
    platform = model.platform or PlatformModel()
    _check_dim(platform.center_of_mass, d, path, "platform.center_of_mass", problems)
    pos_ok = _check_dim(model.pose.position, d, path, "pose.position", problems)
    rotation = _orientation(model.pose, planar, path, problems)
    task = model.task or TaskModel()
    _check_dim(task.gravity, d, path, "task.gravity", problems)
    _check_dim(task.wrench, p, path, "task.wrench", problems)
    forces = model.forces or CableForcesModel()
    check_objective(forces.objective, forces.method, list(OBJECTIVES), path, problems)
    program_objective = canonical_objective(forces.objective)

    defaults = model.defaults or TensionDefaultsModel()
    names = [c.name or f"cable{i}" for i, c in enumerate(model.cables)]
    check_unique(names, "cables", path, problems)
    anchors, attachments, lo, hi = [], [], [], []
    unbounded: list[int] = []
    for i, c in enumerate(model.cables):
        where = f"cables[{i}]"
        ok = _check_dim(c.anchor, d, path, f"{where}.anchor", problems)
        ok = _check_dim(c.attachment, d, path, f"{where}.attachment", problems) and ok
        t_lo = c.min_tension if c.min_tension is not None else (defaults.min_tension or 0.0)
        t_hi = c.max_tension if c.max_tension is not None else defaults.max_tension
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
    if problems:
        raise SpecError(problems)

    gravity = np.array(task.gravity) if task.gravity is not None else (np.array([0.0, -9.81]) if planar else np.array([0.0, 0.0, -9.81]))
    orientation = (model.pose.angle or 0.0,) if planar else (model.pose.rpy or (0.0, 0.0, 0.0))
    return CableSpec(
        source=SpecSource(path=path, name=model.name or Path(path).stem, sha256=sha, raw=raw),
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
