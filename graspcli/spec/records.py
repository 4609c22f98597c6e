"""Validated spec records: frozen, typed, free of YAML and pydantic.

The systems layer works on these; the spec layer is the only one that makes
them. Arrays are read-only.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from graspcli.contact.models import Contact
from graspcli.geometry.body import Body
from graspcli.typed import FloatArray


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


@dataclass(frozen=True)
class ForcesSpec:
    """The ``forces:`` section."""

    objective: str = "min_normal_sum"
    method: str | None = None
    max_normal_force: float | None = None
    options: dict[str, Any] = field(default_factory=dict, compare=False, hash=False)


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
    hand : str or None
        Path of the target hand file.
    warnings : tuple of str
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
    task_matrix: FloatArray | None = None
    task_wrenches: FloatArray | None = None
    robust: Any = None  # graspcli.quality.RobustSettings

    @property
    def name(self) -> str:
        return self.source.name
