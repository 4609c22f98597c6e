"""Cable interference: cable–cable distances in closed form, cable–body collisions with python-fcl.

Cables are straight segments from their attachment points (moved with the
platform) to their anchors, of diameter d. Two cables interfere when their
centre lines come closer than d; pairs that share an anchor or an attachment
point meet there by design and are not tested. A cable meets a body
(an obstacle) when the capsule of radius d/2 around its centre line does. It
meets the platform when its centre line, beyond ``exit_length`` from its
attachment point, enters the platform's shape (the cable wraps over an edge):
a cable of any diameter touches the platform beside its attachment point by
construction, so only its centre line can tell a cable leaving the platform
from one running across it.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from graspcli.tol import SHARED_CABLE_POINT_ATOL, SEGMENT_PARALLEL_RTOL
from graspcli.typed import ArrayLike, BoolArray, FloatArray, IntArray


def segment_distances(p0: ArrayLike, p1: ArrayLike, q0: ArrayLike, q1: ArrayLike) -> FloatArray:
    """Distances between segments [p0, p1] and [q0, q1], broadcast over leading axes [m].

    The closed form of the closest points of two segments (Lumelsky, "On fast
    computation of distance between line segments", Inf. Proc. Letters 21,
    1985; Ericson, *Real-Time Collision Detection*, 2005, §5.1.9): the
    unconstrained closest parameters of the two lines, clamped to [0, 1] in
    turn; parallel or degenerate segments take s = 0 and clamp t.

    Parameters
    ----------
    p0, p1, q0, q1 : (..., d) float
        Segment end points, d = 2 or 3 [m].
    """
    P0, P1, Q0, Q1 = (np.asarray(v, dtype=float) for v in (p0, p1, q0, q1))
    u, v, w = P1 - P0, Q1 - Q0, P0 - Q0
    a = np.einsum("...i,...i->...", u, u)
    b = np.einsum("...i,...i->...", u, v)
    c = np.einsum("...i,...i->...", v, v)
    d = np.einsum("...i,...i->...", u, w)
    e = np.einsum("...i,...i->...", v, w)
    tiny = np.finfo(float).tiny
    denom = a * c - b * b
    parallel = denom <= SEGMENT_PARALLEL_RTOL * np.maximum(a * c, tiny)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(parallel | (a <= tiny), 0.0, np.clip((b * e - c * d) / np.where(parallel, 1.0, denom), 0.0, 1.0))
        # t for that s, then clamp t and recompute s for the clamped t
        t = np.where(c <= tiny, 0.0, (b * s + e) / np.where(c <= tiny, 1.0, c))
        t_low, t_high = t < 0.0, t > 1.0
        t = np.clip(t, 0.0, 1.0)
        s_low = np.where(a <= tiny, 0.0, np.clip(-d / np.where(a <= tiny, 1.0, a), 0.0, 1.0))
        s_high = np.where(a <= tiny, 0.0, np.clip((b - d) / np.where(a <= tiny, 1.0, a), 0.0, 1.0))
    s = np.where(t_low, s_low, np.where(t_high, s_high, s))
    gap = (P0 + s[..., None] * u) - (Q0 + t[..., None] * v)
    return np.sqrt(np.einsum("...i,...i->...", gap, gap))


def cable_pairs(anchors: ArrayLike, attachments: ArrayLike) -> IntArray:
    """(P, 2) int: the pairs (i < j) of cables that share neither anchor nor attachment point."""
    A = np.asarray(anchors, dtype=float)
    a = np.asarray(attachments, dtype=float)
    k = A.shape[0]
    i, j = np.triu_indices(k, 1)
    shared = (np.linalg.norm(A[i] - A[j], axis=1) <= SHARED_CABLE_POINT_ATOL) | (
        np.linalg.norm(a[i] - a[j], axis=1) <= SHARED_CABLE_POINT_ATOL)
    return np.column_stack((i[~shared], j[~shared])).astype(np.int64)


@dataclass(frozen=True)
class CableClearance:
    """Cable–cable clearances of a scan.

    Attributes
    ----------
    clearance : (N,) float
        Smallest centre-line distance minus the cable diameter over the tested
        pairs [m] (+inf when no pair is tested); negative: the cables overlap.
    pair : (N, 2) int
        The pair at which it is attained (−1 when none).
    """

    clearance: FloatArray
    pair: IntArray


def cable_cable_clearance(anchors: ArrayLike, attach_world: ArrayLike, pairs: ArrayLike, diameter: float) -> CableClearance:
    """Cable–cable clearance at every pose.

    Parameters
    ----------
    anchors : (k, d) float — world frame [m]
    attach_world : (N, k, d) float — attachment points in the world at each pose [m]
    pairs : (P, 2) int — the pairs to test (:func:`cable_pairs`)
    diameter : float — cable diameter [m]
    """
    A = np.asarray(anchors, dtype=float)
    a = np.asarray(attach_world, dtype=float)
    pr = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    N = a.shape[0]
    if pr.shape[0] == 0:
        return CableClearance(np.full(N, np.inf), np.full((N, 2), -1, dtype=np.int64))
    i, j = pr[:, 0], pr[:, 1]
    dist = segment_distances(a[:, i], A[None, i], a[:, j], A[None, j])  # (N, P)
    at = np.argmin(dist, axis=1)
    return CableClearance(dist[np.arange(N), at] - float(diameter), pr[at])


def _frame_to(direction: FloatArray) -> FloatArray:
    """A rotation (3, 3) taking z to the unit ``direction`` (capsules lie along z in fcl)."""
    z = np.array([0.0, 0.0, 1.0])
    c = float(direction @ z)
    axis = np.cross(z, direction)
    s = float(np.linalg.norm(axis))
    if s <= SEGMENT_PARALLEL_RTOL:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    k = axis / s
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + s * K + (1.0 - c) * (K @ K)


@dataclass(frozen=True)
class Body:
    """A collision body: an fcl geometry at a pose of its own frame (world, or platform for the platform).

    Attributes
    ----------
    geometry : fcl.CollisionGeometry
    rotation : (3, 3) float
    translation : (3,) float [m]
    name : str
    """

    geometry: Any
    rotation: FloatArray
    translation: FloatArray
    name: str


def cable_body_hits(
    anchors: ArrayLike,
    attach_world: ArrayLike,
    positions: ArrayLike,
    rotations: ArrayLike,
    diameter: float,
    obstacles: Sequence[Body] = (),
    platform: Body | None = None,
    exit_length: float = 0.0,
) -> BoolArray:
    """(N, k, B) bool: cable i meets body b at pose n (bodies: the obstacles, then the platform).

    Parameters
    ----------
    anchors : (k, 3) float — world [m]
    attach_world : (N, k, 3) float — attachment points in the world at each pose [m]
    positions, rotations : (N, 3), (N, 3, 3) float — platform poses (they move ``platform``)
    diameter : float — cable diameter [m]
    obstacles : Body sequence — in the world frame
    platform : Body or None — in the platform frame
    exit_length : float — length of centre line beyond the attachment left out against the platform [m]
    """
    import fcl

    A = np.asarray(anchors, dtype=float)
    a = np.asarray(attach_world, dtype=float)
    N, k, _ = a.shape
    bodies = [fcl.CollisionObject(b.geometry, fcl.Transform(np.asarray(b.rotation, float), np.asarray(b.translation, float)))
              for b in obstacles]
    nb = len(bodies) + (platform is not None)
    out = np.zeros((N, k, nb), dtype=bool)
    if nb == 0:
        return out
    plat = fcl.CollisionObject(platform.geometry, fcl.Transform()) if platform is not None else None
    request = fcl.CollisionRequest()
    radius = 0.5 * float(diameter)
    P, Rs = np.asarray(positions, dtype=float), np.asarray(rotations, dtype=float)
    for n in range(N):
        if plat is not None:
            plat.setTransform(fcl.Transform(Rs[n] @ platform.rotation, P[n] + Rs[n] @ platform.translation))
        for i in range(k):
            vec = A[i] - a[n, i]
            L = float(np.linalg.norm(vec))
            if L <= 0.0:
                continue
            u = vec / L
            rot = _frame_to(u)
            cable = fcl.CollisionObject(fcl.Capsule(radius, L), fcl.Transform(rot, a[n, i] + 0.5 * L * u))
            for b, body in enumerate(bodies):
                out[n, i, b] = fcl.collide(cable, body, request, fcl.CollisionResult()) > 0
            if plat is not None:
                rest = L - exit_length
                if rest > 0.0:
                    start = a[n, i] + exit_length * u
                    part = fcl.CollisionObject(fcl.Capsule(0.0, rest), fcl.Transform(rot, start + 0.5 * rest * u))
                    out[n, i, -1] = fcl.collide(part, plat, request, fcl.CollisionResult()) > 0
    return out
