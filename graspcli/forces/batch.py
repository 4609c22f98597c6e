"""Many force programs of one shape, reduced and solved together.

``solve_batch(programs, method)`` groups the programs by shape (contact
models, limit rows, objective), stacks each group, eliminates G x = −w_ext
(x = x₀ + V y, V an orthonormal basis of ker G, by a compiled Householder
QR over the batch in SIMD lanes, an SVD where G looks rank-deficient),
finds an interior point by HTL00's phase I, runs the method's compiled
kernel over the group, and returns one checked :class:`ForceSolution` per
program, in input order. A single ``solve(program, "newton")`` is a batch of
one. Infeasible programs get a Farkas certificate from the clarabel backend.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from importlib import import_module

import numpy as np

from graspcli.errors import SolverError
from graspcli.forces.lmi import LORENTZ_J, build_lmi_model
from graspcli.forces.program import LMI_OBJECTIVES, ForceProgram
from graspcli.forces.solution import ForceSolution, zero_solution
from graspcli.forces.solvers.clarabel_ import infeasible_solution
from graspcli.tol import ACTIVE_RTOL, GFO_CERT_RTOL, GFO_MAXIT, RANK_RTOL

#: Householder QR of Gᵀ is trusted when min |R_jj| / max |R_jj| exceeds this;
#: below it (near rank deficiency, where unpivoted QR can misjudge the rank)
#: the SVD with RANK_RTOL decides. 1e-6 keeps every well-posed grasp on QR.
QR_RANK_RATIO = 1e-6

#: Methods of this module's pipeline → their kernel module (exposing ``run``).
KERNEL_MODULES: dict[str, str] = {
    "newton": "graspcli.forces.solvers.newton_",
    "interior_point": "graspcli.forces.solvers.interior_point_",
    "dikin": "graspcli.forces.solvers.dikin_",
    "gradient_flow": "graspcli.forces.solvers.gradient_flow_",
    "batched": "graspcli.forces.solvers.batched_",
}


@dataclass
class Reduced:
    """A stacked group of B programs in reduced coordinates (arrays lead with B).

    ``D`` is the kernels' data tuple (see :mod:`graspcli.forces.lmi_kernels`);
    the objective is t·(c·y + κ/2‖y‖²) + const plus the LMI terms.
    """

    programs: list[ForceProgram]
    x0: np.ndarray  # (B, m)
    V: np.ndarray  # (B, m, n)
    D: tuple
    c: np.ndarray  # (B, n)
    kappa: float
    const: np.ndarray  # (B,)
    nu: float
    consistent: np.ndarray  # (B,) bool: G x = −w_ext solvable
    labels: tuple[str, ...]
    limit_row: np.ndarray
    index: np.ndarray  # (B,) positions of the programs in the list given to reduce_batch
    axis: np.ndarray  # (B, m) the cone axes (normal-force directions) in x

    @property
    def size(self) -> int:
        return self.x0.shape[0]

    @property
    def n(self) -> int:
        return self.V.shape[2]


def shape_key(program: ForceProgram) -> tuple:
    """Programs with equal keys stack into one batch."""
    sysm = program.system
    r = 0 if program.ineq_A is None else program.ineq_A.shape[0]
    return (
        program.objective,
        sysm.planar,
        tuple(c.model.value for c in sysm.contacts),
        tuple(np.isfinite(program.fn_max)),
        tuple(program.fn_min > 0),
        r,
    )


#: The per-program arrays of an LMI model stacked for the reduction.
MODEL_ARRAYS = ("TL", "AR", "BR", "LL", "WL", "WR", "LR", "band")


def stack_models(programs: Sequence[ForceProgram]) -> tuple[dict[str, np.ndarray], object]:
    """The arrays of every program's LMI model stacked (leading axis B), and the first model.

    This is the Python part of a batch (one model per program); what follows
    it, :func:`reduce_stacked`, is compiled or vectorised over the batch.
    """
    models = [build_lmi_model(p) for p in programs]
    arrays = {k: np.stack([getattr(mdl, k) for mdl in models]) for k in MODEL_ARRAYS}
    arrays["G"] = np.ascontiguousarray(np.stack([p.system.row_scale[:, None] * p.system.grasp_map for p in programs]))
    arrays["tgt"] = np.ascontiguousarray(np.stack([p.system.row_scale * p.target for p in programs]))
    arrays["axis"] = np.stack([p.system.axis for p in programs])
    return arrays, models[0]


def reduce_batch(programs: Sequence[ForceProgram]) -> list[Reduced]:
    """Stack programs of one shape key and eliminate the equality; one Reduced per rank."""
    programs = list(programs)
    arrays, model = stack_models(programs)
    return reduce_stacked(programs, arrays, model)


def reduce_stacked(programs: list[ForceProgram], arrays: dict[str, np.ndarray], model) -> list[Reduced]:
    """:func:`reduce_batch` from the stacked arrays of :func:`stack_models`."""
    G, tgt = arrays["G"], arrays["tgt"]
    out = []
    B, p, m = G.shape
    if m > p:  # the usual case: one compiled Householder QR per problem, SVD only where G looks rank-deficient
        from graspcli.forces.lmi_kernels import eliminate_equality

        X0, Vq, ratio = np.empty((B, m)), np.empty((B, m, m - p)), np.empty(B)
        eliminate_equality(G, tgt, X0, Vq, ratio)
        full = ratio > QR_RANK_RATIO
        if np.all(full):  # no copies on the usual path
            res = np.linalg.norm(np.einsum("bpm,bm->bp", G, X0) - tgt, axis=1)
            consistent = res <= 1e-9 * np.maximum(np.linalg.norm(tgt, axis=1), 1e-300)
            return [_reduced(programs, arrays, model, X0, Vq, consistent, np.arange(B))]
        if np.any(full):
            idx = np.flatnonzero(full)
            res = np.linalg.norm(np.einsum("bpm,bm->bp", G[idx], X0[idx]) - tgt[idx], axis=1)
            consistent = res <= 1e-9 * np.maximum(np.linalg.norm(tgt[idx], axis=1), 1e-300)
            out.append(_reduced([programs[i] for i in idx], _take(arrays, idx), model, X0[idx], Vq[idx], consistent, idx))
        rest = np.flatnonzero(~full)
    else:
        rest = np.arange(B)
    if rest.size == 0:
        return out
    U, S, Vt = np.linalg.svd(G[rest], full_matrices=True)
    rank = np.sum(S > RANK_RTOL * S[:, :1], axis=1)
    for r in np.unique(rank):
        sel = np.flatnonzero(rank == r)
        idx = rest[sel]
        Ur, Sr, Vr = U[sel][:, :, :r], S[sel][:, :r], Vt[sel]
        coef = np.einsum("bpr,bp->br", Ur, tgt[idx]) / Sr
        x0 = np.einsum("brm,br->bm", Vr[:, :r, :], coef)
        V = np.transpose(Vr[:, r:, :], (0, 2, 1)).copy()
        res = np.linalg.norm(np.einsum("bpm,bm->bp", G[idx], x0) - tgt[idx], axis=1)
        scale = np.linalg.norm(tgt[idx], axis=1) + Sr[:, 0] * np.linalg.norm(x0, axis=1)
        consistent = res <= 1e-9 * np.maximum(scale, 1e-300)
        out.append(_reduced([programs[i] for i in idx], _take(arrays, idx), model, x0, V, consistent, idx))
    return out


def _take(arrays: dict[str, np.ndarray], idx: np.ndarray) -> dict[str, np.ndarray]:
    return {k: a[idx] for k, a in arrays.items()}


def _reduced(programs, arrays, model, x0, V, consistent, index) -> Reduced:
    from graspcli.forces.lmi_kernels import assemble

    objective = programs[0].objective
    TL, AR, BR, LL, WL, WR, LR, band = (arrays[k] for k in MODEL_ARRAYS)
    B, nl, nr, n = x0.shape[0], TL.shape[1], AR.shape[1], V.shape[2]
    Z0, NL, KL = np.empty((B, nl, 4)), np.empty((B, nl, 4, n)), np.empty((B, nl, n, n))
    EL, S0, NR = np.empty((B, nl, n)), np.empty((B, nr)), np.empty((B, nr, n))
    assemble(*(np.ascontiguousarray(a, dtype=float) for a in (TL, AR, BR, LL, x0, V)), Z0, NL, KL, EL, S0, NR)
    kappa = 0.0
    if objective in LMI_OBJECTIVES:
        c = np.einsum("bkan,bka->bn", NL, WL) + np.einsum("brn,br->bn", NR, WR)
        const = np.einsum("bka,bka->b", WL, Z0) + np.einsum("br,br->b", WR, S0)
    elif objective == "min_normal_sum":
        a = arrays["axis"]
        c = np.einsum("bmn,bm->bn", V, a)
        const = np.einsum("bm,bm->b", a, x0)
    elif objective == "min_norm":
        c = 2.0 * np.einsum("bmn,bm->bn", V, x0)
        kappa = 2.0
        const = np.einsum("bm,bm->b", x0, x0)
    else:
        raise SolverError(f"objective {objective!r} has no reduced LMI form")
    D = tuple(np.ascontiguousarray(a, dtype=float) for a in (Z0, NL, KL, EL, LL, S0, NR, LR, band))
    return Reduced(list(programs), x0, V, D, np.ascontiguousarray(c), kappa, const, model.nu, consistent,
                   model.labels, model.limit_row, index, arrays["axis"])


def lambda_min(R: Reduced) -> np.ndarray:
    """(B,) λmin(P(x₀)) over blocks and rows."""
    Z0, S0 = R.D[0], R.D[5]
    lam = Z0[:, :, 0] - np.linalg.norm(Z0[:, :, 1:], axis=2)
    return np.min(np.concatenate((lam, S0), axis=1), axis=1, initial=np.inf)


#: Bounds tried for the phase-I trace row, in units of ‖P(x₀)‖ (see phase_one).
PHASE_ONE_BOUNDS = (10.0, 1e3, 1e5)


def phase_one(R: Reduced, maxit: int = GFO_MAXIT, todo: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """HTL00 initial points: (Y (B, n), status (B,), iterations (B,)).

    Problems whose x₀ = G⁺(−w_ext) is already strictly admissible start at
    y = 0 with no iteration. The others solve min σ s.t. P(y) + σI ⪰ 0 from
    y = 0, σ₀ = −λmin(P(x₀)) + β, with one extra row bounding Σ u_b + Σ s_r
    (P's trace, up to the factor 2 on 2×2 blocks) so that the problem stays
    bounded on force-closure grasps, whose admissible set is a cone. A small
    bound keeps the start near the load's scale; problems that are infeasible
    under it are retried with larger ones (PHASE_ONE_BOUNDS), and a final
    ``infeasible`` still has to be proven by a Farkas certificate.
    """
    from graspcli.forces import lmi_kernels as K

    B, n = R.size, R.n
    Y = np.zeros((B, n))
    status = np.where(R.consistent, K.OK, K.INFEASIBLE)
    iters = np.zeros(B, dtype=np.int64)
    lam = lambda_min(R)
    todo = R.consistent & ~(lam > 0) & (True if todo is None else todo)
    if not np.any(todo):
        return Y, status, iters
    Z0, NL, KL, EL, LL, S0, NR, LR, band = R.D
    nl, nr = Z0.shape[1], S0.shape[1]
    e0 = np.zeros((B, nl, 4, 1))
    e0[:, :, 0, 0] = 1.0
    NLa = np.concatenate((NL, e0), axis=3)
    size = 1.0 + np.sum(np.abs(Z0), axis=(1, 2)) + np.sum(np.abs(S0), axis=1)
    trace_row = -(np.sum(NL[:, :, 0, :], axis=1) + np.sum(NR, axis=1))
    NRa = np.concatenate((
        np.concatenate((NR, np.ones((B, nr, 1))), axis=2),
        np.concatenate((trace_row, np.zeros((B, 1))), axis=1)[:, None, :],
    ), axis=1)
    # NLaᵀ J NLa with NLa = [NL, e₀]: KL bordered by J e₀ = e₀
    KLa = np.empty((B, nl, n + 1, n + 1))
    KLa[:, :, :n, :n] = KL
    KLa[:, :, :n, n] = NL[:, :, 0, :]
    KLa[:, :, n, :n] = NL[:, :, 0, :]
    KLa[:, :, n, n] = 1.0
    zeros_e = np.zeros((B, nl, n + 1))
    for factor in PHASE_ONE_BOUNDS:
        S0a = np.concatenate((S0, (factor * size - np.sum(Z0[:, :, 0], axis=1) - np.sum(S0, axis=1))[:, None]), axis=1)
        Da = tuple(np.ascontiguousarray(a, dtype=float) for a in (
            Z0, NLa, KLa, zeros_e, np.zeros_like(LL), S0a, NRa, np.zeros((B, nr + 1)), np.full((B, nr + 1), np.inf),
        ))
        Ya = np.zeros((B, n + 1))
        Ya[:, n] = np.maximum(-lam, 0.0) + 0.1 * size / max(nl + nr, 1)
        st = np.zeros(B, dtype=np.int64)
        it = np.zeros(B, dtype=np.int64)
        K.initial_points(Ya, Da, todo, R.nu + 1.0, maxit, st, it)
        Y[todo] = Ya[todo, :n]
        status[todo] = st[todo]
        iters[todo] += it[todo]
        todo = todo & (st != K.OK)
        if not np.any(todo):
            break
    return Y, status, iters


def squeeze_start(R: Reduced) -> tuple[np.ndarray, np.ndarray]:
    """A cheap interior point: x₀ + λ·Π a, Π the projection on ker G and a the cone axes.

    Π a is the internal force closest to "every contact pushes along its
    normal"; on most force-closure grasps it lies strictly inside every cone,
    and then each 2×2 block admits λ > λ_b (the larger root of
    q(z₀ + λ z_N) = 0) and each row an interval of λ, all in closed form,
    vectorised over the batch. Returns (Y (B, n), ok (B,)); problems where
    it does not apply (ok false) need HTL00's phase I.
    """
    Z0, NL, KL, EL, LL, S0, NR, LR, band = R.D
    yN = np.einsum("bmn,bm->bn", R.V, R.axis)
    zN = np.einsum("bkan,bn->bka", NL, yN)
    sN = np.einsum("brn,bn->br", NR, yN)
    inside = np.all(zN[:, :, 0] > np.linalg.norm(zN[:, :, 1:], axis=2), axis=1)
    J = np.diag(LORENTZ_J)
    qa = np.einsum("bka,a,bka->bk", zN, J, zN)
    qb = np.einsum("bka,a,bka->bk", Z0, J, zN)
    qc = np.einsum("bka,a,bka->bk", Z0, J, Z0)
    with np.errstate(invalid="ignore", divide="ignore"):
        disc = qb * qb - qa * qc
        # q(λ) = qa λ² + 2 qb λ + qc with qa > 0: inside for λ beyond the larger root, everywhere without one
        lam_b = np.where(disc < 0, -np.inf, (-qb + np.sqrt(np.maximum(disc, 0.0))) / qa)
        lo = np.max(np.concatenate((lam_b, np.where(sN > 0, -S0 / sN, -np.inf)), axis=1), axis=1, initial=-np.inf)
        hi = np.min(np.where(sN < 0, -S0 / sN, np.inf), axis=1, initial=np.inf)
    scale = np.maximum(np.max(np.abs(Z0), axis=(1, 2), initial=0.0), 1e-12)
    ok = inside & np.isfinite(lo) & (lo < hi) & R.consistent
    lo = np.where(ok, lo, 0.0)
    hi = np.where(ok, hi, np.inf)
    step = np.maximum(np.abs(lo), scale)
    lam = np.where(np.isfinite(hi), np.minimum(lo + step, 0.5 * (lo + hi)), lo + step)
    Y = np.where(ok[:, None], lam[:, None] * yN, 0.0)
    return Y, ok


def certified(gap: float, f: float) -> bool:
    """A certified gap f(y) − g(z) within GFO_CERT_RTOL·|f| (a gap below −tol means y is infeasible)."""
    return bool(-GFO_CERT_RTOL * abs(f) <= gap <= GFO_CERT_RTOL * abs(f))


def kernel_dual_gaps(R: Reduced, Y: np.ndarray, duals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(bound, f) of :func:`certify_socp`'s first candidate (the kernel's own z) for every problem at once."""
    Z0, NL, S0, NR = R.D[0], R.D[1], R.D[5], R.D[6]
    B, nl, nr, n = Y.shape[0], Z0.shape[1], S0.shape[1], Y.shape[1]
    N = np.concatenate((NL.reshape(B, 4 * nl, n), NR), axis=1)
    h = np.concatenate((Z0.reshape(B, 4 * nl), S0), axis=1)
    kappa = float(R.kappa)
    f = R.const + np.einsum("bn,bn->b", R.c, Y) + 0.5 * kappa * np.einsum("bn,bn->b", Y, Y)
    zl = duals[:, : 4 * nl].reshape(B, nl, 4)
    inside = np.all(zl[..., 0] >= np.linalg.norm(zl[..., 1:], axis=2), axis=1) & np.all(duals[:, 4 * nl:] >= 0.0, axis=1)
    r = R.c - np.einsum("bmn,bm->bn", N, duals)
    zh = np.einsum("bm,bm->b", duals, h)
    if kappa > 0.0:
        gap = f - (R.const - zh - np.einsum("bn,bn->b", r, r) / (2.0 * kappa))
    else:
        gap = f - (R.const - zh) + np.linalg.norm(r, axis=1) * np.linalg.norm(Y, axis=1)
    return np.where(inside, gap, np.inf), f


def certify_socp(R: Reduced, b: int, y: np.ndarray, zd: np.ndarray) -> tuple[float, float]:
    """A certified bound on f(y) − f* for SOCP problem b of a batched group: (bound, f(y)).

    The problem is min f(y) = c·y + κ/2‖y‖² + const s.t. s = h + N y ∈ K
    (K: Lorentz blocks of 4 coordinates, then non-negative rows). For any
    z ∈ K weak duality gives f* ≥ g(z) = const − z·h − ‖c − Nᵀz‖²/(2κ)
    (κ > 0), or f* ≥ const − z·h when Nᵀz = c (κ = 0). The kernel's own dual
    point ``zd`` is the first candidate; the second is polished on the
    primal slacks' active set (see :data:`graspcli.tol.ACTIVE_RTOL`):
    z_k = λ_k (s0, −s_v) on blocks on the cone boundary, z_k free on blocks
    at the apex, zr_j ≥ 0 on active rows, 0 elsewhere, starting from the
    kernel's z there and moved least (in norm) to satisfy Nᵀz = c + κ y. The smaller
    certified gap f(y) − g(z) of the two is returned (+inf when neither
    candidate is a dual point, e.g. a negative λ); for κ = 0 the remaining
    rounding residual r = c − Nᵀz is charged as ‖r‖·‖y‖.
    """
    Z0, NL, S0, NR = R.D[0][b], R.D[1][b], R.D[5][b], R.D[6][b]
    nl, nr, n = Z0.shape[0], S0.shape[0], y.size
    N = np.vstack((NL.reshape(4 * nl, n), NR))
    h = np.concatenate((Z0.ravel(), S0))
    c, kappa, const = R.c[b], float(R.kappa), float(R.const[b])
    f = const + float(c @ y) + 0.5 * kappa * float(y @ y)
    s = h + N @ y

    def in_cone(z: np.ndarray) -> bool:
        zl = z[: 4 * nl].reshape(nl, 4)
        return bool(np.all(zl[:, 0] >= np.linalg.norm(zl[:, 1:], axis=1)) and np.all(z[4 * nl:] >= 0.0))

    def bound(z: np.ndarray) -> float:
        if not in_cone(z):
            return np.inf
        r = c - N.T @ z
        if kappa > 0.0:
            return f - (const - float(z @ h) - float(r @ r) / (2.0 * kappa))
        return f - (const - float(z @ h)) + float(np.linalg.norm(r) * np.linalg.norm(y))

    zd = np.asarray(zd, dtype=float)
    best = bound(zd)
    sl = s[: 4 * nl].reshape(nl, 4)
    norms = np.linalg.norm(sl, axis=1)
    scale = max(float(np.max(norms, initial=0.0)), float(np.max(np.abs(s[4 * nl:]), initial=0.0)), 1e-300)
    tol = ACTIVE_RTOL * scale
    cols, kinds = [], []  # columns of E (z = E u) and what each unknown must satisfy
    for k in range(nl):
        if norms[k] <= tol:  # at the apex: z_k anywhere in the cone
            for a in range(4):
                e = np.zeros(N.shape[0])
                e[4 * k + a] = 1.0
                cols.append(e)
                kinds.append(("apex", k))
        elif sl[k, 0] - np.linalg.norm(sl[k, 1:]) <= tol:  # on the boundary: z_k ∝ (s0, −s_v)
            e = np.zeros(N.shape[0])
            e[4 * k : 4 * k + 4] = np.concatenate(([sl[k, 0]], -sl[k, 1:])) / norms[k]
            cols.append(e)
            kinds.append(("ray", k))
    for j in range(nr):
        if s[4 * nl + j] <= tol:
            e = np.zeros(N.shape[0])
            e[4 * nl + j] = 1.0
            cols.append(e)
            kinds.append(("ray", -1))
    if cols:
        E = np.array(cols).T
        A = N.T @ E
        u0 = E.T @ zd  # the kernel's dual on the active set (E's columns are orthonormal)
        du, *_ = np.linalg.lstsq(A, c + kappa * y - A @ u0, rcond=None)  # least change that restores Nᵀz = c + κy
        u = u0 + du
        rays = np.array([kd == "ray" for kd, _ in kinds])
        u[rays & (u < 0.0) & (u > -1e-14 * max(1.0, float(np.max(np.abs(u)))))] = 0.0  # rounding below zero
        best = min(best, bound(E @ u))
    return best, f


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


def start_points(R: Reduced, method: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(Y, status, phase-I iterations): where each problem's method starts.

    The seeds' methods start at HTL00's initial point; the batched method
    starts its primal–dual SOCP iterations at y = 0 (x = x₀, infeasible
    starts are part of that method) and its Newton iterations at
    :func:`squeeze_start` where that applies, at HTL00's point otherwise.
    """
    if method == "batched" and R.programs[0].objective not in LMI_OBJECTIVES:
        return np.zeros((R.size, R.n)), np.where(R.consistent, 0, 1), np.zeros(R.size, dtype=np.int64)
    if method == "batched":
        Y, quick = squeeze_start(R)
        Y1, status, phase_its = phase_one(R, todo=~quick)
        Y[~quick] = Y1[~quick]
        return Y, status, phase_its
    return phase_one(R)


def _clarabel_fallback(program: ForceProgram, status: int, iterations: int, why: str = "") -> ForceSolution | None:
    """clarabel's solution of a program the batched kernel did not finish or certify (None if clarabel cannot take it)."""
    from graspcli.forces.solvers import SOLVERS

    if program.objective not in SOLVERS["clarabel"][2]:
        return None
    from graspcli.forces.solvers.clarabel_ import solve as clarabel_solve

    sol = clarabel_solve(program)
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
    kernel = import_module(KERNEL_MODULES[method])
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
    from graspcli.forces.solvers import SOLVERS

    method = method or "batched"
    if method not in KERNEL_MODULES:
        raise SolverError(f"method {method!r} has no batched kernel; available: {', '.join(KERNEL_MODULES)}")
    programs = list(programs)
    groups: dict[tuple, list[int]] = {}
    results: list[ForceSolution | None] = [None] * len(programs)
    for i, p in enumerate(programs):
        if p.objective not in SOLVERS[method][2]:
            raise SolverError(f"method {method!r} does not solve objective {p.objective!r} (it solves {', '.join(SOLVERS[method][2])})")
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


def solve_one(program: ForceProgram, method: str) -> ForceSolution:
    """One program through the batched pipeline (what every LMI method's ``solve`` is)."""
    return solve_batch([program], method)[0]
