"""The stacked driver: many force programs of one or more shapes solved by one compiled kernel per shape.

``solve_batch(programs, method)`` groups the programs by shape (contact
models, limit rows, objective; :func:`graspcli.forces.lmi.reduction.shape_groups`),
stacks and reduces each group (:mod:`graspcli.forces.lmi.reduction`), finds
each problem's start point, runs the method's compiled kernel over the group,
and returns one checked :class:`ForceSolution` per program, in input order.
A single program of a stacked method is a stack of one
(:func:`graspcli.forces.dispatch.solve`). Infeasible programs get a Farkas
certificate (:func:`graspcli.forces.certificates.infeasible_solution`); a
``batched`` problem its kernel does not finish or certify is handed to the
exact-cone formulation, and says so; one whose kernel stops on a dual ray is
infeasible with the exact Farkas certificate (clarabel solves it when there
is none).
"""
from __future__ import annotations

from collections.abc import Sequence
from functools import cache
from operator import attrgetter

import numpy as np

from graspcli.forces.certificates import certified, certified_all, certify_socp, infeasible_solution, kernel_dual_gaps
from graspcli.forces.lmi.model import lmi_objectives
from graspcli.forces.lmi.status import INFEASIBLE
from graspcli.forces.lmi.reduction import Reduced, norms, phase_one, reduce_stacked, shape_groups, stack_models, start_points, take
from graspcli.forces.methods import DEFAULT_STACKED, METHODS, default_method, lookup
from graspcli.forces.program import LMI_OBJECTIVES, ForceProgram
from graspcli.forces.solution import ForceSolution, optimal_solutions, zero_solution
from graspcli.forces.solvers import exact_cone
from graspcli.tol import CONE_FEAS_TOL, FORCE_ABS_FLOOR


_OBJECTIVE = attrgetter("objective")


@cache
def _kernel(method: str):
    """The method's kernel module, loaded on first use and kept (one module lookup, not one a stack)."""
    return METHODS[method].load_kernel()


def _failed(program: ForceProgram, method: str, message: str, iterations: int = 0) -> ForceSolution:
    return ForceSolution(program.objective, method, "failed", iterations=iterations, message=message)


_WHY = {2: "reached the iteration limit", 3: "stalled (no further decrease possible in floating point)"}

#: Bytes the dense arrays of one stacked reduction and kernel call may take (:func:`dense_bytes`, summed over the
#: stack). Their largest, the reduced LMI blocks (B, nl, n, n), is cubic in the contact count: a grasp of 512 point
#: contacts alone needed 9.7 GB, and one of 1024 (the spec limit, tol.MAX_CONTACTS) failed with a MemoryError for 72
#: GiB, while clarabel's sparse program of it is solved in under a second. A stack is cut into sub-stacks under the
#: budget, which changes no number (each program's reduction and kernel lane are its own); a program over it on its own
#: goes to clarabel and says so. The same bound as the closure kernel's (graspcli.closure.margin_kernel.DENSE_BUDGET);
#: kept here, not in graspcli.tol, which is a kernel source (editing it recompiles every kernel).
DENSE_BUDGET = 256 * 2**20


def dense_bytes(program: ForceProgram) -> int:
    """An upper bound on the bytes one program of ``program``'s shape takes in a stacked reduction and kernel call.

    With m the force coordinates (the reduced dimension n is at most m) and k the contacts (LMI or cone
    blocks): the (n, n) block of every contact and its bordered copy, their (4, n) rows, and the (n, n)
    KKT matrix and factor of the kernel's lane.
    """
    m, k = program.system.m, program.system.k
    return 8 * (2 * k * (m + 1) ** 2 + 10 * k * (m + 1) + 4 * (m + 1) ** 2)


def _over_budget(program: ForceProgram, method: str) -> ForceSolution:
    why = f"{program.system.k} contacts exceed the batched kernel's memory budget; solved by clarabel"
    return _clarabel_fallback(program, 0, 0, why) or _failed(
        program, method, why.replace("; solved by clarabel", "; clarabel could not solve it either"))


def _force_scale(arrays: dict, X: np.ndarray, bounded: bool = True) -> np.ndarray:
    """(B,) :meth:`ForceProgram.force_scale` of every program of a stack at its x (no force-norm bounds in a stack).

    ``bounded`` false: the shape has no bound or limit rows, so every fn_max is infinite and no
    fn_min is positive: they cannot raise the maximum, which starts at 0.
    """
    scaled = (np.abs(arrays["row_scale"] * arrays["w_ext"]), np.abs(X / arrays["col_scale"]))
    if bounded:
        fn_max = np.where(np.isfinite(arrays["fn_max"]), arrays["fn_max"], 0.0)
        scaled = (scaled[0], arrays["fn_min"], fn_max, scaled[1])
    return np.max(np.concatenate(scaled, axis=1), axis=1, initial=0.0)


def solutions(R: Reduced, which: np.ndarray, method: str, Y: np.ndarray, status: np.ndarray, iterations: np.ndarray,
              info: np.ndarray, phase_iterations: np.ndarray) -> list[ForceSolution]:
    """The checked ForceSolutions of problems ``which`` of a solved group, vectorised over them.

    x = x₀ + V y; optimal when the kernel finished (status 0) and λmin(P(x)) is
    above the floor (0 for the LMI objectives, which are finite only strictly
    inside; −``feasibility_tolerance(x)`` for the SOCPs, whose optima lie on
    the boundary up to rounding); ``failed`` with the reason otherwise.
    """
    if which.size == 0:
        return []
    # most of a stack: evaluate all of it and keep the rows of `which` (cheaper than copying every array)
    most = 2 * which.size >= R.size
    A = R.arrays if most else take(R.arrays, which)
    objective = R.programs[0].objective
    X = (R.x0 + np.einsum("bmn,bn->bm", R.V, Y)) if most else (R.x0[which] + np.einsum("bmn,bn->bm", R.V[which], Y[which]))
    Z = np.einsum("bkam,bm->bka", A["TL"], X)
    S = A["BR"] - np.einsum("brm,bm->br", A["AR"], X)
    lam = Z[:, :, 0] - norms(Z[:, :, 1:])
    lam = np.min(np.concatenate((lam, S), axis=1) if S.shape[1] else lam, axis=1, initial=np.inf)
    lmi = objective in LMI_OBJECTIVES
    if lmi:
        floor = np.zeros(X.shape[0])
        value = lmi_objectives(A, Z, S, "log" if objective == "analytic_center" else "inv")
    else:
        floor = -np.maximum(FORCE_ABS_FLOOR, CONE_FEAS_TOL * _force_scale(A, X, bounded=bool(R.limit_row.any())))
        normal = R.programs[which[0]].system.normal_indices
        value = X[:, normal].sum(axis=1) if objective == "min_normal_sum" else np.einsum("bm,bm->b", X, X)
    residual = norms(np.einsum("bpm,bm->bp", A["grasp_map"], X) + A["w_ext"])
    every = which.size == R.size
    if not every:
        status, iterations, phase_iterations, info = status[which], iterations[which], phase_iterations[which], info[which]
        if most:
            X, S, lam, floor, value, residual = (a[which] for a in (X, S, lam, floor, value, residual))
    good = (lam > floor) & (status == 0)
    # plain Python numbers for the per-problem records (numpy scalars cost a conversion each)
    lam_, value_, residual_ = lam.tolist(), value.tolist(), residual.tolist()
    phase_, iterations_ = phase_iterations.tolist(), iterations.tolist()
    if lmi:
        with np.errstate(invalid="ignore"):
            dec = np.sqrt(np.maximum(info[:, 1], 0.0))
        decrement = [d if f else None for d, f in zip(dec.tolist(), np.isfinite(info[:, 1]).tolist())]
        extras = [{"initial_point_iterations": ph, "min_eigenvalue": lm, "newton_decrement": d}
                  for ph, lm, d in zip(phase_, lam_, decrement)]
    else:
        extras = [{"initial_point_iterations": ph, "min_eigenvalue": lm, "duality_gap": g, "dual_residual": r}
                  for ph, lm, g, r in zip(phase_, lam_, info[:, 1].tolist(), info[:, 2].tolist())]
    if R.limit_row.any():  # rows of bounds or limits: name the active banded ones
        band = A["band"][which] if most and not every else A["band"]
        banded = R.limit_row[None, :] & np.isfinite(band)
        any_banded = banded.any(axis=1)
        first = len(R.limit_row) - (0 if R.programs[which[0]].ineq_A is None else R.programs[which[0]].ineq_A.shape[0])
        for j in np.flatnonzero(any_banded):
            labels = R.programs[which[j]].ineq_labels
            extras[j]["active_limits"] = [labels[r - first] if r - first < len(labels) else f"limit{r - first}"
                                          for r in np.flatnonzero(banded[j]) if S[j, r] < band[j, r]]
    out = optimal_solutions(objective, method, value_, list(X), residual_, iterations_, extras)
    if good.all():
        return out
    for j in np.flatnonzero(~good).tolist():
        program, st, its = R.programs[which[j]], int(status[j]), iterations_[j]
        if st == INFEASIBLE and method == "batched" and not lmi:  # the SOCP kernel's dual ray
            out[j] = _failed(program, method, f"{method} stopped on a dual ray after {its} iterations (the load looks "
                             "infeasible), but no Farkas certificate of infeasibility passed its check", its)
        elif st != 0:
            out[j] = _failed(program, method, f"{method} {_WHY.get(st, 'failed')} after {its} iterations", its)
        else:
            out[j] = _failed(program, method, f"{method} left the cones (λmin(P) = {lam_[j]:.3g})", its)
    return out


def _clarabel_fallback(program: ForceProgram, status: int, iterations: int, why: str = "") -> ForceSolution | None:
    """clarabel's solution of a program the batched kernel did not finish or certify (None if clarabel cannot take it)."""
    if program.objective not in exact_cone.OBJECTIVES:
        return None
    sol = exact_cone.solve(program)
    if sol.status not in ("optimal", "infeasible"):
        return None
    why = why or f"batched kernel {_WHY.get(status, 'failed')} after {iterations} iterations; solved by clarabel"
    extra = dict(sol.extra, fallback=why)
    # an infeasible problem the infeasible-start kernel cannot recognise gets clarabel's Farkas certificate
    return ForceSolution(sol.objective, "batched", sol.status, value=sol.value, x=sol.x, residual=sol.residual,
                         certificate=sol.certificate, certificate_margin=sol.certificate_margin,
                         iterations=sol.iterations, message="; ".join(m for m in (why, sol.message) if m), extra=extra)


def solve_reduced(R: Reduced, method: str) -> list[ForceSolution]:
    """Start points, then the method's kernel, over one reduced group."""
    Y, status, phase_its = start_points(R, method)
    ok = status == 0
    kernel = _kernel(method)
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
    finished = ok & (st == 0)
    unsure = np.zeros(R.size, dtype=bool)
    if socp:
        with np.errstate(over="ignore", invalid="ignore"):  # unfinished lanes may hold huge values
            gaps, fs = kernel_dual_gaps(R, Y, duals)
        # accept only a certified optimum: f(y) − f* ≤ GFO_CERT_RTOL·|f| by weak duality
        unsure = finished & ~certified_all(gaps, fs)
    if (finished.all() if method == "batched" else ok.all()) and not unsure.any():
        # the usual stack: nothing to prove infeasible, polish or hand to clarabel
        return solutions(R, np.arange(R.size), method, Y, st, its, info, phase_its)
    out: list[ForceSolution | None] = [None] * R.size
    handed = ok & (st != 0) if method == "batched" else np.zeros(R.size, dtype=bool)
    ray = handed & (st == INFEASIBLE) if socp else np.zeros(R.size, dtype=bool)
    # a lane that stopped on a dual ray, or ended without ever reaching primal feasibility (no certified
    # iterate: its gap is still infinite, as when W⁻² outgrows double precision while z grows along a ray),
    # is infeasible if the exact Farkas certificate exists; only the others are worth clarabel's solve
    proven = np.zeros(R.size, dtype=bool)
    for b in np.flatnonzero(ray | (handed & ~np.isfinite(info[:, 1]) if socp else ray)):
        sol = infeasible_solution(R.programs[b], method, int(its[b]))
        if sol.status == "infeasible":
            out[b] = sol
            proven[b] = True
    handed &= ~proven
    plain = np.flatnonzero(ok & ~unsure & ~handed & ~proven)
    for b, sol in zip(plain.tolist(), solutions(R, plain, method, Y, st, its, info, phase_its)):
        out[b] = sol
    for b in np.flatnonzero(unsure):
        gap, f = certify_socp(R, b, Y[b], duals[b])  # the kernel's dual polished on the active set
        if certified(gap, f):
            out[b] = solutions(R, np.array([b]), method, Y, st, its, info, phase_its)[0]
            continue
        why = (f"batched kernel stalled (dual residual {info[b, 2]:.2g}, certified gap "
               f"{gap / max(abs(f), 1e-300):.2g} of |f|); solved by clarabel")
        out[b] = _clarabel_fallback(R.programs[b], int(st[b]), int(its[b]), why) or _failed(
            R.programs[b], method, why.replace("; solved by clarabel", "") + "; clarabel could not solve it either", int(its[b]))
    for b in np.flatnonzero(handed):
        # a batched problem its kernel could not finish is handed to clarabel, and says so
        why = (f"batched kernel stopped on a dual ray after {int(its[b])} iterations but no Farkas certificate "
               "was found; solved by clarabel") if ray[b] else ""
        out[b] = (_clarabel_fallback(R.programs[b], int(st[b]), int(its[b]), why)
                  or solutions(R, np.array([b]), method, Y, st, its, info, phase_its)[0])
    for b in np.flatnonzero(~ok):
        why = "" if R.consistent[b] else "G x = −w_ext has no solution (the load is outside the range of the grasp map)"
        out[b] = infeasible_solution(R.programs[b], method, int(phase_its[b]), why)
    return out  # type: ignore[return-value]


def solve_batch(programs: Sequence[ForceProgram], method: str | None = None) -> list[ForceSolution]:
    """Solve many force programs; one ForceSolution per program, in input order.

    Programs may differ in shape (they are grouped); each group is solved by
    one call of the method's compiled kernel. ``method`` defaults to
    ``batched`` (min_normal_sum, min_norm, analytic_center, barrier); with no
    method named, a min_normal_sum or min_norm program that the batched
    kernel cannot take (a soft-linear contact, a contact-force norm bound) is
    solved by clarabel, as a spec that names no method is
    (:func:`graspcli.forces.methods.default_method`): no program fails for
    want of the default.

    Raises
    ------
    SolverError
        Unknown method, or an objective the method does not solve.
    """
    named = method is not None
    method = method or DEFAULT_STACKED
    programs = list(programs)
    results: list[ForceSolution | None] = [None] * len(programs)
    for objective in set(map(_OBJECTIVE, programs)):
        lookup(method, objective, stacked=True)
    for sg in shape_groups(programs):
        idx = sg.index.tolist()
        cap = DENSE_BUDGET // dense_bytes(programs[idx[0]])
        if cap == 0:  # hundreds of contacts: the dense reduction alone would exceed the budget
            for i in idx:
                results[i] = _over_budget(programs[i], method)
            continue
        if len(idx) > cap:  # sub-stacks under the budget: the same numbers, one call each
            for lo in range(0, len(idx), cap):
                part = idx[lo:lo + cap]
                for i, sol in zip(part, solve_batch([programs[i] for i in part], method if named else None)):
                    results[i] = sol
            continue
        whole = len(idx) == len(programs)  # one shape: the group is the input, in order
        group = programs if whole else [programs[i] for i in idx]
        try:
            arrays, shape = stack_models(group, (sg.fn_min, sg.fn_max))
        except ValueError as exc:  # a soft-linear contact or a force-norm bound: no LMI block for the kernel
            for i in idx:
                p = programs[i]
                default = METHODS[default_method(p)]  # what a spec naming no method gets for this program
                if not named and default.solve is not None:
                    results[i] = default.solve(p)
                else:
                    results[i] = _failed(p, method, str(exc))
            continue
        # no load: x = 0 exactly (an interior-point method only approaches it); the program decides
        unloaded = ~np.any(arrays["w_ext"], axis=1)
        zero = np.zeros(len(group), dtype=bool)
        if unloaded.any():
            for j in np.flatnonzero(unloaded).tolist():
                if group[j].zero_is_optimal():
                    zero[j] = True
                    results[idx[j]] = zero_solution(group[j], method)
        rest = np.flatnonzero(~zero)
        if rest.size == 0:
            continue
        if rest.size < len(group):
            group, arrays = [group[j] for j in rest], take(arrays, rest)
        reduced = reduce_stacked(group, arrays, shape)
        if whole and len(reduced) == 1 and reduced[0].size == len(programs):
            return solve_reduced(reduced[0], method)  # one shape, one rank, all loaded: the input's order
        for R in reduced:
            for j, sol in zip(rest[R.index].tolist(), solve_reduced(R, method)):
                results[idx[j]] = sol
    return results  # type: ignore[return-value]
