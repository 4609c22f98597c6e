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

A posture set that does not vary (identical postures: every singular value of
the centred set at or below ``POSTURE_VARIATION_RTOL`` of the set's size) has
no principal axis: its variances are exactly 0, its components zero columns
(so every posture projects onto the mean) and :attr:`Synergies.varies` is
False, with the variance actually computed — rounding — kept in
:attr:`Synergies.spread` for the message that says so.

Measured postures may lie outside the hand's nominal joint limits; they are
used as given, and :func:`limit_violations` names them.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspcli.hands.chain import JointType
from graspcli.hands.model import Hand
from graspcli.tol import POSTURE_LIMIT_SLACK, POSTURE_VARIATION_RTOL
from graspcli.typed import ArrayLike, FloatArray, frozen

#: Postures named in full by :func:`limit_violations`' message (the rest are counted).
LIMIT_VIOLATIONS_SHOWN = 3


@dataclass(frozen=True)
class Synergies:
    """Principal components of a posture set.

    Attributes
    ----------
    mean : (n,) float
        c̄ [rad or m].
    components : (n, r) float
        Eigenpostures as orthonormal columns, by decreasing variance
        (r = min(N − 1, n)); zero columns when the set does not vary.
    variances : (r,) float
        Variance along each eigenposture [rad²]; exactly 0 when the set does not vary.
    samples : int
        N.
    spread : float
        Total variance of the centred set as computed, rounding included [rad²]
        (the sum of ``variances`` when the set varies).
    """

    mean: FloatArray
    components: FloatArray
    variances: FloatArray
    samples: int
    spread: float = 0.0

    @property
    def varies(self) -> bool:
        """Whether the postures vary at all (else there is no eigenposture, see the module docstring)."""
        return bool(np.any(self.variances > 0.0))

    @property
    def explained(self) -> FloatArray:
        """(r,) fraction of the total variance each eigenposture explains (zeros when the set does not vary)."""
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
    var = s[:r] ** 2 / (N - 1)
    spread = float(np.sum(s**2) / (N - 1))
    if not s[0] > POSTURE_VARIATION_RTOL * float(np.linalg.norm(C)):  # no variation: rounding has no direction
        return Synergies(frozen(mean), frozen(np.zeros((n, r))), frozen(np.zeros(r)), N, spread)
    E = Vt[:r].T.copy()
    for j in range(r):  # the sign convention of the module docstring
        if E[int(np.argmax(np.abs(E[:, j]))), j] < 0:
            E[:, j] = -E[:, j]
    return Synergies(frozen(mean), frozen(E), frozen(var), N, spread)


def no_variation_message(syn: Synergies) -> str:
    """The warning for a posture set that does not vary (``syn.varies`` False)."""
    return (f"synergies: the postures do not vary (variance {syn.spread:.3g} rad², {syn.samples} postures): "
            "there are no eigenpostures; every posture projects onto the mean")


def limit_violations(hand: Hand, postures: ArrayLike, posture_names: tuple[str, ...] | list[str] | None = None) -> list[str]:
    """Warnings (zero or one line) for postures outside ``hand``'s joint limits; the postures are used as given.

    Parameters
    ----------
    hand : Hand
    postures : (N, n) float
        One posture per row, in ``hand.joint_names`` order [rad or m].
    posture_names : N names, optional
        Default ``posture-1 …``.

    A joint is outside when it passes a limit by more than ``POSTURE_LIMIT_SLACK``.
    The line names the posture's row (1-based, in the set) and name and the first
    joint outside, for the first ``LIMIT_VIOLATIONS_SHOWN`` postures, and counts the rest.
    """
    C = np.atleast_2d(np.asarray(postures, dtype=float))
    joints = [j for f in hand.fingers for j in f.chain.joints]
    lo = np.array([j.lower for j in joints])
    hi = np.array([j.upper for j in joints])
    names = list(posture_names) if posture_names is not None else [f"posture-{i + 1}" for i in range(len(C))]
    out = (C < lo - POSTURE_LIMIT_SLACK) | (C > hi + POSTURE_LIMIT_SLACK)
    rows = [int(i) for i in np.flatnonzero(np.any(out, axis=1))]
    if not rows:
        return []
    parts = []
    for i in rows[:LIMIT_VIOLATIONS_SHOWN]:
        bad = [int(j) for j in np.flatnonzero(out[i])]
        j = bad[0]
        unit = "m" if joints[j].kind is JointType.PRISMATIC else "rad"
        more = f" (and {len(bad) - 1} other joint{'s' if len(bad) > 2 else ''})" if len(bad) > 1 else ""
        parts.append(f"row {i + 1} {names[i]!r}: {joints[j].name} = {C[i, j]:.6g} {unit} not in "
                     f"[{lo[j]:.6g}, {hi[j]:.6g}]{more}")
    rest = len(rows) - LIMIT_VIOLATIONS_SHOWN
    tail = f"; and {rest} more posture{'s' if rest > 1 else ''}" if rest > 0 else ""
    return [f"synergies: {len(rows)} of {len(C)} postures are outside the hand's joint limits (used as given): "
            + "; ".join(parts) + tail]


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
