"""``system: grasp`` specs (contract §2.1): schema and validated records."""
from __future__ import annotations

import functools
from pathlib import Path
from typing import Annotated, Any

import numpy as np
from pydantic import BeforeValidator, Field, StrictBool, ValidationError

from graspcli.contact.models import Contact, ContactModel
from graspcli.errors import MeshError, Problem, SpecError
from graspcli.geometry.primitives import Box, Cylinder, Ellipsoid, Sphere
from graspcli.spec.hand_refs import JointValues, PoseModel, finger_fallbacks, handless_problems
from graspcli.spec.records import ContactDefaults, ForcesSpec, GraspSpec, SamplingSpec, SpecSource, SynthesisSpec
from graspcli.spec.schema import (
    MATRIX,
    NONNEGATIVE,
    NUMBER,
    POSITIVE,
    Direction,
    MAX_SEED,
    Length,
    LimitPairs,
    Mass,
    ModelName,
    Mu,
    Name,
    NonNegative,
    NumberRange,
    Point23,
    Positive,
    Strict,
    String,
    Vector,
    Vector23,
    Vector36,
    VectorRange,
    Weight,
    _fmt,
    _matrix,
    _nonnegative,
    _nonzero_vector,
    _positive,
    _vector,
    bounded_int,
    choice,
    problems_from,
    stem_problem,
    vector_type,
)
from graspcli.spec.schema import SchemaRef, built
from graspcli.tol import (MAX_APPROACHES, MAX_CANDIDATES, MAX_CONE_EDGES, MAX_CONTACTS, MAX_DRAWS, MAX_LENGTH,
                          MAX_ROBUST_SAMPLES, MAX_SYNTHESIS_ITERATIONS, MAX_TASK_WRENCHES, MIN_MU_TORSION, MIN_SIZE,
                          PSI_TOL, ROBUST_MU_SIGMA, ROBUST_NORMAL_SIGMA, ROBUST_POSITION_SIGMA, SURFACE_RTOL,
                          TASK_MATRIX_SYMMETRY_ATOL, TASK_MATRIX_SYMMETRY_RTOL)
from graspcli.typed import frozen

MODEL_NAMES = tuple(m.value for m in ContactModel)

#: Seeds of numpy's generators: non-negative, within 64 bits.
Seed = bounded_int(0, MAX_SEED, "(a seed is a non-negative 64-bit integer)")
Count = bounded_int(1, MAX_CONTACTS, f"(the limit of {MAX_CONTACTS} contacts per spec)")
Candidates = bounded_int(1, MAX_CANDIDATES, "candidates (the limit of one spec; memory grows with it)")
Keep = bounded_int(1, MAX_CANDIDATES, "grasps kept (the limit of candidates)")
Draws = bounded_int(1, MAX_DRAWS, "draws (20 per candidate at the candidate limit)")
Approaches = bounded_int(1, MAX_APPROACHES, "approach angles (one per degree)")
ApproachSteps = bounded_int(1, MAX_APPROACHES, "approach steps")
Iterations = bounded_int(1, MAX_SYNTHESIS_ITERATIONS, "iterations")
RobustSamples = bounded_int(1, MAX_ROBUST_SAMPLES, "samples (each is a full metric evaluation)")
#: ``analysis.cone_edges``: the schema's range; below 3 edges is refused by build_grasp, not by the type's check
CONE_EDGES = NumberRange(3, MAX_CONE_EDGES, integer=True)
ConeEdges = bounded_int(1, CONE_EDGES.high, "edges per cone", stated=CONE_EDGES)

#: a length that may be 0 [m] (a torsional coefficient, a fingertip radius)
NONNEGATIVE_LENGTH = NumberRange(NONNEGATIVE.low, MAX_LENGTH)


def _nonnegative_length(v) -> float:
    f = _nonnegative(v)  # (bounded by MAX_ABS_NUMBER first, then by the length limit)
    if NONNEGATIVE_LENGTH.too_high(f):
        raise ValueError(f"expected a length of at most {NONNEGATIVE_LENGTH.high:g} m, got {_fmt(v)}")
    return f


NonNegativeLength = Annotated[float, BeforeValidator(_nonnegative_length), NONNEGATIVE_LENGTH]

#: an angle in degrees, (0, 180]
ANGLE_DEG = NumberRange(0, 180, low_open=True)


def _angle_deg(v) -> float:
    f = _nonnegative(v)
    if f not in ANGLE_DEG:
        raise ValueError(f"expected an angle in {ANGLE_DEG.interval} degrees, got {_fmt(v)}")
    return f


AngleDeg = Annotated[float, BeforeValidator(_angle_deg), ANGLE_DEG]

#: a friction safety factor s ∈ (0, 1]
FRICTION_MARGIN = NumberRange(0, 1, low_open=True)


def _friction_margin(v) -> float:
    f = _nonnegative(v)
    if f not in FRICTION_MARGIN:
        raise ValueError(f"expected a safety factor in {FRICTION_MARGIN.interval} (forces are solved with that fraction "
                         f"of mu), got {_fmt(v)}")
    return f


FrictionMargin = Annotated[float, BeforeValidator(_friction_margin), FRICTION_MARGIN]

#: ``analysis.robust.quantile`` [-]: positive (the type's check), at most 0.5 (build_grasp's)
QUANTILE = NumberRange(POSITIVE.low, 0.5, low_open=True)
Quantile = Annotated[float, BeforeValidator(_positive), QUANTILE]

#: ``object.shape.<kind>`` sizes [m] before ``object.scale``: how many and their range (the check of _body);
#: the length within these is the spec's dimension (planar: 2), the range after scale [MIN_SIZE, MAX_LENGTH]
SHAPE_SIZES = {
    "box": VectorRange(POSITIVE, (2, 3)),
    "cylinder": VectorRange(POSITIVE, (2,)),
    "ellipsoid": VectorRange(POSITIVE, (2, 3)),
    "rectangle": VectorRange(POSITIVE, (2,)),
    "ellipse": VectorRange(POSITIVE, (2,)),
}
#: a patch contact's full edge lengths [a, b] [m] (``contacts[i].size``)
PATCH_SIZE = VectorRange(NumberRange(MIN_SIZE, MAX_LENGTH), (2,))
#: a patch contact's ``edge`` direction: spatial only
EDGE = VectorRange(NUMBER, (3,))
#: a contact's or a foot's ``jacobian``: d or p rows (planar 2 or 3, spatial 3 or 6) of n >= 1 joint columns
JACOBIAN = VectorRange(MATRIX.entries, (2, 3, 6))
Jacobian = Annotated[tuple[tuple[float, ...], ...], BeforeValidator(_matrix), JACOBIAN]


def _sizes(kind: str):
    """The type of ``object.shape.<kind>``: a vector (checked by _body) of :data:`SHAPE_SIZES`' range."""
    return Annotated[tuple[float, ...], BeforeValidator(_vector), SHAPE_SIZES[kind]]


#: shape name → (planar only, spatial only, what it takes)
SHAPES = {
    "box": (False, False, "full extents [a, b, c] (planar: [a, b])"),
    "sphere": (False, False, "a radius r"),
    "cylinder": (False, True, "[r, h], axis z"),
    "ellipsoid": (False, False, "semi-axes [a, b, c] (planar: [a, b])"),
    "rectangle": (True, False, "full extents [a, b]"),
    "disk": (True, False, "a radius r"),
    "ellipse": (True, False, "semi-axes [a, b]"),
}
#: planar names of the primitives they are (box, sphere, ellipsoid with d = 2)
PLANAR_SHAPES = {"rectangle": "box", "disk": "sphere", "ellipse": "ellipsoid"}


class ShapeModel(Strict):
    """``object.shape:``.

    Exactly one primitive and its sizes [m] before ``object.scale``: ``box`` (``rectangle`` in the plane) full
    extents, ``sphere`` (``disk``) a radius, ``cylinder`` ``[r, h]`` about z, ``ellipsoid`` (``ellipse``)
    semi-axes; problems at ``object.shape.<kind>``.
    """

    box: _sizes("box") | None = None
    sphere: Length | None = None
    cylinder: _sizes("cylinder") | None = None
    ellipsoid: _sizes("ellipsoid") | None = None
    rectangle: _sizes("rectangle") | None = None
    disk: Length | None = None
    ellipse: _sizes("ellipse") | None = None


class ObjectModel(Strict):
    """``object:`` of a grasp spec.

    A ``mesh`` file or a ``shape`` (or a ``urdf``), its ``scale`` [-], ``mass`` [kg], ``center_of_mass`` [m],
    the torque-scaling length ``torque_length`` λ [m], how far explicit contacts may lie from the surface
    (``surface_tolerance`` [m]) and their normals from the inward normal (``normal_tolerance`` [deg], in (0,
    180]); problems at ``object.<key>``.
    """

    mesh: String | None = None
    shape: ShapeModel | None = None
    scale: Length = 1.0
    mass: Mass | None = None
    center_of_mass: Point23 | None = None
    torque_length: Length | None = None
    surface_tolerance: Length | None = None
    urdf: String | None = None
    normal_tolerance: AngleDeg | None = None


class DefaultsModel(Strict):
    """``defaults:`` for every contact that does not set its own.

    Contact ``model``, Coulomb friction ``mu`` [-] and torsional friction ``mu_torsion`` [m]; problems at
    ``defaults.<key>``.
    """

    model: ModelName | None = None
    mu: Mu | None = None
    mu_torsion: NonNegativeLength | None = None


class ContactModelSpec(Strict):
    """One entry of ``contacts:``.

    ``position`` [m] and inward ``normal`` (non-zero), contact ``model``, ``mu`` [-], ``mu_torsion`` [m], an
    optional ``name``; a ``patch``'s full edge lengths ``size`` [a, b] [m] along t1, t2 and the ``edge`` direction
    t1 is turned to; with a hand, its ``finger``, ``joints`` [rad or m] (or ``ik``), ``jacobian`` and joint
    ``torque_limits`` [N·m or N]; problems at ``contacts[i].<key>``.
    """

    position: Point23
    normal: Direction
    model: ModelName | None = None
    mu: Mu | None = None
    mu_torsion: NonNegativeLength | None = None
    name: Name | None = None
    size: Annotated[tuple[float, ...], BeforeValidator(_vector), PATCH_SIZE] | None = None
    edge: vector_type(EDGE, _nonzero_vector) | None = None
    finger: Name | None = None
    joints: JointValues | None = None
    jacobian: Jacobian | None = None
    torque_limits: LimitPairs | None = None


class SamplingModel(Strict):
    """``sampling:`` of a grasp spec.

    ``method`` (``antipodal`` or ``surface``), ``fingers`` per grasp, ``candidates`` drawn, best ``keep``
    reported, ``seed``, fingertip ``finger_radius`` [m], ``smooth_normals``, the draw budget ``max_draws``,
    and for a hand the ``approaches`` tried, ``approach_distance`` [m] and ``approach_steps``; problems at
    ``sampling.<key>``.
    """

    method: choice("antipodal", "surface") = "antipodal"
    fingers: Count = 2
    candidates: Candidates = 1000
    keep: Keep = 100
    seed: Seed = 0
    finger_radius: NonNegativeLength = 0.008
    smooth_normals: StrictBool = False
    max_draws: Draws | None = None
    approaches: Approaches = 8
    approach_distance: NonNegativeLength = 0.05
    approach_steps: ApproachSteps = 5


class SynthesisModel(Strict):
    """``synthesis:`` of a grasp spec (MLS §5.5).

    The ``start`` contact points [m] (at most ``MAX_CONTACTS``), ``max_iterations`` of the descent and its
    stopping ``tolerance`` on ψ [-]; problems at ``synthesis.<key>``.
    """

    start: Annotated[list[Vector23], Field(max_length=MAX_CONTACTS)]
    max_iterations: Iterations = 200
    tolerance: Positive = PSI_TOL


class TaskModel(Strict):
    """``task:``.

    The ``gravity`` vector [m/s²] acting on the object's mass and an extra external ``wrench`` [N, N·m] (3
    entries planar, 6 spatial); problems at ``task.<key>``.
    """

    gravity: Point23 | None = None
    wrench: Vector36 | None = None


class RobustModel(Strict):
    """``analysis.robust:``.

    The seeded Monte Carlo of the robust metrics: ``samples``, standard deviations of friction (``mu_sigma``
    [-]), positions (``position_sigma`` [m]) and normals (``normal_sigma`` [rad]), the reported lower
    ``quantile`` [-] and the ``seed``; problems at ``analysis.robust.<key>``.
    """

    samples: RobustSamples = 100
    mu_sigma: NonNegative = ROBUST_MU_SIGMA
    position_sigma: NonNegativeLength = ROBUST_POSITION_SIGMA
    normal_sigma: NonNegative = ROBUST_NORMAL_SIGMA
    quantile: Quantile = 0.05
    seed: Seed = 0


class AnalysisModel(Strict):
    """``analysis:`` of a grasp spec.

    The ``quality`` metric names, ``cone_edges`` of the linearised cones, a task ellipsoid's ``task_matrix``
    (rows of 6- or 3-vectors), a task polytope's ``task_wrenches`` and the ``robust`` settings; problems at
    ``analysis.<key>``.
    """

    quality: Annotated[list[String], Field(max_length=256)] | None = None
    cone_edges: ConeEdges = 8
    task_matrix: Annotated[list[Vector], Field(max_length=6)] | None = None
    task_wrenches: Annotated[list[Vector36], Field(max_length=MAX_TASK_WRENCHES)] | None = None
    robust: RobustModel | None = None


class ForcesModel(Strict):
    """``forces:`` of a grasp spec.

    The ``objective`` (default ``min_normal_sum``) and solver ``method``, a ``max_normal_force`` [N] per
    contact, the LMI weights ``C`` (analytic centre), ``Wp`` and ``Wb`` (barrier; a scalar, a diagonal or a
    matrix), the dynamic torque-constraint band ``torque_band`` β [-] and the friction safety factor
    ``friction_margin`` s in (0, 1] (solve with s·mu); problems at ``forces.<key>``.
    """

    objective: String = "min_normal_sum"
    method: String | None = None
    max_normal_force: Positive | None = None
    C: Weight | None = None
    Wp: Weight | None = None
    Wb: Weight | None = None
    torque_band: Positive | None = None
    friction_margin: FrictionMargin | None = None


class GraspModel(Strict):
    """A whole ``system.

    Grasp`` document: the ``object``, ``defaults`` and explicit ``contacts`` (at most ``MAX_CONTACTS``), or
    ``sampling`` or ``synthesis`` of them, the ``task``, ``analysis`` and ``forces`` settings, and an optional
    ``hand`` file with its ``object_pose``. Unknown keys are refused; each problem is located at its field
    path (``contacts[2].normal``).
    """

    system: choice("grasp") = "grasp"
    schema_: SchemaRef = None
    name: Name | None = None
    planar: StrictBool = False
    object_: ObjectModel = Field(alias="object")
    defaults: DefaultsModel | None = None
    contacts: Annotated[list[ContactModelSpec], Field(max_length=MAX_CONTACTS)] | None = None
    sampling: SamplingModel | None = None
    synthesis: SynthesisModel | None = None
    task: TaskModel | None = None
    analysis: AnalysisModel | None = None
    forces: ForcesModel | None = None
    hand: String | None = None
    object_pose: PoseModel | None = None


#: How far a given torque_length λ may lie from the object's reach (the largest distance from the centre
#: of mass to its surface, the default λ), as a factor either way. λ scales the grasp map's torque rows
#: by 1/λ; measured on a soft two-contact box of reach 0.087 m: ε is right from λ = 1e-5 to 1e4 m and
#: comes out 0 at 1e-6 and 1e6 m (the hull's flatness tests then see one scale only), and at 1e-11 m the
#: rank test drops the force rows (force closure false, forces failed). 1e3 either way keeps ≥ 50× from
#: the first wrong answer and admits every λ of the literature (a fraction to a few times the object).
TORQUE_LENGTH_SPAN = 1e3


def torque_length_problem(given: float | None, body, com, path: str, problems: list) -> None:
    """A problem at ``object.torque_length`` when the given λ lies more than :data:`TORQUE_LENGTH_SPAN` from the reach."""
    if given is None:
        return
    reach = float(body.max_distance(com))
    if reach > 0 and not (reach / TORQUE_LENGTH_SPAN <= given <= reach * TORQUE_LENGTH_SPAN):
        problems.append(Problem(path, "object.torque_length", (
            f"expected a length within a factor {TORQUE_LENGTH_SPAN:g} of the object's reach ({reach:.6g} m, the "
            f"default), i.e. {reach / TORQUE_LENGTH_SPAN:.3g} ... {reach * TORQUE_LENGTH_SPAN:.3g} m, got {given:g} m "
            f"(λ scales the torques: beyond it the metrics and the rank test see one scale only)")))


def _body(obj: ObjectModel, planar: bool, base: Path, path: str, problems: list[Problem]):
    if sum(x is not None for x in (obj.mesh, obj.shape, obj.urdf)) != 1:
        problems.append(Problem(path, "object", "expected exactly one of 'mesh' or 'shape' (or 'urdf')"))
        return None
    d = 2 if planar else 3
    if obj.mesh is not None or obj.urdf is not None:
        key = "mesh" if obj.mesh is not None else "urdf"
        if planar:
            problems.append(Problem(path, f"object.{key}", f"a planar spec takes a primitive shape, not a {key}"))
            return None
        from graspcli.spec.meshes import load_mesh, load_urdf_object

        try:
            if key == "urdf":
                return load_urdf_object((base / obj.urdf), obj.scale, spec_path=path, mass=obj.mass)
            return load_mesh((base / obj.mesh), obj.scale, spec_path=path, mass=obj.mass)
        except MeshError as exc:
            problems.extend(exc.problems)
            return None
    sh = obj.shape
    given = [k for k in SHAPES if getattr(sh, k) is not None]
    if len(given) != 1:
        names = [k for k, (p_only, s_only, _) in SHAPES.items() if not (s_only if planar else p_only)]
        problems.append(Problem(path, "object.shape", f"expected exactly one of {', '.join(names)}"
                                + (f", got {', '.join(given)}" if given else "")))
        return None
    kind = given[0]
    val = getattr(sh, kind)
    sizes = SHAPE_SIZES.get(kind)
    s = obj.scale
    where = f"object.shape.{kind}"
    planar_only, spatial_only, what = SHAPES[kind]
    if planar_only and not planar:
        problems.append(Problem(path, where, f"{kind!r} is a planar shape (set 'planar: true'); a spatial spec takes "
                                             f"{ {'rectangle': 'box', 'disk': 'sphere', 'ellipse': 'ellipsoid'}[kind]!r}"))
        return None
    if spatial_only and planar:
        problems.append(Problem(path, where, "a cylinder has no planar form; use rectangle, disk or ellipse"))
        return None
    kind = PLANAR_SHAPES.get(kind, kind)
    if kind == "sphere":
        if not MIN_SIZE <= val * s <= MAX_LENGTH:
            problems.append(Problem(path, where, f"expected a size in [{MIN_SIZE:g}, {MAX_LENGTH:g}] m after scale, got {val * s:g} m"))
            return None
        return Sphere(val * s, dim=d)
    want = {"box": d, "ellipsoid": d, "cylinder": 2}[kind]
    if len(val) != want:
        problems.append(Problem(path, where, f"expected {what} of positive numbers, got {len(val)} numbers"))
        return None
    if any(sizes.entries.too_low(v) for v in val):
        problems.append(Problem(path, where, f"expected positive sizes, got {list(val)}"))
        return None
    val = tuple(v * s for v in val)
    if max(val) > MAX_LENGTH or min(val) < MIN_SIZE:
        problems.append(Problem(path, where, f"expected sizes in [{MIN_SIZE:g}, {MAX_LENGTH:g}] m after scale, "
                                             f"got {', '.join(f'{v:g}' for v in val)} m"))
        return None
    if kind == "box":
        return Box(val)
    if kind == "ellipsoid":
        return Ellipsoid(val)
    return Cylinder(val[0], val[1])


@functools.cache
def _default(model: type[Strict]) -> Strict:
    """The section ``model`` of a spec that leaves it out: one instance per model (they are frozen)."""
    return built(model)()


def _check_dim(vec, d: int, path: str, field: str, problems: list[Problem]) -> bool:
    if vec is not None and len(vec) != d:
        kind = "planar" if d == 2 else "spatial"
        problems.append(Problem(path, field, f"expected a {d}-vector (the spec is {kind}), got {len(vec)} numbers"))
        return False
    return True


def contact_from_spec(
    c: ContactModelSpec, defaults: DefaultsModel, planar: bool, where: str, path: str,
    problems: list[Problem], name: str | None = None, fallbacks: dict | None = None,
) -> Contact | None:
    """The Contact of one spec entry; None after a problem.

    Model and friction come from the entry, else ``fallbacks`` (e.g. the
    finger of a target hand), else ``defaults``.
    """
    fb = fallbacks or {}
    d = 2 if planar else 3
    ok = _check_dim(c.position, d, path, f"{where}.position", problems)
    ok = _check_dim(c.normal, d, path, f"{where}.normal", problems) and ok
    # where each value comes from, so that a problem names the key that holds it
    model_from = f"{where}.model" if c.model else (None if fb.get("model") else "defaults.model")
    mdl = ContactModel(c.model or fb.get("model") or defaults.model or "point")
    mu = c.mu if c.mu is not None else fb.get("mu", defaults.mu if defaults.mu is not None else 0.5)
    if c.mu_torsion is not None:
        mut, mut_from = c.mu_torsion, f"{where}.mu_torsion"
    elif "mu_torsion" in fb:
        mut, mut_from = fb["mu_torsion"], f"{where}.finger"
    else:
        mut = defaults.mu_torsion or 0.0
        mut_from = "defaults.mu_torsion" if (defaults.mu_torsion is not None or model_from == "defaults.model") else f"{where}.mu_torsion"
    if planar and mdl.has_torsion:
        _add_once(problems, Problem(path, model_from or f"{where}.finger",
                                    f"model {mdl.value!r} has no planar meaning; use 'point' or 'frictionless'"))
        ok = False
    elif mdl.has_torsion and mut <= 0:
        if mut_from == f"{where}.mu_torsion" and c.mu_torsion is None:
            msg = f"required: a positive length for model {mdl.value!r} [m] (give mu_torsion here or in defaults)"
        elif mut_from == f"{where}.finger":
            msg = f"expected a positive length for model {mdl.value!r}; the finger's mu_torsion is {mut:g}"
        elif mut_from == "defaults.mu_torsion" and defaults.mu_torsion is None:
            msg = f"required: a positive length for model {mdl.value!r} of defaults.model [m]"
        else:
            msg = f"expected a positive length for model {mdl.value!r}, got {mut:g}"
        _add_once(problems, Problem(path, mut_from, msg))
        ok = False
    elif mdl.has_torsion and mut < MIN_MU_TORSION:
        _add_once(problems, Problem(path, mut_from, f"expected mu_torsion of at least {MIN_MU_TORSION:g} m for model "
                                                    f"{mdl.value!r} (below it, use model 'point'), got {mut:g}"))
        ok = False
    size, frame = _patch_geometry(c, mdl, planar, where, path, problems, model_from)
    if mdl.is_surface and size is None:
        ok = False
    if not ok:
        return None
    if mdl.is_surface:
        mut = 0.0  # a patch resists torsion through its size, not a torsional coefficient
    return Contact(np.array(c.position), np.array(c.normal), mdl, mu, mut, frame=frame,
                   name=c.name if name is None else name, size=size)


def _patch_geometry(c: ContactModelSpec, mdl: ContactModel, planar: bool, where: str, path: str,
                    problems: list[Problem], model_from: str | None):
    """A patch's ``size`` (a, b) [m] and frame (t1 along ``edge``); (None, None) for other models or after a problem."""
    if not mdl.is_surface:
        for key in ("size", "edge"):
            if getattr(c, key) is not None:
                problems.append(Problem(path, f"{where}.{key}", f"only a 'patch' contact has a {key}; this one is {mdl.value!r}"))
        return None, None
    if planar:
        _add_once(problems, Problem(path, model_from or f"{where}.finger",
                                    "model 'patch' is a spatial surface contact; a planar spec takes point contacts"))
        return None, None
    from graspcli.contact.patch import patch_frame  # patches only (it loads the conic layer)

    if c.mu_torsion is not None:
        problems.append(Problem(path, f"{where}.mu_torsion", "a patch resists torsion through its corners; it takes no mu_torsion"))
    if c.size is None:
        problems.append(Problem(path, f"{where}.size", "required for model 'patch': full edge lengths [a, b] along t1, t2 [m]"))
        return None, None
    if len(c.size) not in PATCH_SIZE.lengths or any(v not in PATCH_SIZE.entries for v in c.size):
        problems.append(Problem(path, f"{where}.size", f"expected two edge lengths [a, b] in {PATCH_SIZE.entries.interval} m, "
                                                       f"got {list(c.size)}"))
        return None, None
    frame = None
    if c.edge is not None:
        if len(c.edge) not in EDGE.lengths:
            problems.append(Problem(path, f"{where}.edge", f"expected a 3-vector, got {len(c.edge)} numbers"))
            return None, None
        try:
            frame = patch_frame(np.array(c.normal), np.array(c.edge))
        except ValueError as exc:
            problems.append(Problem(path, f"{where}.edge", str(exc).removeprefix("edge: ")))
            return None, None
    return (float(c.size[0]), float(c.size[1])), frame


def _add_once(problems: list[Problem], problem: Problem) -> None:
    """A problem of a shared key (``defaults.*``) is reported once, not once per contact."""
    if problem not in problems:
        problems.append(problem)


def _check_surface_contacts(model: GraspModel, defaults: ContactDefaults, planar: bool, path: str,
                            problems: list[Problem]) -> None:
    """What sampled or synthesised contacts need of the spec (their model comes from ``defaults``)."""
    section = "sampling" if model.sampling is not None else "synthesis"
    if planar:
        problems.append(Problem(path, section, "contact sampling and synthesis are spatial; a planar spec takes explicit contacts"))
    mdl = ContactModel(defaults.model)
    if mdl.is_surface:
        problems.append(Problem(path, "defaults.model", f"{section} places fingertip points; model 'patch' needs explicit "
                                                        "contacts with a size"))
    if mdl.has_torsion and defaults.mu_torsion <= 0:
        problems.append(Problem(path, "defaults.mu_torsion", f"expected a positive length for model {mdl.value!r} of {section} contacts, got {defaults.mu_torsion:g}"))
    elif mdl.has_torsion and defaults.mu_torsion < MIN_MU_TORSION:
        problems.append(Problem(path, "defaults.mu_torsion", f"expected mu_torsion of at least {MIN_MU_TORSION:g} m for model "
                                                             f"{mdl.value!r} (below it, use model 'point'), got {defaults.mu_torsion:g}"))
    s = model.sampling
    if s is not None and s.method == "antipodal":
        if s.fingers < 2:
            problems.append(Problem(path, "sampling.fingers", f"antipodal sampling places two contacts first; expected fingers >= 2, got {s.fingers}"))
        if not mdl.has_friction:
            problems.append(Problem(path, "defaults.model", "antipodal sampling tests friction cones; use a model with friction or method 'surface'"))
    y = model.synthesis
    if y is not None:
        if len(y.start) < 1:
            problems.append(Problem(path, "synthesis.start", "expected one start per finger, got none"))
        if model.object_.shape is not None and model.object_.shape.box is not None:
            problems.append(Problem(path, "object.shape", "synthesis moves contacts along a smooth chart: use a sphere, ellipsoid, cylinder or a mesh"))
        dims = {len(v) for v in y.start}
        if len(dims) > 1:
            problems.append(Problem(path, "synthesis.start", "expected all starts as surface coordinates [u, v] or all as points [x, y, z], not a mix"))
        elif dims == {2} and model.object_.mesh is not None:
            problems.append(Problem(path, "synthesis.start", "a mesh has no global chart: give start points as [x, y, z]"))
def _joint_limits(c: ContactModelSpec, index: int | None, d: int, p: int, where: str, path: str,
                  problems: list[Problem], jacobians: dict, torque_limits: dict) -> None:
    """Check a contact's ``jacobian`` (d or p rows) and ``torque_limits`` (one [lo, hi] per column)."""
    if c.torque_limits is not None and c.jacobian is None:
        problems.append(Problem(path, f"{where}.torque_limits", "torque limits need the contact's 'jacobian' (tau = J^T f)"))
        return
    if c.jacobian is None:
        return
    J = np.array(c.jacobian, dtype=float)
    if J.shape[0] not in (d, p):
        problems.append(Problem(path, f"{where}.jacobian", f"expected {d} rows (tip velocity) or {p} rows (tip twist), got {J.shape[0]}"))
        return
    if c.torque_limits is not None and len(c.torque_limits) != J.shape[1]:
        problems.append(Problem(path, f"{where}.torque_limits", f"expected {J.shape[1]} [lo, hi] pairs (one per jacobian column), got {len(c.torque_limits)}"))
        return
    if index is None:
        return
    jacobians[index] = J
    if c.torque_limits is not None:
        torque_limits[index] = np.array(c.torque_limits, dtype=float)


def _check_weights(forces_m: ForcesModel, contacts: list[Contact], torque_limits: dict, path: str, problems: list[Problem]) -> None:
    """The LMI weights must fit P's rows (contacts' blocks, then the finite torque-limit sides)."""
    if all(getattr(forces_m, name) is None for name in ("C", "Wp", "Wb")):
        return  # nothing to check, and the LMI model's import is start-up time
    from graspcli.forces.lmi.model import p_sizes
    from graspcli.forces.program import weight_matrix

    rows = int(sum(np.isfinite(L).sum() for L in torque_limits.values()))
    sizes = p_sizes(contacts) + (1,) * rows
    for name in ("C", "Wp", "Wb"):
        value = getattr(forces_m, name)
        if value is None:
            continue
        try:
            weight_matrix(name, np.array(value, dtype=float), sizes, rows)
        except ValueError as exc:
            problems.append(Problem(path, f"forces.{name}", str(exc).removeprefix(f"{name}: ")))


def _analysis_extras(analysis: AnalysisModel, quality: tuple[str, ...], p: int, path: str, problems: list[Problem]):
    """``analysis.task_matrix``, ``analysis.task_wrenches`` and ``analysis.robust`` as arrays and records."""
    from graspcli.spec.records import RobustSettings

    task_matrix = task_wrenches = None
    if analysis.task_matrix is not None and analysis.task_wrenches is not None:
        problems.append(Problem(path, "analysis.task_wrenches", "give either task_matrix (an ellipsoid) or task_wrenches (a polytope), not both"))
    if analysis.task_matrix is not None:
        rows = analysis.task_matrix
        if len(rows) != p or any(len(r) != p for r in rows):
            problems.append(Problem(path, "analysis.task_matrix", f"expected a {p}x{p} matrix (the wrench dimension), got {len(rows)} rows of lengths {[len(r) for r in rows]}"))
        else:
            A = np.array(rows, dtype=float)
            if not np.allclose(A, A.T, rtol=TASK_MATRIX_SYMMETRY_RTOL, atol=TASK_MATRIX_SYMMETRY_ATOL * np.abs(A).max()):
                problems.append(Problem(path, "analysis.task_matrix", "expected a symmetric matrix"))
            elif np.linalg.eigvalsh(A).min() <= 0:
                problems.append(Problem(path, "analysis.task_matrix", f"expected a positive definite matrix, got smallest eigenvalue {np.linalg.eigvalsh(A).min():.3g}"))
            else:
                task_matrix = frozen(0.5 * (A + A.T))
    if analysis.task_wrenches is not None:
        ws = analysis.task_wrenches
        bad = [i for i, w in enumerate(ws) if len(w) != p]
        for i in bad:
            problems.append(Problem(path, f"analysis.task_wrenches[{i}]", f"expected a {p}-vector (the wrench dimension), got {len(ws[i])} numbers"))
        if not ws:
            problems.append(Problem(path, "analysis.task_wrenches", "expected at least one wrench"))
        elif not bad:
            W = np.array(ws, dtype=float)
            for i in np.flatnonzero(~np.any(W != 0, axis=1)):
                problems.append(Problem(path, f"analysis.task_wrenches[{i}]", "expected a non-zero wrench"))
            task_wrenches = frozen(W)
    robust = None
    r = analysis.robust if analysis.robust is not None else _default(RobustModel)  # stated non-zero σ's by default
    if r.quantile not in QUANTILE:
        problems.append(Problem(path, "analysis.robust.quantile", f"expected a number in {QUANTILE.interval}, got {r.quantile:g}"))
    else:
        robust = RobustSettings(r.samples, r.mu_sigma, r.position_sigma, r.normal_sigma, r.quantile, r.seed)
    return task_matrix, task_wrenches, robust


def _check_metric_needs(quality, contacts, mass, task, p: int, path: str, problems: list[Problem]) -> None:
    """Metrics that need something of the spec: a load, or contacts with LMI blocks."""
    from graspcli.spec.names import NEEDS_EXTERNAL_WRENCH, NEEDS_LMI, base_metric

    loaded = (mass is not None and (task.gravity is None or any(task.gravity))) or (task.wrench is not None and any(task.wrench))
    for i, q in enumerate(quality):
        b = base_metric(q)
        if b in NEEDS_EXTERNAL_WRENCH and not loaded:
            problems.append(Problem(path, f"analysis.quality[{i}]", f"{q} measures along the external wrench, which is zero here (give object.mass or task.wrench)"))
        if b in NEEDS_LMI and contacts and any(not c.model.has_lmi_block for c in contacts):
            problems.append(Problem(path, f"analysis.quality[{i}]", f"{q} needs the contacts' LMI blocks; soft-linear contacts have none (use 'soft')"))


def build_grasp(model: GraspModel, path: str, raw: dict[str, Any], sha: str) -> GraspSpec:
    """Check what the schema cannot, resolve defaults, and make the record."""
    from graspcli.spec.names import (CABLE_ONLY_OBJECTIVES, DEFAULT_METRICS, METHOD_OBJECTIVES, METRICS, OBJECTIVES,
                                     methods_for)
    from graspcli.spec.objectives import canonical_objective

    problems: list[Problem] = []
    planar = model.planar
    d, p = (2, 3) if planar else (3, 6)
    base = Path(path).parent
    obj = model.object_
    body = _body(obj, planar, base, path, problems)
    files: list[tuple[str, str]] = []
    warnings: list[str] = []
    if body is not None and (obj.mesh is not None or obj.urdf is not None):
        files.extend(body.digests)  # of the bytes the body was parsed from, not of the files as they are now
        warnings.extend(getattr(body, "warnings", ()))

    _check_dim(obj.center_of_mass, d, path, "object.center_of_mass", problems)
    task = model.task or _default(TaskModel)
    _check_dim(task.gravity, d, path, "task.gravity", problems)
    _check_dim(task.wrench, p, path, "task.wrench", problems)

    defaults = model.defaults or _default(DefaultsModel)
    if model.hand is None:
        hand_grasp, hand_files = None, []
        handless_problems(model, path, problems)
    else:  # the hand file's models and chains are built only for a spec that names one
        from graspcli.spec.hand import hand_for_grasp

        hand_grasp, hand_files = hand_for_grasp(model, base, path, problems)
    hand_model = hand_grasp.hand if hand_grasp is not None else None
    contacts: list[Contact] | None = None
    jacobians: dict[int, np.ndarray] = {}
    torque_limits: dict[int, np.ndarray] = {}
    sources = [k for k in ("contacts", "sampling", "synthesis") if getattr(model, k) is not None]
    if len(sources) > 1:
        problems.append(Problem(path, sources[1], f"give one of explicit contacts, a sampling section or a synthesis section, not {' and '.join(sources)}"))
    elif not sources:
        problems.append(Problem(path, "contacts", "expected explicit contacts or a sampling section (or a synthesis section)"))
    elif model.contacts is not None:
        if not model.contacts:
            problems.append(Problem(path, "contacts", "expected at least one contact"))
        contacts = []
        for i, c in enumerate(model.contacts):
            fb = finger_fallbacks(hand_model, c.finger)  # contact > finger > defaults
            contact = contact_from_spec(c, defaults, planar, f"contacts[{i}]", path, problems, fallbacks=fb)
            if contact is not None:
                contacts.append(contact)
            _joint_limits(c, len(contacts) - 1 if contact is not None else None, d, p, f"contacts[{i}]", path,
                          problems, jacobians, torque_limits)

    analysis = model.analysis or _default(AnalysisModel)
    quality = tuple(analysis.quality) if analysis.quality is not None else DEFAULT_METRICS
    import difflib

    for i, q in enumerate(quality):
        if q not in METRICS:
            near = difflib.get_close_matches(q[:100], list(METRICS), n=1)
            plain = [m for m in METRICS if not m.startswith("robust_")]
            hint = f" (did you mean {near[0]!r}?)" if near else f"; known: {', '.join(plain)}, and robust_X for most X"
            problems.append(Problem(path, f"analysis.quality[{i}]", f"unknown metric {_fmt(q, 80)}{hint}"))
    if CONE_EDGES.too_low(analysis.cone_edges):
        problems.append(Problem(path, "analysis.cone_edges", f"expected at least {CONE_EDGES.low} edges, got {analysis.cone_edges}"))
    task_matrix, task_wrenches, robust = _analysis_extras(analysis, quality, p, path, problems)

    forces_m = model.forces or _default(ForcesModel)
    if canonical_objective(forces_m.objective) != forces_m.objective:  # min_sum → min_normal_sum
        forces_m = forces_m.model_copy(update={"objective": canonical_objective(forces_m.objective)})
    if forces_m.objective in CABLE_ONLY_OBJECTIVES:
        problems.append(Problem(path, "forces.objective", f"objective {forces_m.objective!r} is for cable robots (frictionless force sources)"))
    elif forces_m.objective not in OBJECTIVES:
        near = difflib.get_close_matches(forces_m.objective, list(OBJECTIVES), n=1)
        hint = f" (did you mean {near[0]!r}?)" if near else ""
        problems.append(Problem(path, "forces.objective", f"unknown objective {_fmt(forces_m.objective, 80)}; expected one of {', '.join(OBJECTIVES)}{hint}"))
    if forces_m.method is not None:
        solves = METHOD_OBJECTIVES.get(forces_m.method)
        if solves is None:
            problems.append(Problem(path, "forces.method", f"unknown method {_fmt(forces_m.method, 80)}; available: {', '.join(METHOD_OBJECTIVES)}"))
        elif forces_m.objective in OBJECTIVES and forces_m.objective not in solves:
            problems.append(Problem(path, "forces.method", f"method {forces_m.method!r} does not solve {forces_m.objective!r}; "
                                    f"methods that do: {', '.join(methods_for(forces_m.objective))}"))

    contact_defaults = ContactDefaults(
        defaults.model or "point",
        defaults.mu if defaults.mu is not None else 0.5,
        defaults.mu_torsion or 0.0,
    )
    if contacts is not None and any(c.model.is_surface for c in contacts):
        from graspcli.contact.patch import expand_patches

        for i, c in enumerate(model.contacts):
            for key in ("finger", "jacobian", "torque_limits"):
                if getattr(c, key) is not None:
                    problems.append(Problem(path, f"contacts[{i}].{key}", "joint limits and hand fingers are not "
                                                                          "supported in a spec with patch contacts"))
        solved = list(expand_patches(tuple(contacts))[0])  # the LMI weights' rows are the corners'
    else:
        solved = contacts
    if contacts is not None and not problems:
        _check_weights(forces_m, solved, torque_limits, path, problems)

    sampling = None
    if model.sampling is not None:
        s = model.sampling
        radius = s.finger_radius
        if hand_grasp is not None:  # a gripper: its fingertips and their contact model
            f = hand_grasp.hand.fingers[0]
            radius = f.radius
            contact_defaults, shadowed = ContactDefaults(f.model.value, f.mu, f.mu_torsion), contact_defaults
            differ = [k for k in ("model", "mu", "mu_torsion")
                      if getattr(defaults, k) is not None and getattr(shadowed, k) != getattr(contact_defaults, k)]
            if differ:
                warnings.append(f"defaults.{', defaults.'.join(differ)}: sampled contacts take the model of hand "
                                f"{hand_grasp.hand.name!r}'s fingertips ({f.model.value}, mu {f.mu:g}, mu_torsion {f.mu_torsion:g})")
        elif model.hand is None:
            for key in ("approaches", "approach_distance", "approach_steps"):
                if key in s.model_fields_set:
                    problems.append(Problem(path, f"sampling.{key}", "the approach check needs a two-finger hand (set 'hand:')"))
        sampling = SamplingSpec(s.method, s.fingers, s.candidates, s.keep, s.seed, radius,
                                smooth_normals=s.smooth_normals, max_draws=s.max_draws, approaches=s.approaches,
                                approach_distance=s.approach_distance, approach_steps=s.approach_steps)
    synthesis = None
    if model.synthesis is not None:
        y = model.synthesis
        synthesis = SynthesisSpec(tuple(tuple(v) for v in y.start), y.max_iterations, y.tolerance)
    if sampling is not None or synthesis is not None:
        _check_surface_contacts(model, contact_defaults, planar, path, problems)

    hand = None
    if model.hand is not None:
        hand = str(base / model.hand)
        if hand_grasp is not None:  # the hand file, its URDF and meshes: digests of the bytes the hand was built from
            files.extend(hand_files)

    com = torque_length = None
    if body is not None:
        com = np.array(obj.center_of_mass) if obj.center_of_mass is not None and len(obj.center_of_mass) == d else body.centroid
        torque_length = obj.torque_length if obj.torque_length is not None else body.max_distance(com)
        torque_length_problem(obj.torque_length, body, com, path, problems)
        if contacts:
            tol = (obj.surface_tolerance if obj.surface_tolerance is not None else SURFACE_RTOL * body.diagonal)
            dist = body.surface_distance(np.array([c.position for c in contacts]))
            for i, dd in enumerate(dist):
                if dd > tol:
                    problems.append(Problem(
                        path, f"contacts[{i}].position",
                        f"contact is {dd:.6g} m from the object's surface (tolerance {tol:.3g} m; set object.surface_tolerance to change it)",
                    ))
            if len(contacts) == len(model.contacts):  # normals point into the object (graspcli.spec.meshes)
                from graspcli.spec.meshes import contact_normal_problems

                on = [i for i, dd in enumerate(dist) if dd <= tol]
                problems.extend(contact_normal_problems(body, contacts, tol, obj.normal_tolerance, path, indices=on))
    _check_metric_needs(quality, contacts, obj.mass, task, p, path, problems)
    for i, q in enumerate(quality):
        if q.removeprefix("robust_") == "margin_load_scale" and forces_m.max_normal_force is None:
            problems.append(Problem(path, f"analysis.quality[{i}]", f"{q} scales the load up to the normal-force "
                                                                    "bound: give forces.max_normal_force [N]"))
    if model.name is None and (bad := stem_problem(path)) is not None:  # the stem names the output files
        problems.append(bad)
    if problems:
        raise SpecError(problems)

    name = model.name or Path(path).stem
    gravity = np.array(task.gravity) if task.gravity is not None else (np.array([0.0, -9.81]) if planar else np.array([0.0, 0.0, -9.81]))
    wrench = np.array(task.wrench) if task.wrench is not None else np.zeros(p)
    return GraspSpec(
        source=SpecSource(path=path, name=name, sha256=sha, files=tuple(files), raw=raw),
        planar=planar,
        body=body,
        mass=obj.mass,
        center_of_mass=frozen(com),
        torque_length=float(torque_length),
        torque_length_given=obj.torque_length is not None,
        contacts=tuple(contacts) if contacts is not None else None,
        gravity=frozen(gravity),
        task_wrench=frozen(wrench),
        quality=quality,
        cone_edges=analysis.cone_edges,
        task_matrix=task_matrix,
        task_wrenches=task_wrenches,
        robust=robust,
        forces=ForcesSpec(forces_m.objective, forces_m.method, forces_m.max_normal_force,
                          C=forces_m.C, Wp=forces_m.Wp, Wb=forces_m.Wb, torque_band=forces_m.torque_band,
                          friction_margin=forces_m.friction_margin),
        sampling=sampling,
        hand=hand,
        warnings=tuple(warnings),
        hand_grasp=hand_grasp,
        synthesis=synthesis,
        defaults=contact_defaults,
        jacobians={i: frozen(J) for i, J in jacobians.items()},
        torque_limits={i: frozen(L) for i, L in torque_limits.items()},
    )


def load_grasp(raw: dict[str, Any], path: str, sha: str) -> GraspSpec:
    """Validate a ``system: grasp`` mapping ``raw`` read from ``path`` (``sha``: sha256 of the file) into a :class:`GraspSpec`.

    Raises
    ------
    SpecError
        every problem found, each located at its field path in ``path``.
    """
    try:
        model = GraspModel.model_validate(raw)
    except ValidationError as exc:
        raise SpecError(problems_from(exc, GraspModel, path)) from None
    return build_grasp(model, path, raw, sha)
