"""What a quality metric may look at: the wrench system and the analysis options."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from graspcli.uncertainty import RobustSettings
from graspcli.typed import FloatArray
from graspcli.wrench.system import WrenchSystem


@dataclass(frozen=True)
class QualityContext:
    """What a metric may look at.

    Attributes
    ----------
    system : WrenchSystem
    cone_edges : int
        Edges E of the linearised cones (contract §4).
    force_closure : bool or None
        The exact-cone verdict, when already known.
    internal_force : (m,) float or None
        Its certificate (G x = 0, x strictly inside every cone), when known.
    task_matrix : (p, p) float or None
        A of the task ellipsoid FᵀAF ≤ 1 on λ-scaled wrenches (identity when None).
    task_wrenches : (q, p) float or None
        Task disturbance wrenches [N, N·m]; the task set is their hull.
    robust : RobustSettings
    body : object or None
        The body (for re-projecting perturbed contacts onto its surface): any
        object with ``closest_points(points) -> (points, outward normals)``.
    seed : int
        Seed for randomised steps (multi-start searches).
    friction_margin : float or None
        The force problem's friction safety factor s ∈ (0, 1] (None: 1).
    max_normal_force : float or None
        The force problem's bound on each normal force [N] (None: unbounded).
    cache : dict
        Per-context memo (closure verdicts, robust samples, evidence);
        not part of the record's identity.
    """

    system: WrenchSystem
    cone_edges: int = 8
    force_closure: bool | None = None
    internal_force: FloatArray | None = None
    task_matrix: FloatArray | None = None
    task_wrenches: FloatArray | None = None
    robust: RobustSettings = field(default_factory=RobustSettings)
    body: Any = None
    seed: int = 0
    friction_margin: float | None = None
    max_normal_force: float | None = None
    cache: dict = field(default_factory=dict, compare=False, hash=False, repr=False)

    def closure(self) -> tuple[bool, FloatArray | None]:
        """(force closure on the exact cones, internal force certificate), computed once."""
        if self.force_closure is not None and (self.internal_force is not None or not self.force_closure):
            return self.force_closure, self.internal_force
        if "closure" not in self.cache:
            from graspcli.closure import force_closure

            fc = force_closure(self.system)
            self.cache["closure"] = (fc.force_closure, fc.internal_force)
        return self.cache["closure"]

    def evidence(self) -> dict:
        """Metrics' supporting numbers (brackets, sample statistics), by metric name."""
        return self.cache.setdefault("evidence", {})

    def with_system(self, system: WrenchSystem) -> "QualityContext":
        """The same options on another wrench system (verdicts not carried over)."""
        return QualityContext(
            system=system,
            cone_edges=self.cone_edges,
            task_matrix=self.task_matrix,
            task_wrenches=self.task_wrenches,
            robust=self.robust,
            body=self.body,
            seed=self.seed,
            friction_margin=self.friction_margin,
            max_normal_force=self.max_normal_force,
        )
