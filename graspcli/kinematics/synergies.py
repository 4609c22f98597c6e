"""Postural synergies: principal components of hand postures (DEXMART; Santello et al. 1998).

From N postures of a hand with n joints (rows of ``C``, joint angles in the
hand's joint order), the mean posture ``c̄`` and the eigenpostures
``e_1, …, e_r`` — the principal axes of the centred postures, by SVD of
``C − 1c̄ᵀ = U Σ Eᵀ`` — with the variance each explains, ``σ_j²/(N − 1)``
[rad²]. A posture is approximated in the space of the first k synergies as

.. math:: \\hat c = \\bar c + E_k \\alpha,\\qquad \\alpha = E_k^T (c - \\bar c)

(the DEXMART slides' ``α = Ê⁺(c − c̄)``; E_k has orthonormal columns, so
Ê⁺ = E_kᵀ), and its fingertip error is how far each fingertip sphere's
centre moves between c and ĉ by forward kinematics.

Eigenpostures carry no sign of their own; each is signed so that its
largest entry is positive, which makes reports reproducible.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspcli.hands.model import Hand
from graspcli.typed import ArrayLike, FloatArray, frozen


@dataclass(frozen=True)
class Synergies:
    """Principal components of a posture set.

    Attributes
    ----------
    mean : (n,) float
        c̄ [rad or m].
    components : (n, r) float
        Eigenpostures as orthonormal columns, by decreasing variance
        (r = min(N − 1, n)).
    variances : (r,) float
        Variance along each eigenposture [rad²].
    samples : int
        N.
    """

    mean: FloatArray
    components: FloatArray
    variances: FloatArray
    samples: int

    @property
    def explained(self) -> FloatArray:
        """(r,) fraction of the total variance each eigenposture explains."""
        total = float(np.sum(self.variances))
        return self.variances / total if total > 0 else np.zeros_like(self.variances)

    @property
    def cumulative(self) -> FloatArray:
        """(r,) fraction explained by the first 1, 2, …, r eigenpostures."""
        return np.cumsum(self.explained)

    def coefficients(self, posture: ArrayLike, k: int) -> FloatArray:
        """α (k,) = E_kᵀ(c − c̄) of one posture (n,) or (N, k) of postures (N, n)."""
        E = self._basis(k)
        return (np.asarray(posture, dtype=float) - self.mean) @ E

    def reconstruct(self, coefficients: ArrayLike, k: int | None = None) -> FloatArray:
        """ĉ = c̄ + E_k α for α (k,) or (N, k)."""
        a = np.asarray(coefficients, dtype=float)
        return self.mean + a @ self._basis(a.shape[-1] if k is None else k).T

    def project(self, posture: ArrayLike, k: int) -> FloatArray:
        """The posture's approximation ĉ in the first k synergies."""
        return self.reconstruct(self.coefficients(posture, k), k)

    def _basis(self, k: int) -> FloatArray:
        if not 0 <= k <= self.components.shape[1]:
            raise ValueError(f"expected 0 <= k <= {self.components.shape[1]} synergies, got {k}")
        return self.components[:, :k]


def principal_synergies(postures: ArrayLike) -> Synergies:
    """Eigenpostures of ``postures`` (N, n), N ≥ 2 rows of joint values.

    Raises
    ------
    ValueError
        Fewer than two postures, or non-finite values.
    """
    C = np.asarray(postures, dtype=float)
    if C.ndim != 2 or C.shape[0] < 2:
        raise ValueError(f"expected at least two postures as rows of a (N, n) array, got shape {C.shape}")
    if not np.all(np.isfinite(C)):
        raise ValueError("postures must be finite numbers")
    N, n = C.shape
    mean = C.mean(axis=0)
    _, s, Vt = np.linalg.svd(C - mean, full_matrices=False)
    r = min(N - 1, n)  # centring removes one degree of freedom
    E = Vt[:r].T.copy()
    for j in range(r):  # the sign convention of the module docstring
        if E[int(np.argmax(np.abs(E[:, j]))), j] < 0:
            E[:, j] = -E[:, j]
    return Synergies(frozen(mean), frozen(E), frozen(s[:r] ** 2 / (N - 1)), N)


def fingertip_errors(hand: Hand, posture: ArrayLike, approximation: ArrayLike) -> FloatArray:
    """(f,) distance [m] each finger's fingertip centre moves from ``posture`` to ``approximation``.

    Both are (n,) joint vectors in ``hand.joint_names`` order.
    """
    q = np.asarray(posture, dtype=float)
    qh = np.asarray(approximation, dtype=float)
    out, o = [], 0
    for f in hand.fingers:
        n = f.chain.n
        p = f.chain.forward(q[o: o + n])[:3, 3]
        ph = f.chain.forward(qh[o: o + n])[:3, 3]
        out.append(float(np.linalg.norm(p - ph)))
        o += n
    return np.array(out)
