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
``analytic_center`` tr(C·P(x)) − log det P(x)  (MLS Problem 3(a))
``barrier``         tr(Wp·P(x) + Wb·P(x)⁻¹)   (Lippiello et al.)
``internal_scaling`` λ in x = G⁺(−w_ext) + λ·x_N  (seed 004)
==================  ===========================================

A friction safety factor s ∈ (0, 1] (``friction_margin``) solves the same
problem on the cones of friction s·μ (and s·μt): every force then keeps
friction use ≤ s against the contact's full μ (:func:`with_friction_margin`).

P(x) is the block-diagonal LMI of :mod:`graspcli.forces.lmi.model`: one block per
contact (1×1 frictionless, 2×2 point or soft) and one 1×1 slack block per
bound and linear limit. The weights C, Wp, Wb are symmetric matrices over
P's rows (contacts' blocks in order, then the rows of ``ineq_A``); only their
diagonal blocks act on a block-diagonal P, so other entries must be zero.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspcli.forces.lmi.model import build_lmi_model, lmi_objective, p_sizes
from graspcli.tol import WEIGHT_SYMMETRY_RTOL
from graspcli.typed import ArrayLike, FloatArray, frozen
from graspcli.wrench.system import WrenchSystem

OBJECTIVES: dict[str, str] = {
    "min_normal_sum": "Σ fn",
    "min_max_normal": "max fn",
    "min_norm": "Σ ‖x_i‖²",
    "closed_form": "Σ (fn_i − fn_mid_i)² by Pott's improved closed form",
    "analytic_center": "tr(C P) − log det P",
    "barrier": "tr(Wp P + Wb P⁻¹)",
    "internal_scaling": "λ: x = G⁺(−w_ext) + λ x_N",
}

#: Objectives only for frictionless force sources with upper bounds (cable robots).
CABLE_ONLY_OBJECTIVES: tuple[str, ...] = ("closed_form",)

#: Objectives whose cost is defined on the LMI P(x) and its weights.
LMI_OBJECTIVES = ("analytic_center", "barrier")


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
    C, Wp, Wb : (p̄, p̄) float, optional
        Weights of ``analytic_center`` (C) and ``barrier`` (Wp, Wb) over the
        rows of P (identity when None); p̄ = Σ_i (1 or 2) + rows of ``ineq_A``.
    ineq_band : (r,) float, optional
        Activation band of each linear-limit row in the LMI objectives [the
        row's unit]: the row's barrier acts only while its slack is below
        the band (inf or None: always, as CONTRACT §4 defines the barrier).
    """

    system: WrenchSystem
    objective: str
    fn_min: FloatArray
    fn_max: FloatArray
    ineq_A: FloatArray | None = None
    ineq_b: FloatArray | None = None
    ineq_labels: tuple[str, ...] = ()
    force_max: FloatArray | None = None
    C: FloatArray | None = None
    Wp: FloatArray | None = None
    Wb: FloatArray | None = None
    ineq_band: FloatArray | None = None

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
        if self.objective in LMI_OBJECTIVES:
            return lmi_objective(build_lmi_model(self), x, "log" if self.objective == "analytic_center" else "inv")
        if self.objective == "internal_scaling":
            # x − G⁺(−w_ext) = λ x_N with mean fn(x_N) = 1, so λ is the mean added normal force [N]
            return float(np.mean((x - self.particular_solution())[self.system.normal_indices]))
        raise KeyError(self.objective)

    def particular_solution(self) -> FloatArray:
        """x₀ = G⁺(−w_ext), the least-norm contact coordinates balancing w_ext (seed 004)."""
        sysm = self.system
        Gr = sysm.torque_scaled_grasp_map
        x0, *_ = np.linalg.lstsq(Gr, sysm.row_scale * self.target, rcond=None)
        return x0

    def force_scale(self, x: ArrayLike | None = None) -> float:
        """The problem's force scale [N]: the largest of |w_ext| (torques over λ),
        the finite normal-force and force-norm bounds and, when given, |x|
        (moments over λ). 0 for an unloaded, unbounded problem at x = 0.
        """
        sysm = self.system
        parts = [np.abs(sysm.row_scale * sysm.external_wrench), self.fn_min, self.fn_max[np.isfinite(self.fn_max)]]
        if self.force_max is not None:
            parts.append(self.force_max[np.isfinite(self.force_max)])
        if x is not None:
            parts.append(np.abs(np.asarray(x, dtype=float) / sysm.col_scale))
        return float(max((float(np.max(p, initial=0.0)) for p in parts), default=0.0))

    def feasibility_tolerance(self, x: ArrayLike | None = None) -> float:
        """How far [N] a solution may stray outside a cone or bound and still count as on it.

        ``max(FORCE_ABS_FLOOR, CONE_FEAS_TOL · force_scale(x))``: relative to
        the problem's forces, with an absolute floor at the solvers' accuracy
        so that a zero load (whose exact answer is x = 0) is not judged by a
        tolerance of 0.
        """
        from graspcli.tol import CONE_FEAS_TOL, FORCE_ABS_FLOOR

        return max(FORCE_ABS_FLOOR, CONE_FEAS_TOL * self.force_scale(x))

    def zero_is_optimal(self) -> bool:
        """True when x = 0 is admissible and optimal: no load, no lower bound on any
        normal force, every linear limit satisfied at 0, and an objective that
        is ≥ 0 with value 0 there (Σ fn, max fn, Σ‖x_i‖²).
        """
        if self.objective not in ("min_normal_sum", "min_max_normal", "min_norm"):
            return False
        if np.any(self.system.external_wrench != 0.0) or np.any(self.fn_min != 0.0):
            return False
        return self.ineq_b is None or bool(np.all(self.ineq_b >= 0.0))

    @property
    def p_rows(self) -> int:
        """p̄, the number of rows of P (the size of the weight matrices)."""
        return sum(p_sizes(self.system.contacts)) + (0 if self.ineq_A is None else self.ineq_A.shape[0])


def with_friction_margin(system: WrenchSystem, margin: float | None) -> WrenchSystem:
    """``system`` with every contact's μ and μt multiplied by the safety factor ``margin`` ∈ (0, 1].

    None or 1 return ``system`` itself. Patches are scaled before they are
    expanded, so their corners take s·μ too.

    Raises
    ------
    ValueError
        A factor outside (0, 1].
    """
    if margin is None:
        return system
    s = float(margin)
    if not (np.isfinite(s) and 0.0 < s <= 1.0):
        raise ValueError(f"friction_margin: expected a factor in (0, 1], got {margin}")
    if s == 1.0:
        return system
    return system.friction_scaled(s)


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
    C: ArrayLike | float | None = None,
    Wp: ArrayLike | float | None = None,
    Wb: ArrayLike | float | None = None,
    ineq_band: ArrayLike | float | None = None,
    friction_margin: float | None = None,
) -> ForceProgram:
    """Assemble a :class:`ForceProgram`; scalars broadcast to every contact.

    ``friction_margin`` s ∈ (0, 1] solves on the cones of friction s·μ
    (:func:`with_friction_margin`); the program's ``system`` is then the
    scaled one, and reports measure friction use against the caller's system.

    Weights C, Wp, Wb are each a positive scalar (times I), a positive
    diagonal, or a symmetric matrix whose diagonal blocks are positive
    definite, over P's rows; the contacts' part alone may be given, and the
    limit rows then get weight 1.

    Raises
    ------
    ValueError
        Unknown objective, or bounds or weights of the wrong shape, order or sign.
    """
    if objective not in OBJECTIVES:
        raise ValueError(f"unknown objective {objective!r}; expected one of {', '.join(OBJECTIVES)}")
    system = with_friction_margin(system, friction_margin)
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
    r = 0 if A is None else A.shape[0]
    band = None
    if ineq_band is not None:
        band = np.broadcast_to(np.asarray(ineq_band, dtype=float), (r,)).copy()
        if np.any(~(band > 0)):
            raise ValueError("ineq_band: expected positive bands (inf for none)")
        band = frozen(band)
    sizes = p_sizes(system.contacts) + (1,) * r
    weights = {name: weight_matrix(name, v, sizes, r) for name, v in (("C", C), ("Wp", Wp), ("Wb", Wb))}
    return ForceProgram(system, objective, frozen(lo), frozen(hi), A, b, tuple(ineq_labels), fmax, ineq_band=band, **weights)


def weight_matrix(name: str, value: ArrayLike | float | None, sizes: tuple[int, ...], limit_rows: int = 0) -> FloatArray | None:
    """A weight over P's rows as a checked (p̄, p̄) matrix (None stays None: identity).

    ``sizes`` are the block sizes of P, the last ``limit_rows`` of them the
    linear-limit rows; a weight over the contacts' rows alone is extended by
    1 on those rows.
    """
    if value is None:
        return None
    n = sum(sizes)
    nc = n - limit_rows
    W = np.asarray(value, dtype=float)
    M = None
    if W.ndim == 0:
        M = float(W) * np.eye(n)
    elif W.ndim == 1 and W.size in (n, nc):
        M = np.diag(np.concatenate((W, np.ones(n - W.size))))
    elif W.ndim == 2 and W.shape[0] == W.shape[1] and W.shape[0] in (n, nc):
        M = np.eye(n)
        M[: W.shape[0], : W.shape[0]] = W
    if M is None:
        want = f"{n}" if n == nc else f"{nc} or {n}"
        raise ValueError(f"{name}: expected a scalar, {want} diagonal entries or a square matrix of that size over the rows of P, got shape {W.shape}")
    if not np.all(np.isfinite(M)) or not np.allclose(M, M.T, rtol=0, atol=WEIGHT_SYMMETRY_RTOL * max(1.0, float(np.max(np.abs(M))))):
        raise ValueError(f"{name}: expected a finite symmetric matrix")
    mask = np.zeros((n, n), dtype=bool)
    r = 0
    for d in sizes:
        mask[r : r + d, r : r + d] = True
        if np.min(np.linalg.eigvalsh(M[r : r + d, r : r + d])) <= 0:
            raise ValueError(f"{name}: the block of rows {r}..{r + d - 1} is not positive definite")
        r += d
    if np.any(M[~mask] != 0):
        raise ValueError(f"{name}: entries outside P's diagonal blocks have no effect on a block-diagonal P; set them to 0")
    return frozen(M)
