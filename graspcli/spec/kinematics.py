"""``system: kinematics`` specs: rolling contacts, coordinated manipulation, postural synergies.

A kinematics spec has one or more of three sections, run by ``graspcli kinematics``:

* ``rolling`` — two surfaces in contact moved by a relative-velocity profile
  (Montana's equations);
* ``manipulation`` — the target hand (``hand:``) moves the object
  (``object:``, ``object_pose:``) it holds at ``contacts:`` along an object
  twist profile, fingertips rolling on it;
* ``synergies`` — eigenpostures of a posture set (CSV) of the hand, and
  grasps projected onto the first few.

Surfaces, records and every check of what the schema cannot say are here;
nothing is computed beyond what validation needs.
"""
from __future__ import annotations

import csv
import difflib
import hashlib
import io
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any

import numpy as np
from pydantic import BeforeValidator, Field, StrictBool, ValidationError

from graspcli.contact.models import ContactModel
from graspcli.errors import Problem, SpecError, in_named_file
from graspcli.geometry.surface import (CylinderChart, EllipsoidChart, ParametricSurface, PlaneChart, SphereChart,
                                       TorusChart, body_chart, box_face_chart, right_handed)
from graspcli.kinematics.integrate import INTERPOLATIONS, METHODS, Profile, step_counts
from graspcli.kinematics.montana import SurfacePair, contact_rates
from graspcli.spec.grasp import ObjectModel, _body, torque_length_problem
from graspcli.spec.hand import (JointValues, PoseModel, contact_finger, finger_fallbacks, hand_file_problems,
                                 load_hand, pose_matrix)
from graspcli.spec.meshes import read_file_bytes
from graspcli.spec.records import SpecSource
from graspcli.spec.yamlio import file_problem
from graspcli.spec.schema import (POSITIVE, VECTOR2, ModelName, Mu, Name, NonNegative, Number, Positive, PositiveInt, Strict,
                                  String, Vector, Vector3, VectorRange, _vector, choice, problems_from, stem_problem,
                                  vector_type)
from graspcli.spec.schema import SchemaRef
from graspcli.tol import MAX_CONTACTS, SURFACE_RTOL
from graspcli.typed import FloatArray, frozen

Vector2 = vector_type(VECTOR2)
#: the sizes [m] of the rolling surfaces given by several numbers (a torus's R > r is the check's)
SURFACE_SIZES = {"ellipsoid": VectorRange(POSITIVE, (3,)), "torus": VectorRange(POSITIVE, (2,))}


def _surface_sizes(kind: str):
    """The type of ``<surface>.<kind>``: a vector (checked by surface_chart) of :data:`SURFACE_SIZES`' range."""
    return Annotated[tuple[float, ...], BeforeValidator(_vector), SURFACE_SIZES[kind]]


TWIST_FRAMES = ("object", "palm")
SURFACE_KINDS = ("sphere", "ellipsoid", "cylinder", "torus", "plane")


# -- schema -----------------------------------------------------------------

class SurfaceModel(Strict):
    """A rolling surface.

    Exactly one of ``sphere`` radius [m], ``ellipsoid`` semi-axes [m], ``cylinder`` radius [m], ``torus`` [R,
    r] radii [m] or ``plane: true``; problems at ``rolling.finger.<kind>`` or ``rolling.object.<kind>``.
    """

    sphere: Positive | None = None
    ellipsoid: _surface_sizes("ellipsoid") | None = None
    cylinder: Positive | None = None
    torus: _surface_sizes("torus") | None = None
    plane: StrictBool | None = None


class RollingKnotModel(Strict):
    """One knot of ``rolling.profile.knots:``.

    Its ``time`` [s] and the relative ``sliding`` [m/s] and ``rolling`` [rad/s] velocities (2-vectors) and
    ``spin`` [rad/s]; problems at ``rolling.profile.knots[i].<key>``.
    """

    time: Number
    sliding: Vector2 = (0.0, 0.0)
    rolling: Vector2 = (0.0, 0.0)
    spin: Number = 0.0


class TwistKnotModel(Strict):
    """One knot of ``manipulation.profile.knots:``.

    Its ``time`` [s] and the object's ``linear`` [m/s] and ``angular`` [rad/s] velocities; problems at
    ``manipulation.profile.knots[i].<key>``.
    """

    time: Number
    linear: Vector3 = (0.0, 0.0, 0.0)
    angular: Vector3 = (0.0, 0.0, 0.0)


class RollingProfileModel(Strict):
    """``rolling.profile:``.

    The relative-motion knots and how they are interpolated (``interpolation``); problems at
    ``rolling.profile.<key>``.
    """

    interpolation: choice(*INTERPOLATIONS) = "linear"
    knots: list[RollingKnotModel]


class TwistProfileModel(Strict):
    """``manipulation.profile:``.

    The object-twist knots and how they are interpolated (``interpolation``); problems at
    ``manipulation.profile.<key>``.
    """

    interpolation: choice(*INTERPOLATIONS) = "linear"
    knots: list[TwistKnotModel]


class StartModel(Strict):
    """``rolling.start:``.

    The contact's chart coordinates on the ``finger`` and the ``object`` surfaces [-] and the angle ``psi``
    between their tangent frames [rad]; problems at ``rolling.start.<key>``.
    """

    finger: Vector2
    object: Vector2
    psi: Number = 0.0


class RollingModel(Strict):
    """``rolling:`` of a kinematics spec (Montana's contact equations).

    The ``finger`` and ``object`` surfaces, the ``start`` contact, the motion ``profile``, the integration
    ``step`` [s] and ``integrator``, and whether to report an ``error_estimate``; problems at
    ``rolling.<key>``.
    """

    finger: SurfaceModel
    object: SurfaceModel
    start: StartModel
    profile: RollingProfileModel
    step: Positive
    integrator: choice(*METHODS) = "rk4"
    error_estimate: StrictBool = True


class ManipulationModel(Strict):
    """``manipulation:`` of a kinematics spec.

    An object twist ``profile`` in ``twist_frame`` (``object`` or ``palm``), the integration ``step`` [s] and
    ``integrator``, a ``joint_speed_limit`` [rad/s or m/s] (one value or per joint) and ``error_estimate``;
    problems at ``manipulation.<key>``.
    """

    twist_frame: choice(*TWIST_FRAMES) = "object"
    profile: TwistProfileModel
    step: Positive
    integrator: choice(*METHODS) = "rk4"
    joint_speed_limit: Positive | dict[String, Positive] | None = None
    error_estimate: StrictBool = True


class KinematicContactModel(Strict):
    """One entry of ``contacts:`` of a kinematics spec.

    Its ``finger``, the contact ``position`` [m] or surface ``coordinates`` [-], the finger's ``joints`` [rad
    or m] (or ``ik``), contact ``model``, ``mu`` [-], ``mu_torsion`` [m] and an optional ``name``; problems at
    ``contacts[i].<key>``.
    """

    finger: Name
    position: Vector3 | None = None
    coordinates: Vector2 | None = None
    joints: JointValues | None = None
    model: ModelName | None = None
    mu: Mu | None = None
    mu_torsion: NonNegative | None = None
    name: Name | None = None


class ProjectionModel(Strict):
    """One entry of ``synergies.project:``.

    A posture to project on the first synergies, by ``posture`` name in the posture set or by its ``joints``
    [rad or m], with an optional report ``name``; problems at ``synergies.project[i].<key>``.
    """

    posture: String | None = None
    name: Name | None = None
    joints: Vector | None = None


class SynergiesModel(Strict):
    """``synergies:`` of a kinematics spec.

    The ``postures`` CSV file, the number of principal ``components`` kept and the postures to ``project``;
    problems at ``synergies.<key>``.
    """

    postures: String
    components: PositiveInt = 3
    project: list[ProjectionModel] = []


class KinematicsModel(Strict):
    """A whole ``system.

    Kinematics`` document: the ``hand`` file, ``object`` and ``object_pose``, the ``contacts`` (at most
    ``MAX_CONTACTS``) and at least one of ``rolling``, ``manipulation`` or ``synergies``. Unknown keys are
    refused; each problem is located at its field path.
    """

    system: choice("kinematics")
    schema_: SchemaRef = None
    name: Name | None = None
    hand: String | None = None
    object_: ObjectModel | None = Field(default=None, alias="object")
    object_pose: PoseModel | None = None
    contacts: Annotated[list[KinematicContactModel], Field(max_length=MAX_CONTACTS)] | None = None
    rolling: RollingModel | None = None
    manipulation: ManipulationModel | None = None
    synergies: SynergiesModel | None = None


# -- records ----------------------------------------------------------------

@dataclass(frozen=True)
class RollingSpec:
    """The ``rolling:`` section: two surfaces, where they touch, how they move.

    ``finger`` and ``object`` are charts with right-handed Gauss frames
    (:func:`graspcli.geometry.surface.right_handed`); ``shapes`` are their spec
    entries; ``start`` is η₀ = (u_f, v_f, u_o, v_o, ψ); ``profile`` knots hold
    [vx, vy, vz = 0, ωx, ωy, ωz].
    """

    finger: ParametricSurface
    object: ParametricSurface
    shapes: tuple[dict, dict]
    start: FloatArray
    profile: Profile
    step: float
    integrator: str
    error_estimate: bool


@dataclass(frozen=True)
class KinematicContactSpec:
    """One contact of a ``manipulation``: the finger, where it touches, its model.

    ``coordinates`` are the object chart's ``(u, v)`` at the contact; ``joints``
    None asks for inverse kinematics.
    """

    finger: str
    coordinates: FloatArray
    chart: ParametricSurface
    surface: str
    joints: FloatArray | None
    model: str
    mu: float
    mu_torsion: float
    name: str | None = None


@dataclass(frozen=True)
class ManipulationSpec:
    """The ``manipulation:`` section with the hand, the object and the contacts it needs."""

    hand: Any
    hand_path: str
    body: Any
    object_pose: FloatArray
    center_of_mass: FloatArray
    torque_length: float
    contacts: tuple[KinematicContactSpec, ...]
    profile: Profile
    twist_frame: str
    step: float
    integrator: str
    speed_limits: FloatArray | None  # per joint of the contacts' fingers, in contact order
    error_estimate: bool


@dataclass(frozen=True)
class SynergiesSpec:
    """The ``synergies:`` section: the hand, its posture set (N, n) and the grasps to project."""

    hand: Any
    hand_path: str
    postures_path: str
    names: tuple[str, ...]
    postures: FloatArray
    components: int
    projections: tuple[tuple[str, FloatArray], ...]


@dataclass(frozen=True)
class KinematicsSpec:
    """A validated ``system: kinematics`` spec."""

    source: SpecSource
    rolling: RollingSpec | None = None
    manipulation: ManipulationSpec | None = None
    synergies: SynergiesSpec | None = None
    warnings: tuple[str, ...] = ()
    system: str = field(default="kinematics")

    @property
    def name(self) -> str:
        """The report name: the spec's ``name:``, else its file's stem."""
        return self.source.name


# -- surfaces and profiles ------------------------------------------------------

def surface_chart(s: SurfaceModel, where: str, path: str, problems: list[Problem]) -> tuple[ParametricSurface, dict] | None:
    """The right-handed chart of a ``{sphere: r}``-style surface entry, and the entry."""
    given = [k for k in SURFACE_KINDS if getattr(s, k) is not None]
    if len(given) != 1:
        problems.append(Problem(path, where, f"expected exactly one of {', '.join(SURFACE_KINDS)}"
                                + (f", got {' and '.join(given)}" if given else "")))
        return None
    kind = given[0]
    val = getattr(s, kind)
    at = f"{where}.{kind}"
    if kind == "sphere":
        chart: ParametricSurface = SphereChart(val)
    elif kind == "cylinder":
        chart = CylinderChart(val)
    elif kind == "plane":
        if val is not True:
            problems.append(Problem(path, at, "write 'plane: true' for the plane z = 0 (outward normal +z)"))
            return None
        chart = PlaneChart()
    else:
        sizes = SURFACE_SIZES[kind]
        what = "[a, b, c] semi-axes" if kind == "ellipsoid" else "[R, r] (major and minor radius)"
        if len(val) not in sizes.lengths or any(sizes.entries.too_low(v) for v in val):
            problems.append(Problem(path, at, f"expected {what} of positive lengths [m], got {list(val)}"))
            return None
        if kind == "torus" and not val[0] > val[1]:
            problems.append(Problem(path, at, f"expected R > r for a ring torus, got R = {val[0]:g}, r = {val[1]:g}"))
            return None
        chart = EllipsoidChart(*val) if kind == "ellipsoid" else TorusChart(*val)
    return right_handed(chart), {kind: list(val) if isinstance(val, tuple) else val}


def _times(knots, where: str, path: str, problems: list[Problem]) -> bool:
    ok = True
    if not knots:
        problems.append(Problem(path, where, "expected at least one knot {time: ...}"))
        return False
    for i in range(1, len(knots)):
        if not knots[i].time > knots[i - 1].time:
            problems.append(Problem(path, f"{where}[{i}].time", f"expected a time after knots[{i - 1}] "
                                    f"({knots[i - 1].time:g} s), got {knots[i].time:g} s"))
            ok = False
    return ok


def _profile(model, values: list[list[float]], step: float, where: str, path: str,
             problems: list[Problem]) -> Profile | None:
    if not _times(model.knots, f"{where}.profile.knots", path, problems):
        return None
    prof = Profile(np.array([k.time for k in model.knots]), np.array(values), model.interpolation)
    try:
        step_counts(prof, step)
    except ValueError as exc:
        problems.append(Problem(path, f"{where}.step", str(exc)))
        return None
    return prof


def _rolling(m: RollingModel, path: str, problems: list[Problem]) -> RollingSpec | None:
    n0 = len(problems)
    f = surface_chart(m.finger, "rolling.finger", path, problems)
    o = surface_chart(m.object, "rolling.object", path, problems)
    values = [[*k.sliding, 0.0, *k.rolling, k.spin] for k in m.profile.knots]
    prof = _profile(m.profile, values, m.step, "rolling", path, problems)
    if len(problems) > n0 or f is None or o is None or prof is None:
        return None
    start = np.array([*m.start.finger, *m.start.object, m.start.psi])
    for name, chart, uv in (("finger", f[0], start[0:2]), ("object", o[0], start[2:4])):
        if not chart.inside(uv)[0]:
            problems.append(Problem(path, f"rolling.start.{name}", f"expected coordinates in the chart's box "
                                    f"{[list(chart.lower), list(chart.upper)]}, got {uv.tolist()}"))
    if len(problems) > n0:
        return None
    try:
        contact_rates(SurfacePair(f[0], o[0]), start, prof.values[0])
    except ValueError as exc:
        problems.append(Problem(path, "rolling.start", f"cannot start there: {exc}"))
        return None
    return RollingSpec(f[0], o[0], (f[1], o[1]), frozen(start), prof, float(m.step), m.integrator, m.error_estimate)


# -- the hand, the object and its contacts ------------------------------------

def _hand(model: KinematicsModel, base: Path, path: str, problems: list[Problem], files: list[tuple[str, str]]):
    """The hand the spec names and its path; the hand file, its URDF and meshes go to ``files`` as ``(path, sha256)`` of the bytes read."""
    if model.hand is None:
        return None, None
    hp = Path(os.path.normpath(base / model.hand))
    why = file_problem(hp)
    if why is not None:
        problems.append(Problem(path, "hand", f"hand file {why}: {hp}"))
        return None, None
    digests: dict[str, str] = {}
    try:
        hand, hfiles = load_hand(hp, digests)
    except SpecError as exc:
        problems.extend(hand_file_problems(exc, hp, path))
        return None, None
    if hand.couplings:  # the kinematics take every joint as free: a mimic joint would move on its own
        problems.append(Problem(path, "hand", f"hand {hand.name!r} has coupled (mimic) joints "
                                f"({', '.join(c.joint for c in hand.couplings)}); `graspcli kinematics` takes hands without them"))
        return None, None
    files.extend((f, digests[f]) for f in [str(hp), *hfiles])
    return hand, str(hp)


def _object_chart(body, c: KinematicContactModel, where: str, path: str, problems: list[Problem]):
    """(surface name, chart, (u, v)) of a contact on the object."""
    found = body_chart(body)
    if found is None:  # a box: the face the contact's position is on
        if c.position is None:
            problems.append(Problem(path, f"{where}.coordinates", "a box has one chart per face: give the contact's 'position'"))
            return None
        chart = box_face_chart(body.extents, c.position)
        name = "box face"
    else:
        name, chart = found[0], right_handed(found[1])
    uv = chart.coordinates(c.position)[0] if c.position is not None else np.array(c.coordinates)
    if not chart.inside(uv)[0]:
        problems.append(Problem(path, f"{where}.coordinates", f"expected coordinates in the {name}'s chart box "
                                f"{[list(chart.lower), list(chart.upper)]}, got {np.round(uv, 12).tolist()}"))
        return None
    try:
        chart.geometry(uv)
    except ValueError as exc:
        problems.append(Problem(path, f"{where}.{'position' if c.position is not None else 'coordinates'}", str(exc)))
        return None
    return name, chart, uv


def _speed_limits(limit, joints: list[str], path: str, problems: list[Problem]) -> FloatArray | None:
    if limit is None:
        return None
    if not isinstance(limit, dict):
        return frozen(np.full(len(joints), float(limit)))
    default = limit.get("default", np.inf)
    for key in limit:
        if key != "default" and key not in joints:
            near = difflib.get_close_matches(key, joints, n=1)
            hint = f" (did you mean {near[0]!r}?)" if near else f"; the contacts' fingers have {', '.join(joints)}"
            problems.append(Problem(path, f"manipulation.joint_speed_limit.{key}", f"no joint {key!r} moves in this manipulation{hint}"))
    return frozen(np.array([float(limit.get(j, default)) for j in joints]))


def _manipulation(model: KinematicsModel, hand, hand_path, base: Path, path: str,
                  problems: list[Problem]) -> ManipulationSpec | None:
    m = model.manipulation
    n0 = len(problems)
    for key in ("hand", "contacts"):
        if getattr(model, key) is None:
            problems.append(Problem(path, key, "required by the manipulation section"))
    if model.object_ is None:
        problems.append(Problem(path, "object", "required by the manipulation section"))
    values = [[*k.linear, *k.angular] for k in m.profile.knots]
    prof = _profile(m.profile, values, m.step, "manipulation", path, problems)
    if len(problems) > n0 or hand is None:
        return None
    obj = model.object_
    if obj.mesh is not None or obj.urdf is not None:  # a URDF object is a mesh too (and its files would go unrecorded)
        problems.append(Problem(path, "object.mesh" if obj.mesh is not None else "object.urdf",
                                "rolling contacts move on a chart of the surface: give the object as a "
                                "shape (sphere, ellipsoid, cylinder or box)"))
        return None
    body = _body(obj, False, base, path, problems)
    if body is None:
        return None
    com = np.array(obj.center_of_mass) if obj.center_of_mass is not None else body.centroid
    if com.size != 3:
        problems.append(Problem(path, "object.center_of_mass", f"expected a 3-vector, got {com.size} numbers"))
        return None
    lam = obj.torque_length if obj.torque_length is not None else body.max_distance(com)
    torque_length_problem(obj.torque_length, body, com, path, problems)
    tol = obj.surface_tolerance if obj.surface_tolerance is not None else SURFACE_RTOL * body.diagonal
    contacts, used, joints = [], {}, []
    if not model.contacts:
        problems.append(Problem(path, "contacts", "expected at least one contact"))
    for i, c in enumerate(model.contacts or []):
        where = f"contacts[{i}]"
        finger = contact_finger(hand, c.finger, i, used, path, problems)
        if finger is None:
            continue
        if not finger.radius > 0:
            problems.append(Problem(path, f"{where}.finger", f"finger {c.finger!r} has a point fingertip (radius 0): it cannot roll"))
            continue
        if (c.position is None) == (c.coordinates is None):
            problems.append(Problem(path, where, "expected exactly one of 'position' (object frame [m]) or 'coordinates' (the surface's [u, v])"))
            continue
        if c.position is not None:
            dist = float(body.surface_distance(np.array([c.position]))[0])
            if dist > tol:
                problems.append(Problem(path, f"{where}.position", f"contact is {dist:.6g} m from the object's surface "
                                        f"(tolerance {tol:.3g} m; set object.surface_tolerance to change it)"))
                continue
        found = _object_chart(body, c, where, path, problems)
        if found is None:
            continue
        q = c.joints
        if q is not None and q != "ik" and len(q) != finger.chain.n:
            problems.append(Problem(path, f"{where}.joints", f"finger {finger.name!r} has {finger.chain.n} joints "
                                    f"({', '.join(finger.joint_names)}), got {len(q)} values"))
            continue
        fb = finger_fallbacks(hand, c.finger)
        mdl = ContactModel(c.model or fb["model"])
        mut = c.mu_torsion if c.mu_torsion is not None else fb["mu_torsion"]
        if mdl.has_torsion and not mut > 0:
            problems.append(Problem(path, f"{where}.mu_torsion", f"expected a positive length for model {mdl.value!r}, got {mut:g}"))
            continue
        name, chart, uv = found
        contacts.append(KinematicContactSpec(
            c.finger, frozen(uv), chart, name, None if q is None or q == "ik" else frozen(np.array(q)), mdl.value,
            c.mu if c.mu is not None else fb["mu"], mut, c.name))
        joints.extend(finger.joint_names)
    limits = _speed_limits(m.joint_speed_limit, joints, path, problems)
    if len(problems) > n0:
        return None
    return ManipulationSpec(hand, hand_path, body, frozen(pose_matrix(model.object_pose)), frozen(com), float(lam),
                            tuple(contacts), prof, m.twist_frame, float(m.step), m.integrator, limits, m.error_estimate)


# -- postures ---------------------------------------------------------------

def read_posture_bytes(path: Path) -> bytes:
    """The bytes of the posture file ``path``, read once (a bounded regular file: :func:`graspcli.spec.meshes.read_file_bytes`).

    Raises
    ------
    SpecError
        Located at the CSV file.
    """
    return read_file_bytes(path, lambda msg: SpecError(Problem(str(path), "", msg)), "posture file")


def read_postures(path: Path, joint_names: tuple[str, ...]) -> tuple[tuple[str, ...], FloatArray]:
    """Postures from a CSV: a header with the hand's joint names (any order; an optional first
    column ``posture`` names the rows), one posture per row [rad or m].

    Returns names and the (N, n) postures in the hand's joint order.

    Raises
    ------
    SpecError
        Located at the CSV file and line.
    """
    return parse_postures(read_posture_bytes(path), path, joint_names)


def parse_postures(data: bytes, path: Path, joint_names: tuple[str, ...]) -> tuple[tuple[str, ...], FloatArray]:
    """:func:`read_postures` of the bytes ``data`` of the posture file ``path`` (UTF-8; any line ends, as text mode reads them)."""
    p = str(path)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise SpecError(Problem(p, "", f"cannot read posture file: {exc}")) from None
    text = text.replace("\r\n", "\n").replace("\r", "\n")  # what Path.read_text makes of them
    rows = [r for r in csv.reader(io.StringIO(text)) if r and any(cell.strip() for cell in r)]
    if not rows:
        raise SpecError(Problem(p, "", "expected a header of joint names and at least two postures, got an empty file"))
    header = [h.strip() for h in rows[0]]
    named = bool(header) and header[0] == "posture"
    cols = header[1:] if named else header
    problems = []
    for j, h in enumerate(cols):
        if h not in joint_names:
            near = difflib.get_close_matches(h, joint_names, n=1)
            hint = f" (did you mean {near[0]!r}?)" if near else ""
            problems.append(Problem(p, "line 1", f"column {h!r} is not a joint of the hand{hint}"))
        elif cols.index(h) != j:
            problems.append(Problem(p, "line 1", f"joint {h!r} has two columns"))
    missing = [j for j in joint_names if j not in cols]
    if missing:
        problems.append(Problem(p, "line 1", f"missing columns for joints {', '.join(missing)} (one column per joint of the hand)"))
    if problems:
        raise SpecError(problems)
    order = [cols.index(j) for j in joint_names]
    names, data = [], []
    for ln, r in enumerate(rows[1:], start=2):
        cells = [c.strip() for c in r]
        name = cells[0] if named else f"posture-{ln - 1}"
        vals = cells[1:] if named else cells
        if len(vals) != len(cols):
            problems.append(Problem(p, f"line {ln}", f"expected {len(cols) + named} values, got {len(cells)}"))
            continue
        try:
            nums = [float(v) for v in vals]
        except ValueError:
            bad = next(v for v in vals if not _is_number(v))
            problems.append(Problem(p, f"line {ln}", f"expected joint values [rad or m], got {bad!r}"))
            continue
        if not all(np.isfinite(nums)):
            problems.append(Problem(p, f"line {ln}", "expected finite joint values"))
            continue
        if name in names:
            problems.append(Problem(p, f"line {ln}", f"posture name {name!r} is used twice"))
            continue
        names.append(name)
        data.append([nums[k] for k in order])
    if problems:
        raise SpecError(problems)
    if len(data) < 2:
        raise SpecError(Problem(p, "", f"expected at least two postures, got {len(data)}"))
    return tuple(names), frozen(np.array(data))


def _is_number(v: str) -> bool:
    try:
        float(v)
    except ValueError:
        return False
    return True


def _synergies(model: KinematicsModel, hand, hand_path, base: Path, path: str, problems: list[Problem],
               files: list[tuple[str, str]]) -> SynergiesSpec | None:
    s = model.synergies
    if hand is None:
        if model.hand is None:
            problems.append(Problem(path, "hand", "required by the synergies section (the postures' hand)"))
        return None
    pp = Path(os.path.normpath(base / s.postures))
    if not pp.is_file():
        problems.append(Problem(path, "synergies.postures", f"posture file not found: {pp}"))
        return None
    try:
        data = read_posture_bytes(pp)  # parsed and hashed from these bytes: the run records what was read
        names, postures = parse_postures(data, pp, hand.joint_names)
    except SpecError as exc:
        problems.extend(in_named_file(exc.with_path(str(pp)).problems, path, "the posture file"))
        return None
    files.append((str(pp), hashlib.sha256(data).hexdigest()))
    N, n = postures.shape
    r = min(N - 1, n)
    n0 = len(problems)
    if s.components > r:
        problems.append(Problem(path, "synergies.components", f"{N} postures of {n} joints have at most {r} principal "
                                f"components, got {s.components}"))
    projections = []
    for i, pr in enumerate(s.project):
        where = f"synergies.project[{i}]"
        if (pr.posture is None) == (pr.joints is None):
            problems.append(Problem(path, where, "expected exactly one of 'posture' (a name in the posture file) or 'joints'"))
            continue
        if pr.posture is not None:
            if pr.posture not in names:
                near = difflib.get_close_matches(pr.posture, names, n=1)
                hint = f" (did you mean {near[0]!r}?)" if near else ""
                problems.append(Problem(path, f"{where}.posture", f"no posture {pr.posture!r} in {pp.name}{hint}"))
                continue
            projections.append((pr.name or pr.posture, postures[names.index(pr.posture)]))
        else:
            if len(pr.joints) != n:
                problems.append(Problem(path, f"{where}.joints", f"expected {n} joint values in the hand's order "
                                        f"({', '.join(hand.joint_names)}), got {len(pr.joints)}"))
                continue
            projections.append((pr.name or f"grasp-{i}", frozen(np.array(pr.joints))))
    if len(problems) > n0:
        return None
    return SynergiesSpec(hand, hand_path, str(pp), names, postures, s.components, tuple(projections))


def load_kinematics(raw: dict[str, Any], path: str, sha: str) -> KinematicsSpec:
    """Validate a ``system: kinematics`` spec into its record."""
    try:
        model = KinematicsModel.model_validate(raw)
    except ValidationError as exc:
        raise SpecError(problems_from(exc, KinematicsModel, path)) from None
    problems: list[Problem] = []
    base = Path(path).parent
    if model.rolling is None and model.manipulation is None and model.synergies is None:
        problems.append(Problem(path, "", "expected at least one of the sections rolling, manipulation, synergies"))
    if model.manipulation is None:
        for key in ("object", "object_pose", "contacts"):
            if getattr(model, "object_" if key == "object" else key) is not None:
                problems.append(Problem(path, key, "is used by a manipulation section only; add one or remove this key"))
    if model.hand is not None and model.manipulation is None and model.synergies is None:
        problems.append(Problem(path, "hand", "is used by the manipulation and synergies sections only; add one or remove this key"))
    files: list[tuple[str, str]] = []  # (path, sha256 of the bytes read) of each file the spec names
    hand, hand_path = _hand(model, base, path, problems, files)
    rolling = _rolling(model.rolling, path, problems) if model.rolling is not None else None
    manipulation = (_manipulation(model, hand, hand_path, base, path, problems)
                    if model.manipulation is not None else None)
    synergies = _synergies(model, hand, hand_path, base, path, problems, files) if model.synergies is not None else None
    if model.name is None and (bad := stem_problem(path)) is not None:  # the stem names the output files
        problems.append(bad)
    if problems:
        raise SpecError(problems)
    name = model.name or Path(path).stem
    source = SpecSource(path=path, name=name, sha256=sha, files=tuple(files), raw=raw)
    return KinematicsSpec(source, rolling, manipulation, synergies)
