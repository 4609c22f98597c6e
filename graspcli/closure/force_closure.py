"""Force closure on the exact friction cones (MLS §5.2, Property 3).

(G, FC) is force closure iff rank G = p and some internal force lies strictly
inside FC. Both halves are decided with evidence:

1. rank: SVD of the λ-scaled grasp map; a rank-deficient G is refuted by a
   left null vector v (Gᵀv = 0, so v·G_i x_i = 0 ≥ 0 on every cone).
2. interior internal force: the second-order-cone program

   .. math:: t^* = \\max t \\;\\text{s.t.}\\; G x = 0,\\; \\textstyle\\sum_i fn_i = k,
             \\; x_i - t\\,a_i \\in FC_i

   (a_i the cone axis). For point and soft contacts ``x_i − t a_i ∈ FC_i`` is
   ``P_i(x_i) ⪰ t I``, MLS Problem 2' on the LMI. t* > 0 gives the internal
   force certificate and ``closure_margin = t*``: the depth, in units of the
   mean normal force, that the best internal force keeps inside every cone
   (0 < t* ≤ 1).
3. otherwise its dual, ``max s s.t. G_iᵀu − s a_i ∈ FC_i*, Σ_i a_iᵀG_iᵀu = k``,
   gives s* = −t* ≥ 0 and the separating wrench u (MLS Property 4 (4)).

The margin program of every grasp whose contacts all have Lorentz or row
forms (every model but ``soft-linear``) is solved by the batched SOCP kernel
(:mod:`graspcli.closure.margin_kernel`), one grasp being a stack of one
(:func:`force_closure_group`), so a grasp gets the same answer alone and in
any stack; clarabel solves the separation program, the margin program of the
other grasps, of a grasp too large for the kernel's memory budget (its dense
data grows with the cube of the contact count, clarabel's sparse program with
its nonzeros: :data:`graspcli.closure.margin_kernel.DENSE_BUDGET`), and any
margin program the kernel cannot finish (the result's ``message`` says so).
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from graspcli.closure.certificates import Check, verify_internal_force, verify_internal_forces, verify_separating_wrench
from graspcli.closure.margin_kernel import AXIS_IN_RANGE, OVER_BUDGET, SOLVED, solve_margins, substack_size
from graspcli.conic import ConicBuilder, solve_conic
from graspcli.tol import CLOSURE_MARGIN_TOL, RANK_RTOL, chop
from graspcli.typed import FloatArray
from graspcli.contact.cones import add_dual_cone, add_primal_cone
from graspcli.contact.margin_rows import has_margin_rows
from graspcli.wrench.system import WrenchSystem, prime_grasp_maps


@dataclass(frozen=True)
class ClosureResult:
    """Verdict of :func:`force_closure` with its evidence.

    Attributes
    ----------
    force_closure : bool
    margin : float
        ``closure_margin`` ∈ [0, 1]; 0 when not force closure.
    rank : int
        Rank of the λ-scaled grasp map.
    singular_values : (p,) float
        Of the λ-scaled grasp map [-].
    internal_force : (m,) float or None
        Certificate of closure: G x = 0, x strictly inside FC, mean fn = 1.
    separating_wrench : (p,) float or None
        Certificate of non-closure (unit norm): v·G_i x_i ≥ 0 on every cone.
    verified : bool
        The certificate passed its independent check.
    message : str
        Why a verdict is uncertified, or how it was reached.
    """

    force_closure: bool
    margin: float
    rank: int
    singular_values: FloatArray
    internal_force: FloatArray | None
    separating_wrench: FloatArray | None
    verified: bool
    message: str = ""

    def certificate(self) -> dict:
        """The report's ``certificate`` block."""
        out: dict = {"verified": self.verified, "rank": self.rank}
        if self.internal_force is not None:
            out["internal_force"] = chop(self.internal_force).tolist()
        if self.separating_wrench is not None:
            out["separating_wrench"] = chop(self.separating_wrench).tolist()
        if self.message:
            out["message"] = self.message
        return out


def margin_program(system: WrenchSystem):
    """max t s.t. S G x = 0, aᵀx = k, x_i − t a_i ∈ FC_i. Variables (x, t)."""
    m, k = system.m, system.k
    b = ConicBuilder()
    b.add_variables(m + 1)
    t = m
    Gr = system.torque_scaled_grasp_map
    b.equal(np.hstack((Gr, np.zeros((system.p, 1)))), np.zeros(system.p))
    b.equal(np.concatenate((system.axis, [0.0]))[None, :], np.array([float(k)]))
    for c, o in zip(system.contacts, system.offsets):
        M = np.zeros((c.dim, m + 1))
        M[:, o : o + c.dim] = np.eye(c.dim)
        M[c.normal_index, t] = -1.0
        add_primal_cone(b, c, M)
    q = np.zeros(m + 1)
    q[t] = -1.0
    return b.build(q=q)


def separation_program(system: WrenchSystem):
    """max s s.t. (S G_i)ᵀu − s a_i ∈ FC_i*, Σ_i a_iᵀ(S G_i)ᵀu = k. Variables (u, s)."""
    p, k = system.p, system.k
    b = ConicBuilder()
    b.add_variables(p + 1)
    Gr = system.torque_scaled_grasp_map
    b.equal(np.concatenate((system.axis @ Gr.T, [0.0]))[None, :], np.array([float(k)]))
    for c, o in zip(system.contacts, system.offsets):
        M = np.zeros((c.dim, p + 1))
        M[:, :p] = Gr[:, o : o + c.dim].T
        M[c.normal_index, p] = -1.0
        add_dual_cone(b, c, M)
    q = np.zeros(p + 1)
    q[p] = -1.0
    return b.build(q=q)


def grasp_rank(system: WrenchSystem, svd=None) -> tuple[int, FloatArray, FloatArray]:
    """(rank, (p,) singular values, U) of the λ-scaled grasp map; ``svd`` is its precomputed full SVD."""
    U, sv, _ = np.linalg.svd(system.scaled_grasp_map, full_matrices=True) if svd is None else svd
    sv_full = np.zeros(system.p)
    sv_full[: sv.size] = sv
    smax = sv_full[0] if sv_full[0] > 0 else 1.0
    return int(np.sum(sv_full > RANK_RTOL * smax)), sv_full, U


def force_closure(system: WrenchSystem) -> ClosureResult:
    """Decide force closure of ``system``'s contacts on the exact cones.

    The external wrench plays no part. Never raises on a degenerate grasp: a
    verdict that cannot be certified comes back with ``verified=False``.
    """
    if kernel_shape(system):
        return force_closure_group([system])[0]
    rank, sv_full, U = grasp_rank(system)
    if rank < system.p:
        return rank_deficient(system, rank, sv_full, U)
    return closure_from_margin(system, rank, sv_full, solve_conic(margin_program(system)))


def kernel_shape(system: WrenchSystem) -> bool:
    """Whether the system's margin program goes to the batched SOCP kernel (no soft-linear contact)."""
    return all(has_margin_rows(c) for c in system.contacts)


#: Why the kernel left a margin program to clarabel, by its status code (graspcli.forces.lmi.status).
_UNFINISHED = {2: "reached the iteration limit", 3: "stalled (no certified optimum in floating point)"}


def force_closure_group(systems: Sequence[WrenchSystem]) -> list[ClosureResult]:
    """:func:`force_closure` of same-shape systems (planarity and contact models), whose shape :func:`kernel_shape` accepts.

    1. rank: one stacked SVD of the λ-scaled grasp maps (the LAPACK call of a single SVD, per matrix);
    2. the margin programs of the full-rank grasps in one kernel call (:func:`graspcli.closure.margin_kernel.solve_margins`);
    3. t* > CLOSURE_MARGIN_TOL: the internal force, re-verified in closed form, is the certificate and its
       depth the margin; t* ≤ CLOSURE_MARGIN_TOL: the separating wrench of the kernel's dual point,
       under the same check (:func:`kernel_separation`; clarabel's separation program when it fails,
       and for grasps whose cones are not all curved, :func:`curved_cones`); no feasible margin point (the axis in the row space of S G): clarabel's separation program
       (:func:`separation_verdict`); a program the kernel did not finish: clarabel's path of
       :func:`closure_from_margin`, with a ``message`` saying so.

    Steps 1–3 run on sub-stacks of at most :func:`graspcli.closure.margin_kernel.substack_size` grasps, so
    that their dense arrays stay under :data:`graspcli.closure.margin_kernel.DENSE_BUDGET` however many
    grasps there are. A grasp whose own arrays exceed it (hundreds of contacts) goes to clarabel's margin
    program, under the same checks (:func:`closure_from_margin`).

    Each grasp's numbers come from its own data alone: the result of a grasp does not depend on the
    other members of ``systems``, nor on the sub-stack it is solved in.
    """
    systems = list(systems)
    if not systems:
        return []
    prime_grasp_maps(systems)
    size = max(1, substack_size(systems[0]))
    if size >= len(systems):
        return _closure_substack(systems)
    out: list[ClosureResult] = []
    for i in range(0, len(systems), size):
        out.extend(_closure_substack(systems[i : i + size]))
    return out


def _closure_substack(systems: list[WrenchSystem]) -> list[ClosureResult]:
    """:func:`force_closure_group` of a stack of at most :func:`substack_size` grasps (or of one grasp)."""
    stack = np.array([s.scaled_grasp_map for s in systems])
    U, sv, Vt = np.linalg.svd(stack, full_matrices=True)
    out: list[ClosureResult | None] = [None] * len(systems)
    full = []
    for j, s in enumerate(systems):
        rank, sv_full, Uj = grasp_rank(s, (U[j], sv[j], Vt[j]))
        if rank < s.p:
            out[j] = rank_deficient(s, rank, sv_full, Uj)
        else:
            full.append((j, rank, sv_full))
    if not full:
        return out  # type: ignore[return-value]
    group = [systems[j] for j, _, _ in full]
    sols = solve_margins(group)
    t_, status_, iters_ = sols.t.tolist(), sols.status.tolist(), sols.iterations.tolist()
    with np.errstate(over="ignore", invalid="ignore"):  # an unfinished lane may hold huge values
        checks = verify_internal_forces(group, sols.x)  # one vectorised check of every kernel answer
    for i, (j, rank, sv_full) in enumerate(full):
        s = systems[j]
        if status_[i] == SOLVED:
            if t_[i] <= CLOSURE_MARGIN_TOL:
                out[j] = kernel_separation(s, rank, sv_full, sols.separating[i])
            else:
                out[j] = closure_from_internal_force(s, rank, sv_full, t_[i], sols.x[i], "batched kernel", checks[i])
            continue
        if status_[i] == AXIS_IN_RANGE:  # no internal force with Σ fn = k: the separation program decides
            out[j] = separation_verdict(s, rank, sv_full, "infeasible (Σ fn = 0 on every internal force)")
            continue
        if status_[i] == OVER_BUDGET:  # too many contacts for the kernel's dense data: clarabel's program, its checks
            res = closure_from_margin(s, rank, sv_full, solve_conic(margin_program(s)))
            why = f"margin program: {s.k} contacts exceed the batched kernel's memory budget; solved by clarabel"
            out[j] = replace(res, message="; ".join(m for m in (why, res.message) if m))
            continue
        why = (f"margin program: batched kernel {_UNFINISHED.get(status_[i], 'failed')} after "
               f"{iters_[i]} iterations; solved by clarabel")
        res = closure_from_margin(s, rank, sv_full, solve_conic(margin_program(s)))
        out[j] = replace(res, message="; ".join(m for m in (why, res.message) if m))
    return out  # type: ignore[return-value]


def rank_deficient(system: WrenchSystem, rank: int, sv_full: FloatArray, U: FloatArray) -> ClosureResult:
    """The verdict of a rank-deficient grasp map: not force closure, refuted by a left null vector."""
    u = U[:, -1]
    v = system.row_scale * u
    v = _canonical_sign(v / np.linalg.norm(v))
    chk = verify_separating_wrench(system, v)
    msg = "" if chk.ok else f"rank G = {rank} < {system.p}, but the null vector failed verification ({chk.value:.3g})"
    return ClosureResult(False, 0.0, rank, sv_full, None, v, chk.ok, msg)


def closure_from_margin(system: WrenchSystem, rank: int, sv_full: FloatArray, sol) -> ClosureResult:
    """The verdict of a full-rank grasp from its margin program's solution (:func:`margin_program`).

    t* > CLOSURE_MARGIN_TOL with a verified internal force: closure;
    otherwise the separation program decides, with its separating wrench.
    """
    # variable m is t (soft-linear cones append auxiliaries after it)
    if sol.status == "solved" and sol.z is not None:
        return closure_from_internal_force(system, rank, sv_full, float(sol.z[system.m]), sol.z[: system.m],
                                           sol.raw_status)
    return separation_verdict(system, rank, sv_full, sol.raw_status)


def closure_from_internal_force(system: WrenchSystem, rank: int, sv_full: FloatArray, t: float, x: FloatArray,
                                margin_status: str, check: Check | None = None) -> ClosureResult:
    """The verdict of a full-rank grasp from its margin program's optimum (t*, x) by either solver.

    t* > CLOSURE_MARGIN_TOL: closure, when x passes :func:`verify_internal_force` (whose depth is the
    margin; ``check`` is that check when already made); t* ≤ CLOSURE_MARGIN_TOL: :func:`separation_verdict`.
    ``margin_status`` names the margin program's outcome in a message that reports neither certificate.
    """
    if t > CLOSURE_MARGIN_TOL:
        chk = verify_internal_force(system, x) if check is None else check
        if chk.ok and chk.value > CLOSURE_MARGIN_TOL:
            return ClosureResult(True, float(chk.value), rank, sv_full, np.array(x, dtype=float), None, True)
        # The solver's point does not survive the independent check: say so.
        return ClosureResult(
            False, 0.0, rank, sv_full, None, None, False,
            f"internal force found by the solver failed verification (depth {chk.value:.3g}, residual {chk.residual:.3g})",
        )
    return separation_verdict(system, rank, sv_full, margin_status)


def curved_cones(system: WrenchSystem) -> bool:
    """Whether every friction cone of ``system`` is a spatial Lorentz cone (point, soft, a patch's corners).

    Then the separation program's optimal ray is unique on every grasp measured, and the margin
    kernel's dual point gives clarabel's wrench to the solvers' accuracy (:func:`kernel_separation`).
    A frictionless contact or a planar cone is polyhedral: the program is then linear in those
    constraints, its optimal face can be wide, and two solvers stop at different points of it
    (up to 0.09 apart for eight frictionless contacts), so such grasps keep clarabel's program.
    """
    return not system.planar and all(c.model.has_friction for c in system.contacts)


def kernel_separation(system: WrenchSystem, rank: int, sv_full: FloatArray, u: FloatArray) -> ClosureResult:
    """Not force closure, proved by the wrench of the margin kernel's dual point (u λ-scaled, unnormalised)
    or by the separation program's (:func:`separation_verdict`).

    With curved cones (:func:`curved_cones`) the dual's wrench comes first and the separation program
    only decides when it fails its check (:func:`verify_separating_wrench`); with polyhedral ones the
    separation program comes first, and the dual's wrench, under the same check, refutes a grasp the
    program could not (clarabel stopping on a numerical error, say), with a message saying so.
    """
    if curved_cones(system):
        v = _dual_wrench(system, u)
        return (ClosureResult(False, 0.0, rank, sv_full, None, v, True) if v is not None
                else separation_verdict(system, rank, sv_full, "batched kernel"))
    res = separation_verdict(system, rank, sv_full, "batched kernel")
    if not res.verified:
        v = _dual_wrench(system, u)
        if v is not None:
            return ClosureResult(False, 0.0, rank, sv_full, None, v, True,
                                 f"separating wrench from the margin kernel's dual point ({res.message})")
    return res


def _dual_wrench(system: WrenchSystem, u: FloatArray) -> FloatArray | None:
    """The unit separating wrench v of the dual's direction u, when it passes :func:`verify_separating_wrench`."""
    v = system.row_scale * u
    nv = float(np.linalg.norm(v))
    if not (nv > 0 and np.isfinite(nv)):
        return None
    v = v / nv
    return v if verify_separating_wrench(system, v).ok else None


def separation_verdict(system: WrenchSystem, rank: int, sv_full: FloatArray, margin_status: str) -> ClosureResult:
    """Not force closure, proved by the separation program's wrench (:func:`separation_program`, clarabel)."""
    sep = solve_conic(separation_program(system))
    if sep.status == "solved" and sep.z is not None:
        u = sep.z[: system.p]
        v = system.row_scale * u
        nv = np.linalg.norm(v)
        if nv > 0:
            v = v / nv
            chk = verify_separating_wrench(system, v)
            if chk.ok:
                return ClosureResult(False, 0.0, rank, sv_full, None, v, True)
            return ClosureResult(
                False, 0.0, rank, sv_full, None, v, False,
                f"separating wrench failed verification (dual depth {chk.value:.3g})",
            )
    return ClosureResult(
        False, 0.0, rank, sv_full, None, None, False,
        f"no certificate either way (margin program {margin_status}, separation program {sep.raw_status})",
    )


def best_internal_force(system: WrenchSystem) -> tuple[float, FloatArray | None]:
    """The internal force deepest inside the cones, whatever the rank of G.

    MLS Table 5.4's internal forces N(G) ∩ int(FC) exist for grasps that are
    not force closure too (two point fingers squeezing a box). Solves the
    margin program of :func:`force_closure` without its rank test.

    Returns
    -------
    (margin, x) : (float, (m,) float)
        x verified by :func:`verify_internal_force` (G x = 0, mean fn = 1,
        every cone depth ≥ margin > 0), or ``(0.0, None)`` when none is found.
    """
    sol = solve_conic(margin_program(system))
    # variable m is t (soft-linear cones append auxiliaries after it)
    if sol.status == "solved" and sol.z is not None and sol.z[system.m] > CLOSURE_MARGIN_TOL:
        x = sol.z[: system.m].copy()
        chk = verify_internal_force(system, x)
        if chk.ok and chk.value > CLOSURE_MARGIN_TOL:
            return float(chk.value), x
    return 0.0, None


def _canonical_sign(v: FloatArray) -> FloatArray:
    """Null vectors have no sign; fix it (largest entry positive) for stable reports."""
    i = int(np.argmax(np.abs(v)))
    return v if v[i] >= 0 else -v
