"""``system: legged`` specs (contract §2.2): schema and validated records.

Feet are contacts in the world frame with normals up out of the ground into
the foot; the torque reference point is the body's centre of mass.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any

import numpy as np
from pydantic import BeforeValidator, Field, StrictBool, ValidationError

from graspcli.contact.models import Contact
from graspcli.errors import Problem, SpecError
from graspcli.spec.checks import check_objective, check_unique
from graspcli.spec.grasp import (JACOBIAN, ContactModelSpec, DefaultsModel, FrictionMargin, TaskModel, _check_dim,
                                 contact_from_spec)
from graspcli.spec.records import SpecSource
from graspcli.spec.schema import (LIMIT_PAIR, Mass, Name, NonNegative, Point23, Positive, Strict, String, Vector, _fmt,
                                  choice, problems_from, stem_problem)
from graspcli.spec.schema import SchemaRef, built
from graspcli.tol import MAX_CONTACTS
from graspcli.typed import FloatArray, frozen


def _limit_pair(v: Any) -> tuple[float, float]:
    """[lo, hi] with null for an unlimited side → (lo, hi) with ±inf."""
    if v is None:  # a side may be null, the pair may not: the schema's [lo, hi] is a pair of numbers or nulls
        raise ValueError("expected a [lo, hi] pair, got null; write [null, null] for a joint without limits")
    if not isinstance(v, (list, tuple)) or len(v) not in LIMIT_PAIR.lengths:
        raise ValueError(f"expected a [lo, hi] pair (null for an unlimited side), got {_fmt(v)}")
    out = []
    for x, inf in zip(v, (-math.inf, math.inf)):
        if x is None:
            out.append(inf)
        elif isinstance(x, bool) or not isinstance(x, (int, float)) or not _finite(x):
            raise ValueError(f"expected a [lo, hi] pair of finite numbers (|x| <= {LIMIT_PAIR.entries.high:g}) or null, got {_fmt(v)}")
        else:
            out.append(float(x))
    if out[0] > out[1]:
        raise ValueError(f"expected lo <= hi, got [{out[0]:g}, {out[1]:g}]")
    return out[0], out[1]


def _finite(x: int | float) -> bool:
    try:
        return math.isfinite(float(x)) and float(x) in LIMIT_PAIR.entries
    except OverflowError:
        return False


LimitPair = Annotated[tuple[float, float], BeforeValidator(_limit_pair), LIMIT_PAIR]


class BodyModel(Strict):
    """``body:`` of a legged spec.

    Its ``mass`` [kg] and ``center_of_mass`` [m] (2- or 3-vector); problems at ``body.<key>``.
    """

    mass: Mass
    center_of_mass: Point23


class FootModel(ContactModelSpec):
    """One entry of ``feet:``.

    A contact (``position`` [m], inward ``normal``, ``model``, ``mu`` [-], ...) with the leg's optional
    ``jacobian`` rows, joint ``torque_limits`` ``[lo, hi]`` [N·m or N] and ``joints`` names; problems at
    ``feet[i].<key>``.
    """

    jacobian: Annotated[list[Vector], JACOBIAN] | None = None
    torque_limits: list[LimitPair] | None = None
    joints: list[Name] | None = None


class StanceForcesModel(Strict):
    """``forces:`` of a legged spec.

    The foot-force ``objective`` (default ``min_norm``) and ``method``, per-foot ``max_normal_force`` and
    ``min_normal_force`` [N], the friction ``cone`` (``exact`` or the linearised ``pyramid``) and the friction
    safety factor ``friction_margin`` s in (0, 1] (solve with s·mu); problems at ``forces.<key>``.
    """

    objective: String = "min_norm"
    method: String | None = None
    max_normal_force: Positive | None = None
    min_normal_force: NonNegative | None = None
    cone: choice("exact", "pyramid") = "exact"
    friction_margin: FrictionMargin | None = None


class LeggedModel(Strict):
    """A whole ``system.

    Legged`` document: the ``body``, contact ``defaults``, the ``feet`` (at most ``MAX_CONTACTS``), the
    ``task`` and ``forces`` settings. Unknown keys are refused; each problem is located at its field path
    (``feet[1].normal``).
    """

    system: choice("legged")
    schema_: SchemaRef = None
    name: Name | None = None
    planar: StrictBool = False
    body: BodyModel
    defaults: DefaultsModel | None = None
    feet: Annotated[list[FootModel], Field(max_length=MAX_CONTACTS)]
    task: TaskModel | None = None
    forces: StanceForcesModel | None = None


@dataclass(frozen=True)
class Leg:
    """A foot's leg: Jacobian, joint names and torque limits (τ = Jᵀ f, :mod:`graspcli.forces.limits`).

    Attributes
    ----------
    jacobian : (d or p, n) float
        World frame; maps joint rates to the body's velocity relative to the
        stance foot (minus the usual foot Jacobian), so τ = Jᵀ f is the torque
        the joints exert [m per rad or -].
    joints : tuple of str
    torque_limits : (n, 2) float or None
        [lo, hi] per joint [N·m or N], ±inf for an unlimited side.
    """

    jacobian: FloatArray
    joints: tuple[str, ...]
    torque_limits: FloatArray | None


@dataclass(frozen=True)
class StanceForces:
    """The ``forces:`` section of a stance."""

    objective: str = "min_norm"
    method: str | None = None
    max_normal_force: float | None = None
    min_normal_force: float | None = None
    cone: str = "exact"
    #: friction safety factor s in (0, 1]: forces solved with s·mu, friction use reported against mu (None: 1)
    friction_margin: float | None = None


@dataclass(frozen=True)
class LeggedSpec:
    """A validated ``system: legged`` spec.

    Attributes
    ----------
    feet : tuple of Contact
        World frame [m]; normals up out of the ground into the foot.
    legs : tuple of (Leg or None)
        One per foot.
    mass : float
        [kg]
    center_of_mass : (d,) float
        World frame; the torque reference point [m].
    gravity : (d,) float
        [m/s²]
    task_wrench : (p,) float
        About the COM, world frame [N, N·m].
    """

    source: SpecSource
    planar: bool
    feet: tuple[Contact, ...]
    legs: tuple[Leg | None, ...]
    mass: float
    center_of_mass: FloatArray
    gravity: FloatArray
    task_wrench: FloatArray
    forces: StanceForces
    warnings: tuple[str, ...] = ()
    system: str = "legged"

    @property
    def name(self) -> str:
        """The report name: the spec's ``name:``, else its file's stem."""
        return self.source.name


def _leg(foot: FootModel, name: str, d: int, p: int, where: str, path: str, problems: list[Problem]) -> Leg | None:
    if foot.jacobian is None:
        for key in ("torque_limits", "joints"):
            if getattr(foot, key) is not None:
                problems.append(Problem(path, f"{where}.{key}", "needs a jacobian (tau = J^T f)"))
        return None
    rows = foot.jacobian
    n = len(rows[0]) if rows else 0
    if len(rows) not in (d, p) or n == 0 or any(len(r) != n for r in rows):
        shape = f"{len(rows)} rows of lengths {sorted({len(r) for r in rows})}" if rows else "no rows"
        problems.append(Problem(path, f"{where}.jacobian", f"expected a {d} x n or {p} x n matrix (n >= 1 joints), got {shape}"))
        return None
    joints = tuple(foot.joints) if foot.joints is not None else tuple(f"{name}.q{j}" for j in range(n))
    if len(joints) != n:
        problems.append(Problem(path, f"{where}.joints", f"expected {n} joint names (one per jacobian column), got {len(joints)}"))
    first: dict[str, int] = {}  # a leg's joints name its Jacobian's columns: two alike would be one row of leg_joints twice
    for j, joint in enumerate(joints):
        if joint in first:
            problems.append(Problem(path, f"{where}.joints[{j}]",
                                    f"joint name {joint!r} is already used by {where}.joints[{first[joint]}]"))
        else:
            first[joint] = j
    limits = None
    if foot.torque_limits is not None:
        if len(foot.torque_limits) != n:
            problems.append(Problem(path, f"{where}.torque_limits", f"expected {n} [lo, hi] pairs (one per joint), got {len(foot.torque_limits)}"))
        else:
            limits = frozen(foot.torque_limits)
    return Leg(frozen(rows), joints, limits)


def build_legged(model: LeggedModel, path: str, raw: dict[str, Any], sha: str) -> LeggedSpec:
    """Check what the schema cannot, resolve defaults, and make the record."""
    from graspcli.spec.names import OBJECTIVES
    from graspcli.spec.objectives import canonical_objective

    problems: list[Problem] = []
    planar = model.planar
    d, p = (2, 3) if planar else (3, 6)
    _check_dim(model.body.center_of_mass, d, path, "body.center_of_mass", problems)
    task = model.task or built(TaskModel)()
    _check_dim(task.gravity, d, path, "task.gravity", problems)
    _check_dim(task.wrench, p, path, "task.wrench", problems)
    forces = model.forces or built(StanceForcesModel)()
    check_objective(forces.objective, forces.method, list(OBJECTIVES), path, problems, cable=False)
    if forces.min_normal_force is not None and forces.max_normal_force is not None and forces.min_normal_force > forces.max_normal_force:
        problems.append(Problem(path, "forces.min_normal_force",
                                f"expected at most max_normal_force ({forces.max_normal_force:g}), got {forces.min_normal_force:g}"))

    defaults = model.defaults or built(DefaultsModel)()
    if not model.feet:
        problems.append(Problem(path, "feet", "expected at least one foot"))
    feet: list[Contact] = []
    legs: list[Leg | None] = []
    names = [f.name or f"foot{i}" for i, f in enumerate(model.feet)]
    check_unique(names, "feet", path, problems)
    for i, f in enumerate(model.feet):
        where = f"feet[{i}]"
        foot = contact_from_spec(f, defaults, planar, where, path, problems, name=names[i])
        if foot is not None and forces.cone == "pyramid" and foot.model.has_torsion:
            problems.append(Problem(path, f"{where}.model", f"cone 'pyramid' is defined for point feet, not {foot.model.value!r}"))
        legs.append(_leg(f, names[i], d, p, where, path, problems))
        if foot is not None:
            feet.append(foot)
    if any(f.model.is_surface for f in feet):
        for i, f in enumerate(model.feet):
            if f.jacobian is not None:
                problems.append(Problem(path, f"feet[{i}].jacobian", "joint-torque limits are not supported in a "
                                                                     "stance with patch feet"))
    if len(feet) == len(model.feet):  # feet hold the body up against gravity (graspcli.spec.meshes)
        from graspcli.spec.meshes import foot_normal_problems

        g = task.gravity if task.gravity is not None else ([0.0, -9.81] if planar else [0.0, 0.0, -9.81])
        if len(g) == d:
            problems.extend(foot_normal_problems(feet, g, path))
    if model.name is None and (bad := stem_problem(path)) is not None:  # the stem names the output files
        problems.append(bad)
    if problems:
        raise SpecError(problems)

    gravity = np.array(task.gravity) if task.gravity is not None else (np.array([0.0, -9.81]) if planar else np.array([0.0, 0.0, -9.81]))
    wrench = np.array(task.wrench) if task.wrench is not None else np.zeros(p)
    return LeggedSpec(
        source=SpecSource(path=path, name=model.name or Path(path).stem, sha256=sha, raw=raw),
        planar=planar,
        feet=tuple(feet),
        legs=tuple(legs),
        mass=model.body.mass,
        center_of_mass=frozen(model.body.center_of_mass),
        gravity=frozen(gravity),
        task_wrench=frozen(wrench),
        forces=StanceForces(canonical_objective(forces.objective), forces.method, forces.max_normal_force,
                            forces.min_normal_force, forces.cone, forces.friction_margin),
    )


def load_legged(raw: dict[str, Any], path: str, sha: str) -> LeggedSpec:
    """Validate a ``system: legged`` mapping ``raw`` read from ``path`` (``sha``: sha256 of the file) into a :class:`LeggedSpec`.

    Raises
    ------
    SpecError
        every problem found, each located at its field path in ``path``.
    """
    try:
        model = LeggedModel.model_validate(raw)
    except ValidationError as exc:
        raise SpecError(problems_from(exc, LeggedModel, path)) from None
    return build_legged(model, path, raw, sha)
