"""Validated spec records: frozen, typed, free of YAML and pydantic.

The systems layer works on these; the spec layer is the only one that makes
them. Arrays are read-only.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from graspcli.contact.models import Contact
from graspcli.geometry.body import Body
from graspcli.tol import PSI_TOL
from graspcli.typed import FloatArray
from graspcli.uncertainty import RobustSettings  # the core's record, named by the grasp records


@dataclass(frozen=True)
class SpecSource:
    """Where a spec came from and what it depends on (for reports and resume)."""

    path: str  # as given on the command line
    name: str
    sha256: str  # of the spec file's bytes
    files: tuple[tuple[str, str], ...] = ()  # (path, sha256) of files it names
    raw: dict[str, Any] = field(default_factory=dict, compare=False, hash=False)


@dataclass(frozen=True)
class SamplingSpec:
    """The ``sampling:`` section (contact sampling on the object's surface)."""

    method: str
    fingers: int
    candidates: int
    keep: int
    seed: int
    finger_radius: float
    options: dict[str, Any] = field(default_factory=dict, compare=False, hash=False)
    smooth_normals: bool = False  # mesh contacts take interpolated vertex normals
    max_draws: int | None = None  # antipodal: first contacts drawn at most (default 20·candidates)
    approaches: int = 8  # with a two-finger hand: approach angles tried about the contact line
    approach_distance: float = 0.05  # with a hand: how far the open gripper is backed off [m]
    approach_steps: int = 5  # with a hand: backed-off poses checked up to approach_distance


@dataclass(frozen=True)
class SynthesisSpec:
    """The ``synthesis:`` section (MLS §5.5 grasp synthesis by minimising ψ).

    ``start`` holds one entry per finger: surface coordinates (u, v) of the
    object's chart, or a point (x, y, z) [m] taken to the nearest surface point.
    """

    start: tuple[tuple[float, ...], ...]
    max_iterations: int = 200
    tolerance: float = PSI_TOL


@dataclass(frozen=True)
class ContactDefaults:
    """The ``defaults:`` section, resolved: the model of contacts the spec does not list."""

    model: str = "point"
    mu: float = 0.5
    mu_torsion: float = 0.0


@dataclass(frozen=True)
class ForcesSpec:
    """The ``forces:`` section."""

    objective: str = "min_normal_sum"
    method: str | None = None
    max_normal_force: float | None = None
    options: dict[str, Any] = field(default_factory=dict, compare=False, hash=False)
    #: LMI weights (analytic_center: C; barrier: Wp, Wb): None, a scalar, a diagonal or a matrix over P's rows
    C: Any = None
    Wp: Any = None
    Wb: Any = None
    #: activation band of the joint-torque rows, as a fraction of each joint's range (None: always active)
    torque_band: float | None = None
    #: friction safety factor s in (0, 1]: forces solved with s·mu, friction use reported against mu (None: 1)
    friction_margin: float | None = None


@dataclass(frozen=True)
class HandGraspSpec:
    """The target hand of a grasp spec (``hand:``, ``object_pose:``, contacts' ``finger:``/``joints:``).

    Attributes
    ----------
    path : str
        The hand file.
    hand : graspcli.hands.model.Hand
    object_pose : (4, 4) float
        g_po, the object frame in the palm frame [m].
    fingers : tuple of str
        The finger making each contact, in contact order.
    joints : tuple of ((n_i,) float or None)
        Each finger's joint values [rad or m]; None asks for inverse kinematics.
    """

    path: str
    hand: Any
    object_pose: FloatArray
    fingers: tuple[str, ...]
    joints: tuple[FloatArray | None, ...]


@dataclass(frozen=True)
class GraspSpec:
    """A validated ``system: grasp`` spec.

    Attributes
    ----------
    source : SpecSource
    planar : bool
    body : Body
    mass : float or None
        [kg]
    center_of_mass : (d,) float
        Torque reference point [m], body frame.
    torque_length : float
        λ [m]; ``torque_length_given`` says whether the spec set it.
    contacts : tuple of Contact or None
        Explicit contacts (None when sampled).
    gravity : (d,) float
        [m/s²]
    task_wrench : (p,) float
        [N, N·m]
    quality : tuple of str
    cone_edges : int
    forces : ForcesSpec
    task_matrix : (p, p) float or None
        ``analysis.task_matrix``: A of the task ellipsoid FᵀAF ≤ 1 (λ-scaled wrenches).
    task_wrenches : (q, p) float or None
        ``analysis.task_wrenches``: task disturbances [N, N·m].
    robust : RobustSettings or None
        ``analysis.robust``: the uncertainty model of the robust metrics.
    sampling : SamplingSpec or None
    synthesis : SynthesisSpec or None
    defaults : ContactDefaults
        Model, mu, mu_torsion of sampled or synthesised contacts.
    hand : str or None
        Path of the target hand file.
    warnings : tuple of str
    hand_grasp : HandGraspSpec or None
        The validated hand, object pose and finger assignment when ``hand`` is set.
    """

    source: SpecSource
    planar: bool
    body: Body
    mass: float | None
    center_of_mass: FloatArray
    torque_length: float
    torque_length_given: bool
    contacts: tuple[Contact, ...] | None
    gravity: FloatArray
    task_wrench: FloatArray
    quality: tuple[str, ...]
    cone_edges: int
    forces: ForcesSpec
    sampling: SamplingSpec | None = None
    hand: str | None = None
    warnings: tuple[str, ...] = ()
    system: str = "grasp"
    hand_grasp: HandGraspSpec | None = None
    synthesis: SynthesisSpec | None = None
    defaults: ContactDefaults = field(default_factory=ContactDefaults)
    #: {contact index: (d or p, n) Jacobian} and {contact index: (n, 2) [lo, hi] torque limits}
    jacobians: dict[int, FloatArray] = field(default_factory=dict, compare=False, hash=False)
    torque_limits: dict[int, FloatArray] = field(default_factory=dict, compare=False, hash=False)
    task_matrix: FloatArray | None = None
    task_wrenches: FloatArray | None = None
    robust: RobustSettings | None = None

    @property
    def name(self) -> str:
        """The report name: the spec's ``name:``, else its file's stem."""
        return self.source.name
