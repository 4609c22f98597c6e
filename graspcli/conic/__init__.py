"""Solver-agnostic conic programs (``min ½zᵀPz + qᵀz, s = b − Az ∈ K``) and their backends."""
from graspcli.conic.program import ConicBuilder, ConicProgram, ConicSolution

__all__ = ["ConicBuilder", "ConicProgram", "ConicSolution", "solve_conic"]


def solve_conic(program: ConicProgram, **settings: float) -> ConicSolution:
    """Solve with the default backend (clarabel), imported on first use."""
    from graspcli.conic.clarabel_ import solve

    return solve(program, **settings)
