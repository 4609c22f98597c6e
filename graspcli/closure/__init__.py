"""Force closure and force feasibility on the exact cones, with certificates."""
from graspcli.closure.certificates import (
    verify_farkas_wrench,
    verify_internal_force,
    verify_separating_wrench,
)
from graspcli.closure.force_closure import ClosureResult, best_internal_force, force_closure

__all__ = [
    "ClosureResult",
    "force_closure",
    "best_internal_force",
    "verify_internal_force",
    "verify_separating_wrench",
    "verify_farkas_wrench",
]
