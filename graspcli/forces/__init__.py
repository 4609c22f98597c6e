"""Contact-force distribution: build a force program, solve it by name.

``build_force_program(system, objective, ...)`` turns a wrench system into a
solver-agnostic :class:`ForceProgram`; ``solve(program, method)`` hands it to
one backend of :data:`graspcli.forces.solvers.SOLVERS` and returns a checked
:class:`ForceSolution` (status, value, x, residual, certificate);
``solve_batch(programs, method)`` solves many programs with one compiled
kernel per shape (min_normal_sum, min_norm, analytic_center, barrier).
"""
from graspcli.forces.program import OBJECTIVES, ForceProgram, build_force_program
from graspcli.forces.solution import ForceSolution, forces_block
from graspcli.forces.solvers import SOLVERS, solve


def solve_batch(programs, method=None):
    """Many force programs of one or more shapes solved together; see :mod:`graspcli.forces.batch`."""
    from graspcli.forces.batch import solve_batch as _solve_batch

    return _solve_batch(programs, method)

__all__ = [
    "OBJECTIVES",
    "ForceProgram",
    "build_force_program",
    "ForceSolution",
    "forces_block",
    "SOLVERS",
    "solve",
    "solve_batch",
]
