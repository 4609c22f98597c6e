"""clarabel backend for :class:`~graspcli.conic.program.ConicProgram`.

Every clarabel failure, including a panic surfacing as a Python exception,
comes back as a ``failed`` :class:`ConicSolution`, never as an exception.
"""
from __future__ import annotations

import numpy as np

from graspcli.conic.program import ConicProgram, ConicSolution
from graspcli.tol import CLARABEL_KTRATIO_TOL, SOLVER_TOL

_STATUS = {
    "Solved": "solved",
    "AlmostSolved": "solved",
    "PrimalInfeasible": "infeasible",
    "AlmostPrimalInfeasible": "infeasible",
    "DualInfeasible": "unbounded",
    "AlmostDualInfeasible": "unbounded",
}


def solve(program: ConicProgram, *, tol: float = SOLVER_TOL, max_iter: int = 200) -> ConicSolution:
    """Solve ``program`` with clarabel's interior-point method."""
    import clarabel
    import scipy.sparse as sp

    cones = []
    for kind, d in program.cones:
        if kind == "zero":
            cones.append(clarabel.ZeroConeT(d))
        elif kind == "nonneg":
            cones.append(clarabel.NonnegativeConeT(d))
        elif kind == "exp":
            cones.append(clarabel.ExponentialConeT())
        else:
            cones.append(clarabel.SecondOrderConeT(d))
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.max_iter = max_iter
    settings.tol_feas = tol
    settings.tol_gap_abs = tol
    settings.tol_gap_rel = tol
    settings.tol_infeas_abs = tol
    settings.tol_infeas_rel = tol
    settings.tol_ktratio = CLARABEL_KTRATIO_TOL
    settings.max_threads = 1  # deterministic, and the problems are tiny
    try:
        P = sp.triu(sp.csc_matrix(program.P), format="csc")
        A = sp.csc_matrix(program.A)
        solver = clarabel.DefaultSolver(P, program.q, A, program.b, cones, settings)
        sol = solver.solve()
    except BaseException as exc:  # clarabel panics surface as pyo3 PanicException
        if isinstance(exc, (KeyboardInterrupt, SystemExit)):
            raise
        return ConicSolution("failed", None, None, None, 0, "exception", f"clarabel: {exc}")
    raw = str(sol.status)
    status = _STATUS.get(raw, "failed")
    x = np.asarray(sol.x, dtype=float)
    y = np.asarray(sol.z, dtype=float)
    obj = float(sol.obj_val) if status == "solved" else None
    msg = "" if status != "failed" else f"clarabel stopped with status {raw}"
    return ConicSolution(status, x, y, obj, int(sol.iterations), raw, msg)
