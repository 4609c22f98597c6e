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


class CSC:
    """A dense matrix in compressed sparse columns, as clarabel reads one (``data``, ``indices``, ``indptr``, ``shape``).

    The layout of ``scipy.sparse.csc_matrix(M)`` (nonzeros column by column,
    rows ascending, no explicit zeros), built with numpy alone: importing
    scipy.sparse costs a third of a second at start-up and converting through
    it more than the small solves themselves.
    """

    __slots__ = ("data", "indices", "indptr", "shape")
    has_canonical_format = True  # no duplicates, rows sorted within each column
    has_sorted_indices = True
    format = "csc"

    def __init__(self, M: np.ndarray) -> None:
        Mt = np.asarray(M, dtype=float).T  # rows of Mt are the columns of M
        if not Mt.any():  # a linear objective's P: no nonzeros to find
            self.shape = (Mt.shape[1], Mt.shape[0])
            self.data = np.zeros(0)
            self.indices = np.zeros(0, dtype=np.int32)
            self.indptr = np.zeros(Mt.shape[0] + 1, dtype=np.int32)
            return
        nonzero = Mt != 0
        self.shape = (Mt.shape[1], Mt.shape[0])
        self.data = Mt[nonzero]
        self.indices = np.nonzero(nonzero)[1].astype(np.int32)
        self.indptr = np.zeros(Mt.shape[0] + 1, dtype=np.int32)
        np.cumsum(nonzero.sum(axis=1), out=self.indptr[1:])


def solve(program: ConicProgram, *, tol: float = SOLVER_TOL, max_iter: int = 200) -> ConicSolution:
    """Solve ``program`` with clarabel's interior-point method."""
    try:
        P = CSC(np.triu(program.P))  # clarabel reads the upper triangle
        A = CSC(program.A)
    except BaseException as exc:  # noqa: BLE001 - as clarabel's own failures below
        if isinstance(exc, (KeyboardInterrupt, SystemExit)):
            raise
        return ConicSolution("failed", None, None, None, 0, "exception", f"clarabel: {exc}")
    return solve_sparse(P, program.q, A, program.b, program.cones, tol=tol, max_iter=max_iter)


def solve_sparse(P, q: np.ndarray, A, b: np.ndarray, cones: tuple[tuple[str, int], ...], *,
                 tol: float = SOLVER_TOL, max_iter: int = 200) -> ConicSolution:
    """:func:`solve` of a program given as CSC matrices (scipy's or :class:`CSC`; P upper triangular): callers that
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
