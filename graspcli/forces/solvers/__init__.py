"""Force-program backends, one module each, behind one signature.

``SOLVERS[name](program) -> ForceSolution``. Backends are imported on first
use, so a registry lookup costs nothing.
"""
from __future__ import annotations

from collections.abc import Callable
from importlib import import_module

from graspcli.errors import SolverError
from graspcli.forces.program import ForceProgram
from graspcli.forces.solution import ForceSolution

#: name → (module, function, objectives it supports)
SOLVERS: dict[str, tuple[str, str, tuple[str, ...]]] = {
    "clarabel": ("graspcli.forces.solvers.clarabel_", "solve", ("min_normal_sum", "min_max_normal", "min_norm", "analytic_center")),
    "newton": ("graspcli.forces.solvers.newton_", "solve", ("analytic_center", "barrier")),
    "interior_point": ("graspcli.forces.solvers.interior_point_", "solve", ("analytic_center", "barrier")),
    "dikin": ("graspcli.forces.solvers.dikin_", "solve", ("analytic_center", "barrier")),
    "gradient_flow": ("graspcli.forces.solvers.gradient_flow_", "solve", ("analytic_center", "barrier")),
    "batched": ("graspcli.forces.solvers.batched_", "solve", ("min_normal_sum", "min_norm", "analytic_center", "barrier")),
    "generalized_inverse": ("graspcli.forces.solvers.generalized_inverse_", "solve", ("internal_scaling",)),
    "closed_form": ("graspcli.forces.solvers.closed_form_", "solve", ("closed_form",)),
}

#: The method used when a spec names none, per objective.
DEFAULT_METHOD: dict[str, str] = {
    "min_normal_sum": "clarabel",
    "min_max_normal": "clarabel",
    "min_norm": "clarabel",
    "closed_form": "closed_form",
    "analytic_center": "newton",
    "barrier": "newton",
    "internal_scaling": "generalized_inverse",
}


def backend(method: str, objective: str) -> Callable[[ForceProgram], ForceSolution]:
    """The solve function of ``method``; SolverError names what is available."""
    try:
        mod, fn, objectives = SOLVERS[method]
    except KeyError:
        raise SolverError(f"unknown force method {method!r}; available: {', '.join(sorted(SOLVERS))}") from None
    if objective not in objectives:
        raise SolverError(f"method {method!r} does not solve objective {objective!r} (it solves {', '.join(objectives)})")
    return getattr(import_module(mod), fn)


def solve(program: ForceProgram, method: str | None = None) -> ForceSolution:
    """Solve ``program`` with ``method`` (default per objective)."""
    method = method or DEFAULT_METHOD.get(program.objective, "clarabel")
    return backend(method, program.objective)(program)
