"""Stacked force programs in reduced coordinates, and where their methods start.

:func:`reduce_batch` stacks programs of one :func:`shape_key`, builds their
LMI models and eliminates G x = −w_ext (x = x₀ + V y, V an orthonormal basis
of ker G): a compiled Householder QR over the batch in SIMD lanes
(:mod:`graspcli.forces.lmi.lane_qr`), an SVD where G looks rank-deficient.
The result, one :class:`Reduced` per rank, carries the kernels' data tuple.
:func:`start_points` gives each problem its strictly admissible start:
HTL00's phase I (:func:`phase_one`) or the closed-form :func:`squeeze_start`.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache
from itertools import chain, repeat
from operator import attrgetter, is_

import numpy as np

from graspcli.errors import SolverError
from graspcli.contact.blocks import LORENTZ_J
from graspcli.forces.lmi.model import stack_lmi_models
from graspcli.forces.lmi.status import INFEASIBLE, OK
from graspcli.forces.program import LMI_OBJECTIVES, ForceProgram
from graspcli.tol import CONSISTENCY_RTOL, GFO_MAXIT, QR_RANK_RATIO, RANK_RTOL, SQUEEZE_SCALE_FLOOR


@dataclass
class Reduced:
    """A stacked group of B programs in reduced coordinates (arrays lead with B).

    ``D`` is the kernels' data tuple (see :mod:`graspcli.forces.lmi.barrier`);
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
    limit_row: np.ndarray
    index: np.ndarray  # (B,) positions of the programs in the list given to reduce_batch
    axis: np.ndarray  # (B, m) the cone axes (normal-force directions) in x
    arrays: dict  # the stacked LMI model and systems of :func:`stack_models` (leading axis B)

    @property
    def size(self) -> int:
        return self.x0.shape[0]

    @property
    def n(self) -> int:
        return self.V.shape[2]


def norms(a: np.ndarray) -> np.ndarray:
    """‖·‖₂ over the last axis of a real array: ``np.linalg.norm(a, axis=-1)`` bit for bit (the same
    squares, sum and root) without its generic dispatch, which a small stack pays on every call."""
    return np.sqrt(np.add.reduce(a * a, axis=-1))


def shape_key(program: ForceProgram) -> tuple:
    """Programs with equal keys stack into one batch."""
    sysm = program.system
    r = 0 if program.ineq_A is None else program.ineq_A.shape[0]
    return (
        program.objective,
        sysm.planar,
        tuple(c.model for c in sysm.contacts),
        np.isfinite(program.fn_max).tobytes(),
        (program.fn_min > 0).tobytes(),
        r,
    )


_MODEL = attrgetter("model")
_SYSTEM = attrgetter("system")
_INEQ = attrgetter("ineq_A")
_OBJECTIVE_PLANAR = attrgetter("objective", "system.planar")
_SYSTEM_CONTACTS = attrgetter("system.contacts")


def _one_structure(programs: Sequence[ForceProgram]) -> bool:
    """Whether every program shares the structural part of :func:`shape_key` (objective, planarity,
    contact models, no limit rows): the usual stack, decided with a few C-level passes over the
    programs instead of one key per program."""
    p0 = programs[0]
    if not all(map(is_, map(_INEQ, programs), repeat(None))):
        return False
    if set(map(_OBJECTIVE_PLANAR, programs)) != {(p0.objective, p0.system.planar)}:
        return False
    contacts = list(map(_SYSTEM_CONTACTS, programs))
    models = tuple(map(_MODEL, p0.system.contacts))
    k = len(models)
    if set(map(len, contacts)) != {k}:
        return False
    flat = list(map(_MODEL, chain.from_iterable(contacts)))
    return all(set(flat[i::k]) == {m} for i, m in enumerate(models))


def shape_groups(programs: Sequence[ForceProgram]) -> list[ShapeGroup]:
    """The programs of each :func:`shape_key`, in order of first appearance, with their stacked bounds.

    The same partition as grouping by :func:`shape_key`, in two steps: the
    structural part of the key (objective, planarity, contact models, limit
    rows) per program (one pass for a stack that shares it, the usual case),
    then the bound patterns (finite fn_max, positive fn_min) of each
    structural group at once on its stacked bounds, which is what a stack of
    thousands spends its time on otherwise. Each group keeps those stacked
    bounds for :func:`stack_models`.
    """
    if programs and _one_structure(programs):
        firsts: list[list[int]] | list[range] = [range(len(programs))]
    else:
        first: dict[tuple, list[int]] = {}
        for i, p in enumerate(programs):
            sysm = p.system
            key = (p.objective, sysm.planar, tuple(map(_MODEL, sysm.contacts)), 0 if p.ineq_A is None else p.ineq_A.shape[0])
            first.setdefault(key, []).append(i)
        firsts = list(first.values())
    out: list[ShapeGroup] = []
    for idx in firsts:
        members = programs if len(idx) == len(programs) else [programs[i] for i in idx]
        fn_min = np.array(list(map(attrgetter("fn_min"), members)), dtype=float).reshape(len(idx), -1)
        fn_max = np.array(list(map(attrgetter("fn_max"), members)), dtype=float).reshape(len(idx), -1)
        idx = np.asarray(idx)
        pattern = np.concatenate((np.isfinite(fn_max), fn_min > 0), axis=1)
        if idx.size == 1 or not pattern.any() or pattern.all():
            out.append(ShapeGroup(idx, fn_min, fn_max))
            continue
        _, first_at, which = np.unique(pattern, axis=0, return_index=True, return_inverse=True)
        which = which.ravel()
        for g in range(first_at.size):
            sel = which == g
            out.append(ShapeGroup(idx[sel], fn_min[sel], fn_max[sel]))
    out.sort(key=lambda group: int(group.index[0]))
    return out


@dataclass(frozen=True)
class ShapeGroup:
    """Positions (ascending) of the programs of one shape in the list given to :func:`shape_groups`,
    and their bounds fn_min, fn_max stacked (len(index), k)."""

    index: np.ndarray
    fn_min: np.ndarray
    fn_max: np.ndarray


#: The per-program arrays of an LMI model stacked for the reduction.
MODEL_ARRAYS = ("TL", "AR", "BR", "LL", "WL", "WR", "LR", "band")


def stack_models(programs: Sequence[ForceProgram], bounds: tuple[np.ndarray, np.ndarray] | None = None,
                 ) -> tuple[dict[str, np.ndarray], tuple[np.ndarray, float]]:
    """The arrays of every program's LMI model and wrench system stacked (leading axis B), and
    (limit_row, ν) of the shape.

    One vectorised step per contact slot and row
    (:func:`graspcli.forces.lmi.model.stack_lmi_models`) and one gather of
    the systems' cached maps; what follows, :func:`reduce_stacked`, is
    compiled or vectorised over the batch. ``bounds``: the programs' stacked
    (fn_min, fn_max) when the caller has them (a :class:`ShapeGroup`).
    """
    arrays, limit_row, nu = stack_lmi_models(programs, bounds)
    systems = list(map(_SYSTEM, programs))
    # np.array of a list of equal-shaped arrays copies in C (np.stack goes through Python per element)
    arrays["grasp_map"] = np.array(list(map(attrgetter("grasp_map"), systems)))
    arrays["w_ext"] = np.array(list(map(attrgetter("external_wrench"), systems)))
    arrays["row_scale"] = row_scale = np.array(list(map(attrgetter("row_scale"), systems)))
    arrays["col_scale"] = np.array(list(map(attrgetter("col_scale"), systems)))
    # the product WrenchSystem.torque_scaled_grasp_map computes, elementwise (bit for bit the same), at once
    arrays["G"] = row_scale[:, :, None] * arrays["grasp_map"]
    arrays["tgt"] = -row_scale * arrays["w_ext"]
    # the cone axes depend only on the contact models and dimensions, which a shape shares (a plain
    # contiguous copy, not a broadcast view: the einsums over it then take the same loops as before)
    arrays["axis"] = np.repeat(systems[0].axis[None, :], len(systems), axis=0)
    return arrays, (limit_row, nu)


@cache
def _reduction_kernels():
    """(eliminate_equality, assemble), the compiled QR elimination and batched assembly: imported on
    first use (numba loads their machine code then) and kept, where an import statement in the call
    would repeat the module lookup for every stack."""
    from graspcli.forces.lmi.lane_qr import eliminate_equality
    from graspcli.forces.lmi.linalg import assemble

    return eliminate_equality, assemble


def reduce_batch(programs: Sequence[ForceProgram]) -> list[Reduced]:
    """Stack programs of one shape key and eliminate the equality; one Reduced per rank."""
    programs = list(programs)
    arrays, shape = stack_models(programs)
    return reduce_stacked(programs, arrays, shape)


def reduce_stacked(programs: list[ForceProgram], arrays: dict[str, np.ndarray], shape) -> list[Reduced]:
    """:func:`reduce_batch` from the stacked arrays of :func:`stack_models`."""
    G, tgt = arrays["G"], arrays["tgt"]
    out = []
    B, p, m = G.shape
    if m > p:  # the usual case: one compiled Householder QR per problem, SVD only where G looks rank-deficient
        eliminate_equality, _ = _reduction_kernels()
        X0, Vq, ratio = np.empty((B, m)), np.empty((B, m, m - p)), np.empty(B)
        eliminate_equality(G, tgt, X0, Vq, ratio)
        full = ratio > QR_RANK_RATIO
        if np.all(full):  # no copies on the usual path
            res = norms(np.einsum("bpm,bm->bp", G, X0) - tgt)
            consistent = res <= CONSISTENCY_RTOL * np.maximum(norms(tgt), 1e-300)
            return [_reduced(programs, arrays, shape, X0, Vq, consistent, np.arange(B))]
        if np.any(full):
            idx = np.flatnonzero(full)
            res = norms(np.einsum("bpm,bm->bp", G[idx], X0[idx]) - tgt[idx])
            consistent = res <= CONSISTENCY_RTOL * np.maximum(norms(tgt[idx]), 1e-300)
            out.append(_reduced([programs[i] for i in idx], take(arrays, idx), shape, X0[idx], Vq[idx], consistent, idx))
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
        res = norms(np.einsum("bpm,bm->bp", G[idx], x0) - tgt[idx])
        scale = norms(tgt[idx]) + Sr[:, 0] * norms(x0)
        consistent = res <= CONSISTENCY_RTOL * np.maximum(scale, 1e-300)
        out.append(_reduced([programs[i] for i in idx], take(arrays, idx), shape, x0, V, consistent, idx))
    return out


def take(arrays: dict[str, np.ndarray], idx: np.ndarray) -> dict[str, np.ndarray]:
    """The stacked arrays of problems ``idx`` only."""
    return {k: a[idx] for k, a in arrays.items()}


def _reduced(programs, arrays, shape, x0, V, consistent, index) -> Reduced:
    _, assemble = _reduction_kernels()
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
    limit_row, nu = shape
    return Reduced(list(programs), x0, V, D, np.ascontiguousarray(c), kappa, const, nu, consistent,
                   limit_row, index, arrays["axis"], arrays)


def lambda_min(R: Reduced) -> np.ndarray:
    """(B,) λmin(P(x₀)) over blocks and rows."""
    Z0, S0 = R.D[0], R.D[5]
    lam = Z0[:, :, 0] - norms(Z0[:, :, 1:])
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
    from graspcli.forces.lmi.newton import initial_points

    B, n = R.size, R.n
    Y = np.zeros((B, n))
    status = np.where(R.consistent, OK, INFEASIBLE)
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
        initial_points(Ya, Da, todo, R.nu + 1.0, maxit, st, it)
        Y[todo] = Ya[todo, :n]
        status[todo] = st[todo]
        iters[todo] += it[todo]
        todo = todo & (st != OK)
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
    inside = np.all(zN[:, :, 0] > norms(zN[:, :, 1:]), axis=1)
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
    scale = np.maximum(np.max(np.abs(Z0), axis=(1, 2), initial=0.0), SQUEEZE_SCALE_FLOOR)
    ok = inside & np.isfinite(lo) & (lo < hi) & R.consistent
    lo = np.where(ok, lo, 0.0)
    hi = np.where(ok, hi, np.inf)
    step = np.maximum(np.abs(lo), scale)
    lam = np.where(np.isfinite(hi), np.minimum(lo + step, 0.5 * (lo + hi)), lo + step)
    Y = np.where(ok[:, None], lam[:, None] * yN, 0.0)
    return Y, ok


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
