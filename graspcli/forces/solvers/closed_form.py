"""Pott's improved closed-form tension distribution, for frictionless force sources.

Plain closed form (Pott, Bruckmann & Mikelsons, "Closed-form force
distribution for parallel wire robots", Computational Kinematics 2009): with
the medium tensions ``t_m = (t_min + t_max)/2`` the tensions nearest to t_m
that balance the wrench are

.. math::  t = t_m + G^{+}(b - G\\,t_m),\\qquad b = -w_{ext}

(the least-norm correction, G⁺ the pseudo-inverse of the structure matrix).
This solves ``min ‖t − t_m‖²`` s.t. ``G t = b`` and is the answer of the bounded
problem whenever it lies inside ``[t_min, t_max]``.

Improved closed form (Pott, "An improved force distribution algorithm for
over-constrained cable-driven parallel robots", Computational Kinematics 2013,
pp. 139–146): while some cable is outside its bounds, fix the one with the
largest violation at the bound it violates, move its force to the right-hand
side, and solve the plain closed form for the remaining cables. It stops when
every tension fits (success) or when fewer free cables than rank G remain
(the redundancy ``r = m − rank G`` is used up: failure), so it needs at most
r + 1 passes. It is not complete: it can fail where bounded tensions exist.
This backend then asks the exact program (clarabel) whether they do, and says
so: ``failed`` with ``feasible: true``, or ``infeasible`` with that program's
Farkas certificate.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from graspcli.contact.blocks import is_frictionless
from graspcli.errors import SolverError
from graspcli.forces.program import ForceProgram
from graspcli.forces.solution import ForceSolution
from graspcli.forces.solvers import exact_cone
from graspcli.tol import BALANCE_RTOL, CONE_FEAS_TOL, FORCE_ABS_FLOOR, RANK_RTOL
from graspcli.typed import ArrayLike, FloatArray, frozen

METHOD = "closed_form"


@dataclass(frozen=True)
class ClosedForm:
    """Outcome of :func:`closed_form_tensions`.

    Attributes
    ----------
    tensions : (m,) float
        The last pass's tensions [N] (within bounds only when ``ok``).
    ok : bool
        Every tension within its bounds and the wrench balanced.
    passes : int
        Pseudo-inverse solves made (1 for the plain closed form).
    at_min, at_max : tuple of int
        Cables the improved form fixed at their lower / upper bound.
    residual : float
        ‖G t − b‖ [N, N·m].
    message : str
        Why it failed (empty on success).
    """

    tensions: FloatArray
    ok: bool
    passes: int
    at_min: tuple[int, ...]
    at_max: tuple[int, ...]
    residual: float
    message: str = ""


def closed_form_tensions(
    G: ArrayLike,
    target: ArrayLike,
    t_min: ArrayLike,
    t_max: ArrayLike,
    *,
    row_scale: ArrayLike | None = None,
    improved: bool = True,
) -> ClosedForm:
    """Tensions t with ``G t = target`` and ``t_min ≤ t ≤ t_max`` by the (improved) closed form.

    Parameters
    ----------
    G : (p, m) float
        Structure matrix: wrench on the platform per unit tension [-, m].
    target : (p,) float
        The wrench the cables must supply, −w_ext [N, N·m].
    t_min, t_max : (m,) float
        Finite tension bounds [N].
    row_scale : (p,) float, optional
        Row weights (1 on forces, 1/λ on torques) that make the rank decision
        and the least-squares solves unit-consistent.
    improved : bool
        False: the plain closed form (one pass).
    """
    G = np.asarray(G, dtype=float)
    b = np.asarray(target, dtype=float)
    lo = np.asarray(t_min, dtype=float)
    hi = np.asarray(t_max, dtype=float)
    p, m = G.shape
    if lo.shape != (m,) or hi.shape != (m,) or b.shape != (p,):
        raise ValueError(f"closed form: expected bounds of shape ({m},) and a target of shape ({p},)")
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))) or np.any(lo > hi):
        raise ValueError("closed form: expected finite bounds with t_min <= t_max")
    S = np.ones(p) if row_scale is None else np.asarray(row_scale, dtype=float)
    Gr, br = S[:, None] * G, S * b
    sv = np.linalg.svd(Gr, compute_uv=False)
    rank = int(np.sum(sv > RANK_RTOL * sv[0])) if sv.size and sv[0] > 0 else 0
    tm = 0.5 * (lo + hi)
    tol = max(FORCE_ABS_FLOOR, CONE_FEAS_TOL * float(np.mean(np.abs(tm))))  # zero bounds: the solvers' absolute accuracy
    norm_G = float(sv[0]) if sv.size else 0.0

    t = tm.copy()
    free = np.ones(m, dtype=bool)
    rhs = br.copy()
    at_min: list[int] = []
    at_max: list[int] = []
    passes = 0

    def result(ok: bool, message: str = "") -> ClosedForm:
        return ClosedForm(frozen(t), ok, passes, tuple(at_min), tuple(at_max), float(np.linalg.norm(G @ t - b)), message)

    while True:
        F = np.flatnonzero(free)
        dt, *_ = np.linalg.lstsq(Gr[:, F], rhs - Gr[:, F] @ tm[F], rcond=RANK_RTOL)
        t[F] = tm[F] + dt
        passes += 1
        res = float(np.linalg.norm(Gr @ t - br))
        if res > BALANCE_RTOL * (float(np.linalg.norm(br)) + norm_G * float(np.linalg.norm(t))):
            return result(False, f"after {passes} passes the {F.size} free cables cannot balance the wrench "
                                 f"(scaled residual {res:.3g}): the fixed cables took the rank they needed")
        viol = np.maximum(lo[F] - t[F], t[F] - hi[F])
        j = int(np.argmax(viol))
        if viol[j] <= tol:
            return result(True)
        i = int(F[j])
        if not improved:
            return result(False, f"the closed form leaves cable {i} outside its bounds by {viol[j]:.6g} N")
        below = lo[i] - t[i] >= t[i] - hi[i]
        t[i] = lo[i] if below else hi[i]
        (at_min if below else at_max).append(i)
        free[i] = False
        rhs = rhs - Gr[:, i] * t[i]
        if int(free.sum()) < rank:
            return result(False, f"cable {i} violated its bounds by {viol[j]:.6g} N after {passes} passes and the "
                                 f"redundancy (m - rank G = {m - rank}) is used up")


def _check_program(program: ForceProgram) -> None:
    sysm = program.system
    if not all(is_frictionless(c) for c in sysm.contacts):
        raise SolverError("method 'closed_form' needs frictionless force sources (cables); this system has friction contacts")
    if program.ineq_A is not None and program.ineq_A.shape[0]:
        raise SolverError("method 'closed_form' takes tension bounds only, not further linear limits")
    if not np.all(np.isfinite(program.fn_max)):
        raise SolverError("method 'closed_form' needs a finite upper bound on every tension (t_m = (t_min + t_max)/2)")


def solve(program: ForceProgram) -> ForceSolution:
    """Solve a cable force program by the improved closed form (see module docstring)."""
    _check_program(program)
    sysm = program.system
    cf = closed_form_tensions(sysm.grasp_map, program.target, program.fn_min, program.fn_max, row_scale=sysm.row_scale)
    extra = {"passes": cf.passes, "at_min": list(cf.at_min), "at_max": list(cf.at_max)}
    if cf.ok:
        x = np.array(cf.tensions)
        return ForceSolution(program.objective, METHOD, "optimal", value=program.value(x), x=x,
                             residual=sysm.residual(x), extra=extra)
    # The closed form is incomplete: let the exact program say whether bounded tensions exist.
    exact = exact_cone.solve(replace(program, objective="min_normal_sum"))
    why = f"improved closed form failed after {cf.passes} passes: {cf.message}"
    if exact.status == "optimal":
        return ForceSolution(
            program.objective, METHOD, "failed",
            message=f"{why}; tensions within the bounds do exist (the exact program finds some): "
                    "use objective min_norm or min_sum here",
            extra={**extra, "feasible": True},
        )
    if exact.status == "infeasible":
        return ForceSolution(
            program.objective, METHOD, "infeasible", certificate=exact.certificate,
            certificate_margin=exact.certificate_margin,
            message=f"{why}; no tensions within the bounds exist (certificate from the exact program)",
            extra={**extra, **exact.extra, "feasible": False},
        )
    return ForceSolution(program.objective, METHOD, "failed",
                         message=f"{why}; the exact program could not decide feasibility either: {exact.message}",
                         extra=extra)
