"""Inverse kinematics of a fingertip sphere: damped least squares within joint limits.

The task is the position of the fingertip sphere's centre (the sphere has no
preferred orientation): find θ with ``p(θ) = p*`` and ``lower ≤ θ ≤ upper``.
Each step is the damped-least-squares (Levenberg–Marquardt) step

.. math:: \\Delta\\theta = J^T (J J^T + \\lambda^2 I)^{-1} e, \\qquad e = p^* - p(\\theta)

(Wampler 1986; Nakamura & Hanafusa 1986) on the joints that are free to move:
a joint at a limit whose step would push it further out is frozen for that
step, and the new θ is clipped to the limits. λ adapts: halved after a step
that reduces ‖e‖, quadrupled (and the step retried) after one that does not.
Starts are the mid-range configuration and seeded draws inside the limits;
the best converged start (largest normalised joint-limit margin) wins.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspcli.hands.chain import Chain, JointType
from graspcli.hands.model import home_positions, mid_range
from graspcli.tol import IK_DAMPING, IK_DAMPING_FLOOR, IK_TOL
from graspcli.typed import ArrayLike, FloatArray, frozen

#: Where a joint has no limit, starting values are drawn from ±this [rad] or
#: ±this/10 [m]: one turn covers every revolute configuration.
_FREE_RANGE = np.pi


@dataclass(frozen=True)
class IKResult:
    """Outcome of :func:`reach`.

    Attributes
    ----------
    theta : (n,) float
        Best joint vector found, within the limits [rad or m].
    residual : float
        ‖p(θ) − p*‖ [m].
    converged : bool
        residual ≤ the tolerance asked for.
    iterations : int
        Steps taken, over all starts.
    starts : int
        Starts tried.
    """

    theta: FloatArray
    residual: float
    converged: bool
    iterations: int
    starts: int


def limit_margin(chain: Chain, theta: ArrayLike) -> FloatArray:
    """(n,) distance of each joint to its nearer position limit [rad or m] (inf when unlimited)."""
    th = np.asarray(theta, dtype=float)
    lim = chain.limits
    return np.minimum(th - lim[:, 0], lim[:, 1] - th)


def _normalised_margin(chain: Chain, theta: FloatArray) -> float:
    lim = chain.limits
    span = lim[:, 1] - lim[:, 0]
    m = limit_margin(chain, theta)
    finite = np.isfinite(span) & (span > 0)
    return float(np.min(m[finite] / span[finite])) if np.any(finite) else np.inf


def _starts(chain: Chain, count: int, seed: int, first: FloatArray | None) -> list[FloatArray]:
    lim = chain.limits.copy()
    free = np.array([_FREE_RANGE if j.kind is JointType.REVOLUTE else _FREE_RANGE / 10 for j in chain.joints])
    lo = np.where(np.isfinite(lim[:, 0]), lim[:, 0], np.where(np.isfinite(lim[:, 1]), lim[:, 1] - 2 * free, -free))
    hi = np.where(np.isfinite(lim[:, 1]), lim[:, 1], lo + 2 * free)
    out = [np.clip(first, chain.limits[:, 0], chain.limits[:, 1])] if first is not None else []
    out.append(home_positions(chain))
    rng = np.random.default_rng(seed)
    while len(out) < count:
        out.append(rng.uniform(lo, hi))
    return out[:count]


def _descend(chain: Chain, target: FloatArray, theta: FloatArray, tol: float, max_iter: int,
             damping: float) -> tuple[FloatArray, float, int]:
    return _descend_vector(lambda th: target - chain.forward(th)[:3, 3], chain.tip_jacobian, theta,
                           chain.limits[:, 0], chain.limits[:, 1], tol, max_iter, damping)


def _descend_vector(error, jacobian, x: FloatArray, lo: FloatArray, hi: FloatArray, tol: float,
                    max_iter: int, damping: float) -> tuple[FloatArray, float, int]:
    """Damped least squares within the box [lo, hi] on any residual ``error(x)`` [m] with Jacobian ``jacobian(x)``.

    Columns of joints at a limit that the step would push further are frozen;
    the damping λ halves after an accepted step (down to a floor) and grows ×4
    after a rejected one. Returns (x, ‖error(x)‖, iterations).
    """
    lam = damping
    err = error(x)
    res = float(np.linalg.norm(err))
    it = 0
    while it < max_iter and res > tol:
        it += 1
        J = jacobian(x)
        accepted = False
        for _ in range(12):  # λ grows ×4 per retry: 12 retries span 7 decades
            step = _dls_step(J, err, lam)
            frozen_cols = ((x <= lo) & (step < 0)) | ((x >= hi) & (step > 0))
            if np.any(frozen_cols):
                Jf = J.copy()
                Jf[:, frozen_cols] = 0.0
                step = _dls_step(Jf, err, lam)
            new = np.clip(x + step, lo, hi)
            new_err = error(new)
            new_res = float(np.linalg.norm(new_err))
            if new_res < res:
                x, err, res = new, new_err, new_res
                lam = max(lam / 2.0, damping * IK_DAMPING_FLOOR)
                accepted = True
                break
            lam *= 4.0
        if not accepted:
            break  # a local minimum of ‖e‖ within the limits
    return x, res, it


def _dls_step(J: FloatArray, err: FloatArray, lam: float) -> FloatArray:
    A = J @ J.T + (lam * lam) * np.eye(J.shape[0])
    return J.T @ np.linalg.solve(A, err)


def reach(
    chain: Chain,
    target: ArrayLike,
    *,
    start: ArrayLike | None = None,
    starts: int = 8,
    seed: int = 0,
    tol: float = IK_TOL,
    max_iter: int = 100,
    damping: float = IK_DAMPING,
) -> IKResult:
    """Joint values putting the fingertip sphere's centre at ``target`` (3,) [m], palm frame.

    Parameters
    ----------
    start : (n,) float, optional
        Tried first (clipped to the limits).
    starts : int
        Number of starts (the mid-range configuration, then seeded draws).
    seed : int
        Seed of the draws: the same call always gives the same answer.
    tol : float
        Convergence tolerance on the residual [m].
    damping : float
        Initial λ [m].
    """
    target = np.asarray(target, dtype=float)
    first = None if start is None else np.asarray(start, dtype=float)
    best: tuple | None = None
    total = 0
    tried = 0
    for th0 in _starts(chain, max(starts, 1), seed, first):
        tried += 1
        th, res, it = _descend(chain, target, th0.astype(float), tol, max_iter, damping)
        total += it
        conv = res <= tol
        key = (conv, _normalised_margin(chain, th) if conv else -res)
        if best is None or key > best[0]:
            best = (key, th, res, conv)
    _, th, res, conv = best
    return IKResult(frozen(th), float(res), bool(conv), total, tried)


@dataclass(frozen=True)
class CoupledIKResult:
    """Outcome of :func:`reach_coupled`.

    Attributes
    ----------
    actuated : (n_a,) float
        The hand's actuated joint values [rad or m] (``hand.actuated_names``
        order; joints the fingers do not use are left at their start value).
    thetas : dict of str to (n_f,) float
        Each solved finger's joint values, coupled joints derived.
    offset : float
        t, the palm's shift along ``free_axis`` [m] (0 without one).
    residuals : (k,) float
        ‖p_f(θ_f) + t·z − p*_f‖ per finger [m].
    converged : bool
        Every residual ≤ the tolerance.
    iterations, starts : int
    """

    actuated: FloatArray
    thetas: dict
    offset: float
    residuals: FloatArray
    converged: bool
    iterations: int
    starts: int


def reach_coupled(
    hand,
    fingers,
    targets,
    *,
    free_axis: ArrayLike | None = None,
    fixed: dict[str, float] | None = None,
    starts: int = 8,
    seed: int = 0,
    tol: float = IK_TOL,
    max_iter: int = 100,
    damping: float = IK_DAMPING,
) -> CoupledIKResult:
    """Put several fingers' sphere centres on their targets at once, over the hand's actuated joints.

    The fingers' joints are θ_f = E_f q + o_f (:meth:`Hand.coupling_map`), so
    coupled fingers (a mimic jaw) move together; with ``free_axis`` z (unit,
    palm frame) the palm may also slide by t along z, the targets (fixed to
    the object) then sitting at p*_f − t z in the palm frame. The residual

    .. math:: r(q, t) = [\\,p_f(E_f q + o_f) + t z - p^*_f\\,]_f

    has the Jacobian [J_f E_f, z] (J_f the tip Jacobian of finger f), and the
    same damped least squares as :func:`reach` runs on it with the actuated
    joints within :meth:`Hand.actuated_limits` (coupled joints' limits
    through the map) and t free.

    Parameters
    ----------
    hand : Hand
    fingers : sequence of Finger
    targets : sequence of (3,) float
        Sphere-centre targets, palm frame [m].
    fixed : {actuated joint: value}, optional
        Actuated joints held at given values (not solved).
    """
    names = hand.actuated_names
    maps = [hand.coupling_map(f) for f in fingers]
    used = np.zeros(len(names), dtype=bool)
    for E, _ in maps:
        used |= np.any(E != 0.0, axis=0)
    fixed = dict(fixed or {})
    free = np.array([u and n not in fixed for u, n in zip(used, names)], dtype=bool)
    lim = hand.actuated_limits()
    base = mid_range(lim)  # the mid-range where both limits are finite (no inf - inf for continuous joints)
    for n, v in fixed.items():
        base[names.index(n)] = float(v)
    targets = [np.asarray(t, dtype=float) for t in targets]
    z = None if free_axis is None else np.asarray(free_axis, dtype=float)
    nq = int(np.count_nonzero(free))
    nx = nq + (z is not None)

    def split(x: FloatArray) -> tuple[FloatArray, float]:
        q = base.copy()
        q[free] = x[:nq]
        return q, (float(x[nq]) if z is not None else 0.0)

    def thetas(q: FloatArray) -> list[FloatArray]:
        return [E @ q + o for E, o in maps]

    def error(x: FloatArray) -> FloatArray:
        q, t = split(x)
        shift = 0.0 if z is None else t * z
        return np.concatenate([p - shift - f.chain.forward(th)[:3, 3] for f, th, p in zip(fingers, thetas(q), targets)])

    def jacobian(x: FloatArray) -> FloatArray:
        q, _ = split(x)
        rows = []
        for f, th, (E, _) in zip(fingers, thetas(q), maps):
            Jf = f.chain.tip_and_jacobian(th)[1] @ E[:, free]
            rows.append(Jf if z is None else np.column_stack((Jf, z)))
        return np.vstack(rows) if rows else np.zeros((0, nx))

    lo = np.concatenate((lim[free, 0], [-np.inf] if z is not None else []))
    hi = np.concatenate((lim[free, 1], [np.inf] if z is not None else []))
    span = hi[:nq] - lo[:nq]
    rng = np.random.default_rng(seed)
    draw_lo = np.where(np.isfinite(lo[:nq]), lo[:nq], np.where(np.isfinite(hi[:nq]), hi[:nq] - 2 * _FREE_RANGE, -_FREE_RANGE))
    draw_hi = np.where(np.isfinite(hi[:nq]), hi[:nq], draw_lo + 2 * _FREE_RANGE)
    x0s = [np.concatenate((base[free], [0.0] if z is not None else []))]
    while len(x0s) < max(int(starts), 1):
        x0s.append(np.concatenate((rng.uniform(draw_lo, draw_hi), [0.0] if z is not None else [])))
    best = None
    total = 0
    for x0 in x0s:
        x, res, it = _descend_vector(error, jacobian, x0, lo, hi, tol, max_iter, damping)
        total += it
        e = error(x).reshape(-1, 3)
        per = np.linalg.norm(e, axis=1) if e.size else np.zeros(0)
        conv = bool(np.all(per <= tol))
        finite = np.isfinite(span) & (span > 0)
        margin = float(np.min(np.minimum(x[:nq] - lo[:nq], hi[:nq] - x[:nq])[finite] / span[finite])) if np.any(finite) else np.inf
        key = (conv, margin if conv else -res)
        if best is None or key > best[0]:
            best = (key, x, per, conv)
    _, x, per, conv = best
    q, t = split(x)
    ths = {f.name: frozen(th) for f, th in zip(fingers, thetas(q))}
    return CoupledIKResult(frozen(q), ths, t, frozen(per), conv, total, len(x0s))
