"""Contact-force distribution: build a force program, solve it by name.

``build_force_program(system, objective, ...)`` turns a wrench system into a
solver-agnostic :class:`ForceProgram`; ``solve(program, method)`` hands it to
one backend of :data:`graspcli.forces.solvers.SOLVERS` and returns a checked
:class:`ForceSolution` (status, value, x, residual, certificate).
"""
from graspcli.forces.program import OBJECTIVES, ForceProgram, build_force_program
from graspcli.forces.solution import ForceSolution, forces_block
from graspcli.forces.solvers import SOLVERS, solve

__all__ = [
    "OBJECTIVES",
    "ForceProgram",
    "build_force_program",
    "ForceSolution",
    "forces_block",
    "SOLVERS",
    "solve",
]
