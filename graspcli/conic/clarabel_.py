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
    import scipy.sparse as sp

    try:
        P = sp.triu(sp.csc_matrix(program.P), format="csc")
        A = sp.csc_matrix(program.A)
    except BaseException as exc:  # noqa: BLE001 - as clarabel's own failures below
        if isinstance(exc, (KeyboardInterrupt, SystemExit)):
            raise
        return ConicSolution("failed", None, None, None, 0, "exception", f"clarabel: {exc}")
    return solve_sparse(P, program.q, A, program.b, program.cones, tol=tol, max_iter=max_iter)


def solve_sparse(P, q: np.ndarray, A, b: np.ndarray, cones: tuple[tuple[str, int], ...], *,
                 tol: float = SOLVER_TOL, max_iter: int = 200) -> ConicSolution:
    """:func:`solve` of a program given as scipy CSC matrices (P upper triangular): callers that
    build many programs' matrices at once skip the dense-to-sparse conversion, with the same result."""
    import clarabel

    kinds = []
    for kind, d in cones:
        if kind == "zero":
            kinds.append(clarabel.ZeroConeT(d))
        elif kind == "nonneg":
            kinds.append(clarabel.NonnegativeConeT(d))
        elif kind == "exp":
            kinds.append(clarabel.ExponentialConeT())
        else:
            kinds.append(clarabel.SecondOrderConeT(d))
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
        solver = clarabel.DefaultSolver(P, q, A, b, kinds, settings)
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
