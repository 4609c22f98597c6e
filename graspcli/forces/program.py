"""Force programs: MLS Problem 3 on a wrench system, before any solver.

Find x with ``G x = -w_ext``, ``x_i ∈ FC_i``, ``fn_min_i ≤ fn_i ≤ fn_max_i``,
optional linear limits ``A x ≤ b`` (joint torques τ = Jᵀf) and optional bounds
``‖f_i‖ ≤ force_max_i`` on each contact force's norm (a fingertip's
``max_force``: a second-order cone), minimising:

==================  ===========================================
objective           cost
==================  ===========================================
``min_normal_sum``  Σ_i fn_i
``min_max_normal``  max_i fn_i
``min_norm``        Σ_i ‖x_i‖²
``closed_form``     Σ_i (fn_i − (fn_min_i + fn_max_i)/2)², by Pott's improved
                    closed form (frictionless sources: cables)
==================  ===========================================
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspcli.typed import ArrayLike, FloatArray, frozen
from graspcli.wrench.system import WrenchSystem

OBJECTIVES: dict[str, str] = {
    "min_normal_sum": "Σ fn",
    "min_max_normal": "max fn",
    "min_norm": "Σ ‖x_i‖²",
    "closed_form": "Σ (fn_i − fn_mid_i)² by Pott's improved closed form",
}

#: Objectives only for frictionless force sources with upper bounds (cable robots).
CABLE_ONLY_OBJECTIVES: tuple[str, ...] = ("closed_form",)


@dataclass(frozen=True)
class ForceProgram:
    """A force-distribution problem, independent of the solver.

    Attributes
    ----------
    system : WrenchSystem
    objective : str
        A key of :data:`OBJECTIVES`.
    fn_min, fn_max : (k,) float
        Bounds on each normal force [N] (0 and +inf by default).
    ineq_A : (r, m) float, optional
    ineq_b : (r,) float, optional
        Extra linear limits ``ineq_A x ≤ ineq_b`` (joint torques and the like).
    ineq_labels : tuple of str
        One name per row of ``ineq_A``, for reports.
    force_max : (k,) float, optional
        Bound on the norm of each contact force ‖B_i x_i‖ (the 3-vector f_i,
        moments excluded) [N]; +inf where a contact has none.
    """

    system: WrenchSystem
    objective: str
    fn_min: FloatArray
    fn_max: FloatArray
    ineq_A: FloatArray | None = None
    ineq_b: FloatArray | None = None
    ineq_labels: tuple[str, ...] = ()
    force_max: FloatArray | None = None

    @property
    def target(self) -> FloatArray:
        """The wrench the contacts must supply, −w_ext (p,)."""
        return -self.system.external_wrench

    def value(self, x: ArrayLike) -> float:
        """The objective at x."""
        x = np.asarray(x, dtype=float)
        fn = x[self.system.normal_indices]
        if self.objective == "min_normal_sum":
            return float(fn.sum())
        if self.objective == "min_max_normal":
            return float(fn.max())
        if self.objective == "min_norm":
            return float(x @ x)
        if self.objective == "closed_form":
            return float(np.sum((fn - 0.5 * (self.fn_min + self.fn_max)) ** 2))
        raise KeyError(self.objective)


def build_force_program(
    system: WrenchSystem,
    objective: str = "min_normal_sum",
    *,
    fn_min: ArrayLike | float | None = None,
    fn_max: ArrayLike | float | None = None,
    ineq_A: ArrayLike | None = None,
    ineq_b: ArrayLike | None = None,
    ineq_labels: tuple[str, ...] = (),
    force_max: ArrayLike | float | None = None,
) -> ForceProgram:
    """Assemble a :class:`ForceProgram`; scalars broadcast to every contact.

    Raises
    ------
    ValueError
        Unknown objective, or bounds of the wrong shape or order.
    """
    if objective not in OBJECTIVES:
        raise ValueError(f"unknown objective {objective!r}; expected one of {', '.join(OBJECTIVES)}")
    k = system.k

    def bound(v, default):
        arr = np.full(k, default, dtype=float) if v is None else np.broadcast_to(np.asarray(v, dtype=float), (k,)).copy()
        arr[np.isnan(arr)] = default
        return arr

    lo, hi = bound(fn_min, 0.0), bound(fn_max, np.inf)
    if np.any(lo < 0):
        raise ValueError("fn_min: normal forces are non-negative")
    if np.any(lo > hi):
        raise ValueError("fn_min exceeds fn_max")
    fmax = None
    if force_max is not None:
        fmax = bound(force_max, np.inf)
        if np.any(fmax <= 0):
            raise ValueError("force_max: expected positive bounds on the contact force norms")
        if np.any(lo > fmax):
            raise ValueError("fn_min exceeds force_max")
        fmax = frozen(fmax) if np.any(np.isfinite(fmax)) else None
    A = b = None
    if ineq_A is not None:
        A = np.atleast_2d(np.asarray(ineq_A, dtype=float))
        b = np.atleast_1d(np.asarray(ineq_b, dtype=float))
        if A.shape != (b.size, system.m):
            raise ValueError(f"ineq_A: expected shape ({b.size}, {system.m}), got {A.shape}")
        A, b = frozen(A), frozen(b)
    return ForceProgram(system, objective, frozen(lo), frozen(hi), A, b, tuple(ineq_labels), fmax)
