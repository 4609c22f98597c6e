"""Solve one force program by method name.

``solve(program, method)`` looks the method up in
:data:`graspcli.forces.methods.METHODS` (the default per objective when none
is named, :func:`graspcli.forces.methods.default_method`): a one-program method solves it directly, a stacked method solves
it as a stack of one through :func:`graspcli.forces.stacked.solve_batch`.
"""
from __future__ import annotations

from graspcli.forces.methods import default_method, lookup
from graspcli.forces.program import ForceProgram
from graspcli.forces.solution import ForceSolution
from graspcli.forces.stacked import solve_batch


def solve(program: ForceProgram, method: str | None = None) -> ForceSolution:
    """Solve ``program`` with ``method`` (default per objective); a failed solve is a status, not an exception.

    Raises
    ------
    SolverError
        Unknown method, or an objective the method does not solve.
    """
    entry = lookup(method or default_method(program), program.objective)
    if entry.stacked:
        return solve_batch([program], entry.name)[0]
    return entry.solve(program)
