"""The stacked driver: many force programs of one or more shapes solved by one compiled kernel per shape.

``solve_batch(programs, method)`` groups the programs by shape (contact
models, limit rows, objective; :func:`graspcli.forces.lmi.reduction.shape_key`),
stacks and reduces each group (:mod:`graspcli.forces.lmi.reduction`), finds
each problem's start point, runs the method's compiled kernel over the group,
and returns one checked :class:`ForceSolution` per program, in input order.
A single program of a stacked method is a stack of one
(:func:`graspcli.forces.dispatch.solve`). Infeasible programs get a Farkas
certificate (:func:`graspcli.forces.certificates.infeasible_solution`); a
``batched`` problem its kernel does not finish or certify is handed to the
exact-cone formulation, and says so.
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from graspcli.forces.certificates import certified, certify_socp, infeasible_solution, kernel_dual_gaps
from graspcli.forces.lmi.model import build_lmi_model
from graspcli.forces.lmi.reduction import Reduced, phase_one, reduce_batch, shape_key, start_points
from graspcli.forces.methods import DEFAULT_STACKED, METHODS, lookup
from graspcli.forces.program import LMI_OBJECTIVES, ForceProgram
from graspcli.forces.solution import ForceSolution, zero_solution
from graspcli.forces.solvers import exact_cone


def _failed(program: ForceProgram, method: str, message: str, iterations: int = 0) -> ForceSolution:
    return ForceSolution(program.objective, method, "failed", iterations=iterations, message=message)


_WHY = {2: "reached the iteration limit", 3: "stalled (no further decrease possible in floating point)"}


def solution_from(R: Reduced, b: int, method: str, y: np.ndarray, status: int, iterations: int, info: np.ndarray,
                  phase_iterations: int) -> ForceSolution:
    """The checked ForceSolution of problem b of a solved group."""
    program = R.programs[b]
    x = R.x0[b] + R.V[b] @ y
    model = build_lmi_model(program)
    lam = model.min_eigenvalue(x)
    extra = {"initial_point_iterations": int(phase_iterations), "min_eigenvalue": float(lam)}
    if program.objective in LMI_OBJECTIVES:
        extra["newton_decrement"] = float(np.sqrt(max(info[1], 0.0))) if np.isfinite(info[1]) else None
    else:
        extra["duality_gap"] = float(info[1])
        extra["dual_residual"] = float(info[2])
    z, s = model.blocks(x)
    band_rows = [j for j in range(len(s)) if model.limit_row[j] and np.isfinite(model.band[j])]
    if band_rows:
        extra["active_limits"] = [model.labels[j] for j in band_rows if s[j] < model.band[j]]
    if status != 0:
        return _failed(program, method, f"{method} {_WHY.get(status, 'failed')} after {iterations} iterations", iterations)
    # LMI objectives are finite only strictly inside; SOCP optima lie on the boundary, up to rounding
    floor = 0.0 if program.objective in LMI_OBJECTIVES else -program.feasibility_tolerance(x)
    if not lam > floor:
        return _failed(program, method, f"{method} left the cones (λmin(P) = {lam:.3g})", iterations)
    value = program.value(x)
    return ForceSolution(program.objective, method, "optimal", value=value, x=x, residual=program.system.residual(x),
                         iterations=int(iterations), extra=extra)


def _clarabel_fallback(program: ForceProgram, status: int, iterations: int, why: str = "") -> ForceSolution | None:
    """clarabel's solution of a program the batched kernel did not finish or certify (None if clarabel cannot take it)."""
    if program.objective not in exact_cone.OBJECTIVES:
        return None
    sol = exact_cone.solve(program)
    if sol.status not in ("optimal", "infeasible"):
        return None
    extra = dict(sol.extra, fallback=why or f"clarabel (the batched kernel {_WHY.get(status, 'failed')} after {iterations} iterations)")
    # an infeasible problem the infeasible-start kernel cannot recognise gets clarabel's Farkas certificate
    return ForceSolution(sol.objective, "batched", sol.status, value=sol.value, x=sol.x, residual=sol.residual,
                         certificate=sol.certificate, certificate_margin=sol.certificate_margin,
                         iterations=sol.iterations, message=sol.message, extra=extra)


def solve_reduced(R: Reduced, method: str) -> list[ForceSolution]:
    """Start points, then the method's kernel, over one reduced group."""
    Y, status, phase_its = start_points(R, method)
    ok = status == 0
    kernel = METHODS[method].load_kernel()
    st = np.full(R.size, -1, dtype=np.int64)
    its = np.zeros(R.size, dtype=np.int64)
    info = np.zeros((R.size, 3))
    socp = method == "batched" and R.programs[0].objective not in LMI_OBJECTIVES
    duals = np.zeros((R.size, kernel.dual_size(R))) if socp else None
    if np.any(ok):
        if socp:
            kernel.run(R, Y, ok, st, its, info, duals)
        else:
            kernel.run(R, Y, ok, st, its, info)
        if method == "batched" and R.programs[0].objective in LMI_OBJECTIVES:
            # a squeeze start can sit where Newton crawls; those problems restart from HTL00's point
            again = ok & (st != 0)
            if np.any(again):
                Y2, status2, its2 = phase_one(R, todo=again)
                again &= status2 == 0
                phase_its[again] += its2[again]
                Y[again] = Y2[again]
                kernel.run(R, Y, again, st, its, info)
    out = []
    if socp:
        with np.errstate(over="ignore", invalid="ignore"):  # unfinished lanes may hold huge values
            gaps, fs = kernel_dual_gaps(R, Y, duals)
    for b in range(R.size):
        if socp and ok[b] and st[b] == 0:
            # accept only a certified optimum: f(y) − f* ≤ GFO_CERT_RTOL·|f| by weak duality
            gap, f = gaps[b], fs[b]
            if not certified(gap, f):
                gap, f = certify_socp(R, b, Y[b], duals[b])
            if not certified(gap, f):
                why = (f"batched kernel stalled (dual residual {info[b, 2]:.2g}, certified gap "
                       f"{gap / max(abs(f), 1e-300):.2g} of |f|); solved by clarabel")
                sol = _clarabel_fallback(R.programs[b], int(st[b]), int(its[b]), why)
                if sol is not None:
                    out.append(sol)
                    continue
                out.append(_failed(R.programs[b], method, why.replace("; solved by clarabel", "") +
                                   "; clarabel could not solve it either", int(its[b])))
                continue
        if ok[b] and st[b] != 0 and method == "batched":
            # a batched problem its kernel could not finish is handed to clarabel, and says so
            sol = _clarabel_fallback(R.programs[b], int(st[b]), int(its[b]))
            if sol is not None:
                out.append(sol)
                continue
        if not ok[b]:
            why = "" if R.consistent[b] else "G x = −w_ext has no solution (the load is outside the range of the grasp map)"
            out.append(infeasible_solution(R.programs[b], method, int(phase_its[b]), why))
        else:
            out.append(solution_from(R, b, method, Y[b], int(st[b]), int(its[b]), info[b], int(phase_its[b])))
    return out


def solve_batch(programs: Sequence[ForceProgram], method: str | None = None) -> list[ForceSolution]:
    """Solve many force programs; one ForceSolution per program, in input order.

    Programs may differ in shape (they are grouped); each group is solved by
    one call of the method's compiled kernel. ``method`` defaults to
    ``batched`` (min_normal_sum, min_norm, analytic_center, barrier).

    Raises
    ------
    SolverError
        Unknown method, or an objective the method does not solve.
    """
    method = method or DEFAULT_STACKED
    programs = list(programs)
    groups: dict[tuple, list[int]] = {}
    results: list[ForceSolution | None] = [None] * len(programs)
    for i, p in enumerate(programs):
        lookup(method, p.objective, stacked=True)
        if p.zero_is_optimal():  # no load: x = 0 exactly (an interior-point method only approaches it)
            results[i] = zero_solution(p, method)
            continue
        groups.setdefault(shape_key(p), []).append(i)
    for idx in groups.values():
        group = [programs[i] for i in idx]
        try:
            reduced = reduce_batch(group)
        except ValueError as exc:  # e.g. a soft-linear contact in an LMI objective
            for i in idx:
                results[i] = _failed(programs[i], method, str(exc))
            continue
        for R in reduced:
            for j, sol in zip(R.index, solve_reduced(R, method)):
                results[idx[j]] = sol
    return results  # type: ignore[return-value]

