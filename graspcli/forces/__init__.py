"""Contact-force distribution: build a force program, solve it by name.

``build_force_program(system, objective, ...)`` turns a wrench system into a
solver-agnostic :class:`ForceProgram`; ``solve(program, method)`` hands it to
one method of :data:`graspcli.forces.methods.METHODS` and returns a checked
:class:`ForceSolution` (status, value, x, residual, certificate);
``solve_batch(programs, method)`` solves many programs with one compiled
kernel per shape (min_normal_sum, min_norm, analytic_center, barrier).
"""
from graspcli.forces.dispatch import solve
from graspcli.forces.methods import DEFAULT_METHOD, METHODS
from graspcli.forces.program import OBJECTIVES, ForceProgram, build_force_program
from graspcli.forces.solution import ForceSolution, forces_block
from graspcli.forces.stacked import solve_batch

__all__ = [
    "OBJECTIVES",
    "ForceProgram",
    "build_force_program",
    "ForceSolution",
    "forces_block",
    "METHODS",
    "DEFAULT_METHOD",
    "solve",
    "solve_batch",
]
