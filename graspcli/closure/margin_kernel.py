"""The closure margin programs of a stack of same-shape grasps, solved in the batched SOCP kernel.

The margin program of :func:`graspcli.closure.force_closure.margin_program`,

.. math:: t^* = \\max t \\;\\text{s.t.}\\; S G x = 0,\\; a^T x = k,\\; x_i − t\\,a_i ∈ FC_i,

has only equalities besides its cones, so it reduces exactly to the form of
:func:`graspcli.forces.solvers.batched.pd_socp_lanes`. With E = [S G; aᵀ]
((p + 1) × m, full row rank) and the complete QR Eᵀ = Q R, the solutions of
E x = (0, k) are x = x₀ + V w with V = Q[:, p+1:] (an orthonormal basis of
ker E) and x₀ = (k / R_pp) q_p (forward substitution with a right-hand side
that is zero but for its last entry); t stays free. In y = (w, t), of length
n = m − p, the program is

.. math:: \\min_y\\; c·y \\quad\\text{s.t.}\\quad Z_0 + N_L y ∈ L^4 \\times\\cdots,\\quad S_0 + N_R y ≥ 0,

c = −e_n, Z₀ = L z₀, N_L = L V_z (z = z₀ + V_z y, L the Lorentz rows of
:func:`graspcli.contact.margin_rows.margin_rows`; likewise the rows of
frictionless contacts). The kernel certifies its answer by weak duality (its
own dual iterate bounds f(y) − f*); ``x`` is x₀ + V w, which satisfies
E x = (0, k) to rounding whatever w is, so the closed-form check of
:func:`graspcli.closure.certificates.verify_internal_force` holds it to the
same standard as clarabel's.

R_pp is the distance of the axis a from the row space of S G. When it is
(relatively) zero, a·x = 0 for every internal force and the margin program
has no feasible point (nor has it when m ≤ p): such grasps are not solved
here (``status`` says so), and the separation program decides them.

Every batched operation here (QR, matmul) computes each grasp's numbers by
the same call on the same data whatever else is in the stack, and each lane
of the kernel does one problem's arithmetic: a grasp's answer does not depend
on the stack it is in. That is what lets :func:`solve_margins` take a stack in
sub-stacks whose dense arrays stay under :data:`DENSE_BUDGET`
(:func:`substack_size`), with the answers of one call, to the bit. Those
arrays grow with the cube of the contact count (the (nl, n, n) block of the
kernel's data, n ≈ 3k): a grasp whose own arrays exceed the budget is not
given to the kernel (``status`` OVER_BUDGET), and the closure driver solves
its margin program with clarabel, whose sparse factorisation grows with the
program's nonzeros (:func:`graspcli.closure.force_closure.force_closure_group`).
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from graspcli.contact.blocks import is_frictionless
from graspcli.contact.margin_rows import MarginRows, margin_rows
from graspcli.tol import CLOSURE_AXIS_RTOL, CLOSURE_KERNEL_RTOL, CLOSURE_MARGIN_TOL, GFO_MAXIT
from graspcli.typed import FloatArray
from graspcli.wrench.system import WrenchSystem

#: The kernel minimises MARGIN_OFFSET − t. Every feasible t is ≤ 1 (t ≤ min fn ≤
#: mean fn = 1), so the objective is ≥ 1 and its certified relative accuracy is an
#: absolute one in t; with f = −t a grasp on the edge of closure (t* → 0) could
#: never be certified.
MARGIN_OFFSET = 2.0

#: ``status`` of a solved margin program (the kernel certified its optimum).
SOLVED = 0
#: ``status`` of a grasp whose margin program has no feasible point (m ≤ p, or the axis a in the row
#: space of S G: then S Gᵀ v = a for some v, and v separates); not given to the kernel.
AXIS_IN_RANGE = -2
#: ``status`` of a grasp whose dense reduction alone (:func:`reduction_bytes`) exceeds :data:`DENSE_BUDGET`; not given
#: to the kernel (clarabel's program solves it, :func:`graspcli.closure.force_closure.force_closure_group`).
OVER_BUDGET = -3

#: Bytes the dense arrays of one reduction and kernel call (:func:`reduction_bytes`, summed over the stack) may take.
#: Their largest, the (B, nl, n, n) block of the kernel's data, is cubic in the contact count: 72 k³ bytes per grasp
#: of k point contacts (1.1 GiB at k = 256, 8.9 GiB at 512, 72 GiB at the spec's limit of 1024, tol.MAX_CONTACTS,
#: which failed with a MemoryError). Stacks are cut into sub-stacks under the budget, which changes no number (a
#: grasp's answer is its own, see the module docstring); a grasp over it on its own goes to clarabel. 256 MiB leaves
#: in the kernel every grasp of up to 153 point contacts (all of its fast solves: 1.1 s at 128 contacts, 12 s at 192,
#: 14 s at 256 and 4 min at 512 for the kernel, against 0.1–0.7 s for clarabel up to 1024), and keeps a unit's peak to a
#: small share of a small machine's memory with several workers side by side. Kept here, not in graspcli.tol: it is a
#: memory bound, no tolerance, and tol.py is a kernel source (editing it recompiles every kernel).
DENSE_BUDGET = 256 * 2**20


@dataclass(frozen=True)
class MarginSolutions:
    """The kernel's answers for B margin programs.

    Attributes
    ----------
    t : (B,) float
        The margin t* (meaningful where ``status`` is SOLVED) [mean normal force].
    x : (B, m) float
        The internal force of the optimum, G x = 0 and Σ fn = k to rounding.
    status : (B,) int
        SOLVED, AXIS_IN_RANGE, or the kernel's code (:mod:`graspcli.forces.lmi.status`).
    iterations : (B,) int
        Interior-point iterations.
    separating : (B, p) float
        Where ``status`` is SOLVED and t* ≤ CLOSURE_MARGIN_TOL: the separating direction u
        (λ-scaled, unnormalised) the kernel's dual point gives (:func:`separating_directions`);
        zero elsewhere.
    """

    t: FloatArray
    x: FloatArray
    status: np.ndarray
    iterations: np.ndarray
    separating: FloatArray


def reduction_bytes(system: WrenchSystem) -> int:
    """Bytes of the dense float arrays one grasp of ``system``'s shape takes in a closure decision's kernel call.

    With m the force coordinates, p the wrench dimension, n = m − p, nl the contacts with friction
    (Lorentz blocks) and nr the frictionless ones (rows): the SVD of the grasp map that precedes the call
    (:func:`graspcli.closure.force_closure.force_closure_group`, its m × m Vᵀ), the QR of Eᵀ
    (m² + 2 m (p + 1)), the kernel's data (Z0, NL, S0, NR and the Newton-only KL (nl n²), EL, LL, LR,
    band), the cone rows (4 nl + nr)(m + 1), the null-space map (m + 1) n, the dual point, and the
    kernel's working copy of a lane (NL, the n × n KKT matrix and its factor; at most one lane per
    grasp). O(k³) through KL, O(k²) for the rest.
    """
    m, p = system.m, system.p
    nr = sum(1 for c in system.contacts if is_frictionless(c))
    nl = len(system.contacts) - nr
    n = max(m - p, 1)
    floats = (m * m + p * (p + m + 1)  # the SVD of the grasp map
              + m * m + 2 * m * (p + 1) + m  # Q, R, Eᵀ, x₀
              + (m + 1) * (n + 1)  # Vz, z₀
              + (4 * nl + nr) * (m + 1)  # the cone rows
              + 4 * nl * (n + 1) + nr * (n + 1)  # Z0, NL, S0, NR
              + nl * (n * n + n + 4) + 2 * nr  # KL, EL, LL, LR, band
              + 4 * nl + nr + 2 * n  # the dual point, y and c
              + 4 * nl * n + 2 * n * n + 40 * (4 * nl + nr + n))  # the kernel's lane: NL, H, L and its vectors
    return 8 * floats


def substack_size(system: WrenchSystem) -> int:
    """How many grasps of ``system``'s shape one kernel call takes under :data:`DENSE_BUDGET`; 0 when not even one."""
    return int(DENSE_BUDGET // reduction_bytes(system))


def reduced_margins(systems: Sequence[WrenchSystem]):
    """(x₀ (B, m), V (B, m, n−1), kernel data tuple, solvable (B,) bool) of the margin programs of same-shape systems.

    The data tuple is ``pd_socp_lanes``'s DS: (Z0, NL, KL, EL, LL, S0, NR, LR, band),
    of which the SOCP reads Z0 (B, nl, 4), NL (B, nl, 4, n), S0 (B, nr), NR (B, nr, n);
    the Newton-only entries are empty. ``solvable`` is False (and the tuple None when no grasp
    is) where the margin program has no feasible point: m ≤ p, or the axis in the row space of S G.
    """
    return _reduce(systems)[:4]


def _reduce(systems: Sequence[WrenchSystem]):
    """:func:`reduced_margins`, and the complete QR (Q, R) of Eᵀ and the cone rows, which the dual's wrench needs."""
    s0 = systems[0]
    B, p, m, k = len(systems), s0.p, s0.m, s0.k
    if m <= p:  # rank S G = p leaves no internal force but 0, whose Σ fn is 0, not k
        return np.zeros((B, m)), np.zeros((B, m, 0)), None, np.zeros(B, dtype=bool), None, None, None
    Et = np.empty((B, m, p + 1))
    Et[:, :, :p] = np.array([s.torque_scaled_grasp_map for s in systems]).transpose(0, 2, 1)
    Et[:, :, p] = s0.axis
    Q, Rq = np.linalg.qr(Et, mode="complete")
    rpp = Rq[:, p, p]
    solvable = np.abs(rpp) > CLOSURE_AXIS_RTOL * np.sqrt(float(k))
    safe = np.where(solvable, rpp, 1.0)
    x0 = Q[:, :, p] * (float(k) / safe)[:, None]
    V = Q[:, :, p + 1 :]
    n = m - p
    Vz = np.zeros((B, m + 1, n))
    Vz[:, :m, : n - 1] = V
    Vz[:, m, n - 1] = 1.0
    z0 = np.zeros((B, m + 1, 1))
    z0[:, :m, 0] = x0
    rows = margin_rows([s.contacts for s in systems], s0.offsets, m)
    nl, nr = rows.lorentz.shape[1], rows.rows.shape[1]
    Z0 = np.ascontiguousarray((rows.lorentz @ z0[:, None])[..., 0])
    NL = np.ascontiguousarray(rows.lorentz @ Vz[:, None])
    S0 = np.ascontiguousarray((rows.rows @ z0)[..., 0])
    NR = np.ascontiguousarray(rows.rows @ Vz)
    D = (Z0, NL, np.zeros((B, nl, n, n)), np.zeros((B, nl, n)), np.zeros((B, nl, 4)),
         S0, NR, np.zeros((B, nr)), np.full((B, nr), np.inf))
    return x0, V, D, solvable, Q, Rq, rows


def separating_directions(Q: FloatArray, R: FloatArray, rows: MarginRows, duals: FloatArray) -> FloatArray:
    """The separating direction u (λ-scaled) of each margin program from the kernel's dual point.

    The dual multipliers ζ of the cones (``duals``: the kernel's Lorentz blocks, then rows; the
    kernel's scaling of y leaves them as they are) give the gradient g = Lᵀζ of the cone
    constraints on z = (x, t).
    Stationarity in x puts g's x-part in the row space of E = [S G; aᵀ]: g_x = Eᵀ(u, −s), so
    g_i = (S G_i)ᵀu − s a_i ∈ FC_i*, and stationarity in t gives Σ a_iᵀg_i = Σ ζ_i0 = 1. That is
    a feasible point, up to its scale, of the separation program
    (:func:`graspcli.closure.force_closure.separation_program`), and at the margin's optimum it
    lies on that program's optimal ray: the same direction, to the kernel's accuracy. Solved here
    in least squares through the QR of Eᵀ = Q R of :func:`reduced_margins`. By duality s = −t*/k,
    so Σ a_iᵀ(S G_i)ᵀu = 1 + s k = 1 − t* ≥ 1 for a grasp that is not force closure: u has the
    separation program's sign.

    Parameters
    ----------
    Q : (B, m, m) float
    R : (B, m, p + 1) float
    rows : MarginRows
        Of the B grasps (:func:`graspcli.contact.margin_rows.margin_rows`).
    duals : (B, 4 nl + nr) float
        The kernel's dual points (``ZD`` of :func:`graspcli.forces.solvers.batched.pd_socp_lanes`).

    Returns
    -------
    (B, p) float
        u, unnormalised.
    """
    B, nl = duals.shape[0], rows.lorentz.shape[1]
    m, p1 = R.shape[1], R.shape[2]
    zeta = duals[:, : 4 * nl].reshape(B, nl, 1, 4)
    g = (zeta @ rows.lorentz)[:, :, 0, :].sum(axis=1) + (duals[:, None, 4 * nl :] @ rows.rows)[:, 0, :]
    qg = (Q[:, :, :p1].transpose(0, 2, 1) @ g[:, :m, None])
    mu = np.linalg.solve(R[:, :p1, :], qg)[..., 0]
    return mu[:, : p1 - 1]


def solve_margins(systems: Sequence[WrenchSystem]) -> MarginSolutions:
    """t* and the optimal internal force of every system's margin program, in kernel calls of at most
    :func:`substack_size` grasps each (one call when the stack's dense arrays fit :data:`DENSE_BUDGET`).

    The answers are those of a single call, to the bit. Grasps whose own arrays exceed the budget get
    ``status`` OVER_BUDGET (t = 0, x = 0), and nothing is allocated for them.

    Parameters
    ----------
    systems : sequence of WrenchSystem, length B ≥ 1
        Full-rank grasps of one shape (planarity and contact models), none with
        a contact lacking margin rows (:func:`graspcli.contact.margin_rows.has_margin_rows`).
    """
    systems = list(systems)
    B, s0 = len(systems), systems[0]
    size = substack_size(s0)
    if size >= B:
        return _solve_stack(systems)
    if size == 0:
        return MarginSolutions(np.zeros(B), np.zeros((B, s0.m)), np.full(B, OVER_BUDGET, dtype=np.int64),
                               np.zeros(B, dtype=np.int64), np.zeros((B, s0.p)))
    parts = [_solve_stack(systems[i : i + size]) for i in range(0, B, size)]
    return MarginSolutions(*(np.concatenate([getattr(q, f) for q in parts]) for f in
                             ("t", "x", "status", "iterations", "separating")))


def _solve_stack(systems: Sequence[WrenchSystem]) -> MarginSolutions:
    """:func:`solve_margins` of a stack in one kernel call, whatever its size."""
    from graspcli.forces.solvers.batched import LANES, pd_socp_lanes

    x0, V, D, solvable, Q, Rq, rows = _reduce(systems)
    B, n = x0.shape[0], V.shape[2] + 1
    Y = np.zeros((B, n))
    c = np.zeros((B, n))
    c[:, n - 1] = -1.0  # max t
    status = np.full(B, AXIS_IN_RANGE, dtype=np.int64)
    iters = np.zeros(B, dtype=np.int64)
    info = np.zeros((B, 3))
    todo = solvable.copy()
    u = np.zeros((B, systems[0].p))
    if np.any(todo):
        ZD = np.zeros((B, 4 * D[0].shape[1] + D[5].shape[1]))
        pd_socp_lanes(Y, D, c, 0.0, np.full(B, MARGIN_OFFSET), CLOSURE_KERNEL_RTOL, GFO_MAXIT, todo, status, iters, info, LANES, ZD)
        # the grasps that are not force closure: their separating wrench from the same solve
        sep = np.flatnonzero((status == SOLVED) & (Y[:, n - 1] <= CLOSURE_MARGIN_TOL))
        if sep.size:
            u[sep] = separating_directions(Q[sep], Rq[sep], MarginRows(rows.lorentz[sep], rows.rows[sep]), ZD[sep])
    w = Y[:, : n - 1, None]
    x = x0 + (V @ w)[..., 0]
    return MarginSolutions(Y[:, n - 1].copy(), x, status, iters, u)


__all__ = ["AXIS_IN_RANGE", "DENSE_BUDGET", "MarginSolutions", "OVER_BUDGET", "SOLVED", "reduced_margins", "reduction_bytes",
           "separating_directions", "solve_margins", "substack_size"]
