"""``batched``: many force programs of one shape solved by one compiled kernel.

``min_normal_sum`` and ``min_norm`` are second-order-cone programs on the LMI
blocks; they are solved by barrier path following in the reduced coordinates
(:func:`graspcli.forces.lmi_kernels.path_following`: Newton centring with the
HHM02 step, a tangent predictor, t × 20 per stage), stopped with a certified
duality gap ν/t ≤ GFO_GAP_RTOL·f. ``analytic_center`` and ``barrier`` are
solved by Newton's method with an exact line search. The start is the
closed-form :func:`graspcli.forces.batch.squeeze_start` where it applies
(HTL00's phase I otherwise). Use :func:`graspcli.forces.batch.solve_batch` for
many programs at once; ``solve`` here is a batch of one.
"""
from __future__ import annotations

from graspcli.forces.batch import solve_one
from graspcli.forces.program import LMI_OBJECTIVES, ForceProgram
from graspcli.forces.solution import ForceSolution
from graspcli.forces.solvers import newton_
from graspcli.tol import GFO_GAP_RTOL, GFO_MAXIT

METHOD = "batched"


def run(R, Y, todo, status, iters, info) -> None:
    """Solve every problem of R with todo[b] from Y[b] (in place)."""
    if R.programs[0].objective in LMI_OBJECTIVES:
        newton_.run(R, Y, todo, status, iters, info, exact=1)
        return
    from graspcli.forces.lmi_kernels import path_following_all

    path_following_all(Y, R.D, R.c, R.kappa, R.const, R.nu, GFO_GAP_RTOL, GFO_MAXIT, todo, status, iters, info)


def solve(program: ForceProgram) -> ForceSolution:
    """Solve one program (min_normal_sum, min_norm, analytic_center or barrier)."""
    return solve_one(program, METHOD)
