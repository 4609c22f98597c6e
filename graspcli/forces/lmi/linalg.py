"""Compiled dense linear algebra of the LMI kernels: Cholesky, its solves, the reduced blocks.

:func:`assemble` turns every program's LMI model (TL, AR, BR, LL) and its
equality elimination x = x₀ + V y into the kernels' data tuple ``D`` (see
:mod:`graspcli.forces.lmi.barrier` for its layout); :func:`problem` takes
problem b out of a stacked tuple. numba compiles these on first use and
caches the machine code on disk.
"""
from __future__ import annotations

import math

from graspcli.kernel_cache import njit
from graspcli.tol import HESSIAN_SHIFT_MAX, HESSIAN_SHIFT_MIN


@njit(cache=True, error_model="numpy", inline="always")
def cholesky(H, L):
    """Lower Cholesky factor of H into L; False when H is not numerically positive definite."""
    n = H.shape[0]
    for j in range(n):
        acc = H[j, j]
        for k in range(j):
            acc -= L[j, k] * L[j, k]
        if not acc > 1e-300:
            return False
        ljj = math.sqrt(acc)
        L[j, j] = ljj
        for i in range(j + 1, n):
            acc = H[i, j]
            for k in range(j):
                acc -= L[i, k] * L[j, k]
            L[i, j] = acc / ljj
        for i in range(j):
            L[i, j] = 0.0
    return True


@njit(cache=True, error_model="numpy")
def safe_cholesky(H, L):
    """:func:`cholesky`, retried on H + δI (δ from HESSIAN_SHIFT_MIN up to HESSIAN_SHIFT_MAX of max diag H).

    The Hessians of log det near the cone boundaries reach condition numbers
    of 1e18, where the plain factorisation can meet a non-positive pivot; a
    tiny shift keeps the Newton direction a descent direction. H is modified
    in place. False when even the largest shift fails (H is then not
    positive semidefinite).
    """
    if cholesky(H, L):
        return True
    n = H.shape[0]
    hmax = 0.0
    for i in range(n):
        hmax = max(hmax, abs(H[i, i]))
    shift = HESSIAN_SHIFT_MIN * hmax
    applied = 0.0
    while shift <= HESSIAN_SHIFT_MAX * hmax:
        for i in range(n):
            H[i, i] += shift - applied
        applied = shift
        if cholesky(H, L):
            return True
        shift *= 10.0
    return False


@njit(cache=True, error_model="numpy", inline="always")
def chol_solve(L, b, x):
    """x = (L Lᵀ)⁻¹ b."""
    n = b.shape[0]
    for i in range(n):
        acc = b[i]
        for k in range(i):
            acc -= L[i, k] * x[k]
        x[i] = acc / L[i, i]
    for i in range(n - 1, -1, -1):
        acc = x[i]
        for k in range(i + 1, n):
            acc -= L[k, i] * x[k]
        x[i] = acc / L[i, i]


@njit(cache=True, error_model="numpy", inline="always")
def problem(DS, b):
    """The data tuple D of problem b of a stacked batch DS."""
    return (DS[0][b], DS[1][b], DS[2][b], DS[3][b], DS[4][b], DS[5][b], DS[6][b], DS[7][b], DS[8][b])


@njit(cache=True, error_model="numpy")
def assemble(TL, AR, BR, LL, X0, V, Z0, NL, KL, EL, S0, NR):
    """The reduced blocks of every problem: Z0 = TL x₀, NL = TL V, KL = NLᵀJNL, EL = NLᵀℓ,
    S0 = BR − AR x₀, NR = −AR V (TL is sparse, one entry per z coordinate; zeros are skipped)."""
    B, nl, _, m = TL.shape
    nr = AR.shape[1]
    n = V.shape[2]
    for b in range(B):
        for k in range(nl):
            for a in range(4):
                z = 0.0
                for i in range(n):
                    NL[b, k, a, i] = 0.0
                for j in range(m):
                    t = TL[b, k, a, j]
                    if t != 0.0:
                        z += t * X0[b, j]
                        for i in range(n):
                            NL[b, k, a, i] += t * V[b, j, i]
                Z0[b, k, a] = z
            for i in range(n):
                EL[b, k, i] = NL[b, k, 0, i] * LL[b, k, 0] + NL[b, k, 1, i] * LL[b, k, 1] + NL[b, k, 2, i] * LL[b, k, 2] + NL[b, k, 3, i] * LL[b, k, 3]
                for j in range(i, n):
                    v = NL[b, k, 0, i] * NL[b, k, 0, j] - NL[b, k, 1, i] * NL[b, k, 1, j] - NL[b, k, 2, i] * NL[b, k, 2, j] - NL[b, k, 3, i] * NL[b, k, 3, j]
                    KL[b, k, i, j] = v
                    KL[b, k, j, i] = v
        for r in range(nr):
            s = BR[b, r]
            for i in range(n):
                NR[b, r, i] = 0.0
            for j in range(m):
                t = AR[b, r, j]
                if t != 0.0:
                    s -= t * X0[b, j]
                    for i in range(n):
                        NR[b, r, i] -= t * V[b, j, i]
            S0[b, r] = s


@njit(cache=True, error_model="numpy", inline="always")
def chol_solve_lanes(L, b, x, acc):
    """x = (L Lᵀ)⁻¹ b in every lane: :func:`chol_solve` with the problem index as the last, contiguous axis.

    L (n, n, W), b and x (n, W), acc (W,) work. Inlined into its callers, so a
    caller's fastmath flags (the batched SOCP kernel's contraction) apply to it
    and a caller without them gets :func:`chol_solve`'s arithmetic per lane.
    """
    n, W = b.shape
    for i in range(n):
        for p in range(W):
            acc[p] = b[i, p]
        for k in range(i):
            for p in range(W):
                acc[p] -= L[i, k, p] * x[k, p]
        for p in range(W):
            x[i, p] = acc[p] / L[i, i, p]
    for i in range(n - 1, -1, -1):
        for p in range(W):
            acc[p] = x[i, p]
        for k in range(i + 1, n):
            for p in range(W):
                acc[p] -= L[k, i, p] * x[k, p]
        for p in range(W):
            x[i, p] = acc[p] / L[i, i, p]
