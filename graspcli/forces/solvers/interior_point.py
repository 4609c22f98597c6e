"""``interior_point``: HTL00's interior-point method (MLS §5.6, Algorithm 3).

Han, Trinkle & Li (2000) pose the problem as a max-det problem in the reduced
coordinates y (x = G⁺F + V y, GV = 0) and solve it with the interior-point
method of Vandenberghe, Boyd & Wu (1998). With no constraint beyond P̃(y) ≻ 0
(their F(y) = 1) that method is Newton's method on the barrier-augmented
objective with an exact (plane) line search along each Newton direction,
which is what this kernel does (:func:`graspcli.forces.lmi.newton.newton`
with ``exact=1``). Its initial point is HTL00's Problem 5, the phase I of
:func:`graspcli.forces.lmi.reduction.phase_one`, shared by every LMI method.
"""
from __future__ import annotations

from graspcli.forces.solvers import newton

METHOD = "interior_point"


def run(R, Y, todo, status, iters, info) -> None:
    """Solve every problem of R with todo[b] from Y[b] (in place)."""
    newton.run(R, Y, todo, status, iters, info, exact=1)

