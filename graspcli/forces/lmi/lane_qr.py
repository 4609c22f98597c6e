"""Compiled Householder QR of Gᵀ over a batch in SIMD lanes: the elimination of G x = −w_ext.

x = x₀ + V y with V an orthonormal basis of ker G (MLS §5.6, "elimination of
linear constraints"), for every problem of a stacked batch at once.
"""
from __future__ import annotations

import math

import numpy as np

from graspcli.kernel_cache import njit

_INF = math.inf

#: Problems the lane kernels (:func:`eliminate_equality`, the batched SOCP
#: kernel) process side by side: the problem index is the innermost,
#: contiguous axis of their work arrays, so the compiler emits SIMD code.
#: 32 was the fastest of 4, 8, 16, 32, 64, 128 in benchmarks/gfo.py.
LANES = 32


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def eliminate_equality(G, tgt, X0, V, ratio):
    """For every b: x₀ = G⁺t and an orthonormal basis V of ker G, by Householder QR of Gᵀ.

    Gᵀ = [Q₁ Q₂] [R; 0] gives x₀ = Q₁ R⁻ᵀ t (in range Gᵀ, so least-norm) and
    V = Q₂. ``ratio[b]`` = min |R_jj| / max |R_jj|: callers treat small
    ratios (rank deficiency, which unpivoted QR does not resolve reliably)
    with an SVD instead. LANES problems at a time, in SIMD lanes.
    """
    B, p, m = G.shape
    W = max(1, min(LANES, B))
    A = np.empty((m, p, W))
    Q = np.empty((m, m, W))
    w = np.empty((m, W))
    u = np.empty((p, W))
    acc = np.empty(W)
    wn = np.empty(W)
    for start in range(0, B, W):
        cnt = min(W, B - start)
        for q in range(W):
            b = start + min(q, cnt - 1)  # idle lanes repeat the last problem
            for i in range(m):
                for j in range(p):
                    A[i, j, q] = G[b, j, i]
        for i in range(m):
            for j in range(m):
                for q in range(W):
                    Q[i, j, q] = 0.0
            for q in range(W):
                Q[i, i, q] = 1.0
        for j in range(p):
            for q in range(W):
                acc[q] = 0.0
            for i in range(j, m):
                for q in range(W):
                    acc[q] += A[i, j, q] * A[i, j, q]
            for i in range(m):
                for q in range(W):
                    w[i, q] = A[i, j, q] if i >= j else 0.0
            for q in range(W):
                nrm = math.sqrt(acc[q])
                w[j, q] -= -nrm if A[j, j, q] >= 0.0 else nrm
                wn[q] = 0.0
            for i in range(j, m):
                for q in range(W):
                    wn[q] += w[i, q] * w[i, q]
            for q in range(W):
                wn[q] = 2.0 / wn[q] if wn[q] > 0.0 else 0.0  # a zero reflector is the identity
            for k in range(j, p):  # A ← (I − 2wwᵀ/wᵀw) A
                for q in range(W):
                    acc[q] = 0.0
                for i in range(j, m):
                    for q in range(W):
                        acc[q] += w[i, q] * A[i, k, q]
                for i in range(j, m):
                    for q in range(W):
                        A[i, k, q] -= acc[q] * wn[q] * w[i, q]
            for r in range(m):  # Q ← Q (I − 2wwᵀ/wᵀw)
                for q in range(W):
                    acc[q] = 0.0
                for i in range(j, m):
                    for q in range(W):
                        acc[q] += Q[r, i, q] * w[i, q]
                for i in range(j, m):
                    for q in range(W):
                        Q[r, i, q] -= acc[q] * wn[q] * w[i, q]
        for q in range(cnt):
            b = start + q
            rmax = 0.0
            rmin = _INF
            for j in range(p):
                rmax = max(rmax, abs(A[j, j, q]))
                rmin = min(rmin, abs(A[j, j, q]))
            ratio[b] = rmin / rmax if rmax > 0.0 else 0.0
            for j in range(p):  # u = R⁻ᵀ t (forward substitution with Rᵀ)
                a = tgt[b, j]
                for k in range(j):
                    a -= A[k, j, q] * u[k, q]
                u[j, q] = a / A[j, j, q] if A[j, j, q] != 0.0 else 0.0
            for i in range(m):
                a = 0.0
                for j in range(p):
                    a += Q[i, j, q] * u[j, q]
                X0[b, i] = a
                for k in range(m - p):
                    V[b, i, k] = Q[i, p + k, q]
