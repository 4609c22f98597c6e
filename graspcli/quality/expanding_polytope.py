"""Distance from the origin to the boundary of a convex set, by an expanding polytope.

The Ferrari–Canny ε of a grasp wrench space W (and every measure that is ε
after a linear change of coordinates) is

.. math:: \\varepsilon = \\min_{\\|u\\| = 1} h_W(u), \\qquad h_W(u) = \\max_{w \\in W} u \\cdot w,

when the origin is inside W. A full convex hull answers this by building
every facet (a 6-D hull of 32 wrenches has ~10³ of them). The expanding
polytope algorithm (EPA, van den Bergen 2001, the penetration-depth step of
GJK) builds only the facets near the origin:

1. an inner polytope Q ⊂ W with the origin inside: a simplex of points of W
   whose hull holds the origin (a non-negative least-squares solution of
   Σ c_j w_j = 0, Σ c_j = 1 picks affinely independent points);
2. take the facet of Q closest to the origin (distance d, outward normal n)
   and ask W for its support point s in direction n;
3. ``d ≤ ε ≤ h_W(n)`` always (Q ⊂ W, and n is a unit direction): stop when
   ``h_W(n) − d ≤ tol``; otherwise add s to Q, replace the facets s sees by
   the cone from s over their horizon, and repeat.

Only a support oracle ``u ↦ (h_W(u), s)`` is needed, so the same search
serves the linearised L1 wrench space (the hull of the primitive wrenches),
the L∞ one (a Minkowski sum, whose support is the sum of the contacts'
supports: its ~9ᵏ vertices are never listed) and the exact-cone wrench
space (closed-form supports of ellipses: there the bracket [d, h] is
refined until it is narrower than the tolerance asked for).
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from graspcli.typed import FloatArray
from graspcli.tol import ORIGIN_RTOL, FLAT_RTOL, VISIBLE_RTOL, CONVEX_RTOL

#: ``u ↦ (h(u), s(u))``: support value and a support point of the set.
Support = Callable[[FloatArray], tuple[float, FloatArray]]


#: Largest number of points in the inner polytope: ridge keys are packed
#: into int64 in base 4096 (5 vertex ids per ridge in 6-D), and no search
#: on the sets graspcli builds comes near it.
MAX_POINTS = 4096

#: The search stops after this many consecutive support points that could
#: not be added convexly: the facets left are those it cannot resolve.
MAX_FAILED_STEPS = 8

#: ... or after this many refused updates in all: each costs a pass over
#: every facet, and searches that meet this many are stuck on a degenerate
#: (symmetric) patch that more points only subdivide.
MAX_REFUSED_STEPS = 24


@dataclass(frozen=True)
class DistanceBracket:
    """Outcome of :func:`boundary_distance`.

    Attributes
    ----------
    lower : float
        Distance from the origin to the boundary of the inner polytope: a
        guaranteed lower bound on ε (0 when the origin is not inside).
    upper : float
        ``h(n)`` in the final direction: a guaranteed upper bound on ε.
    direction : (p,) float or None
        Unit outward normal of the closest facet (the weakest direction).
    points : int
        Vertices of the inner polytope at the end.
    converged : bool
        ``upper − lower ≤ tol`` was reached.
    """

    lower: float
    upper: float
    direction: FloatArray | None
    points: int
    converged: bool

    @property
    def gap(self) -> float:
        return self.upper - self.lower


def finite_support(points: FloatArray) -> Support:
    """The support oracle of conv(points), (N, p)."""
    pts = np.asarray(points, dtype=float)

    def support(u: FloatArray) -> tuple[float, FloatArray]:
        s = pts @ u
        j = int(s.argmax())
        return float(s[j]), pts[j]

    support.size = pts.shape[0]  # type: ignore[attr-defined]  # no search needs more vertices
    return support


def initial_simplex(seeds: FloatArray) -> FloatArray | None:
    """p + 1 affinely independent seed points whose hull holds the origin.

    Returns None when the origin is not in conv(seeds) or the seeds do not
    span the space (in both cases the origin is not an interior point).
    """
    from scipy.optimize import nnls

    seeds = np.asarray(seeds, dtype=float)
    n, p = seeds.shape
    scale = float(np.max(np.abs(seeds), initial=0.0))
    if n <= p or scale == 0.0:
        return None
    A = np.vstack((seeds.T, np.full((1, n), scale)))
    b = np.zeros(p + 1)
    b[-1] = scale
    try:
        c, residual = nnls(A, b)
    except RuntimeError:  # iteration limit: an ill-posed, degenerate set
        return None
    if residual > ORIGIN_RTOL * scale * np.sqrt(n):
        return None
    # NNLS keeps linearly independent columns (w_j; 1) in its passive set:
    # those points are affinely independent.
    chosen = [int(j) for j in np.flatnonzero(c > 0)]
    if not chosen:
        return None
    while len(chosen) < p + 1:
        base = seeds[chosen[0]]
        rel = seeds - base
        if len(chosen) > 1:
            Qb, _ = np.linalg.qr((seeds[chosen[1:]] - base).T)
            rel = rel - (rel @ Qb) @ Qb.T
        d = np.linalg.norm(rel, axis=1)
        j = int(np.argmax(d))
        if d[j] <= FLAT_RTOL * scale:
            return None
        chosen.append(j)
    return seeds[chosen].copy()


def _facet_planes(pts: FloatArray, ids: np.ndarray, centre: FloatArray) -> tuple[FloatArray, FloatArray] | None:
    """Unit outward normals (F, p) and origin offsets (F,) of simplicial facets.

    Solving (v_j − c)·y = 1 for the facet's p vertices gives y ∝ the outward
    normal for any c strictly inside; the offset from c is 1/‖y‖.
    """
    V = pts[ids] - centre  # (F, p, p)
    try:
        y = np.linalg.solve(V, np.ones(V.shape[:2] + (1,)))[..., 0]
    except np.linalg.LinAlgError:
        return None
    norm = np.linalg.norm(y, axis=1)
    if not np.all(np.isfinite(norm)) or np.any(norm == 0):
        return None
    normals = y / norm[:, None]
    return normals, 1.0 / norm + normals @ centre


def _pencil_planes(state, seen, rows, keys, s):
    """Planes of the new facets from the two old facets at each horizon ridge.

    Every hyperplane through a ridge is a combination of the planes of its
    two facets, A (seen) and B (not seen). With α = n_A·s − b_A > 0 and
    β = n_B·s − b_B ≤ 0, the plane (α n_B − β n_A)·x = α b_B − β b_A holds the
    ridge and s, and as a non-negative combination of the two half-spaces it
    faces outwards: no linear solve. None if a ridge's B is not found.
    """
    ids, normals, offsets, rkeys = state
    inv = np.flatnonzero(~seen)
    ikeys = rkeys[inv].ravel()
    order = np.argsort(ikeys)
    pos = np.searchsorted(ikeys[order], keys)
    if np.any(pos >= order.size):
        return None
    hit = order[pos]
    if np.any(ikeys[hit] != keys):
        return None
    b_rows = inv[hit // rkeys.shape[1]]
    nA, bA = normals[rows], offsets[rows]
    nB, bB = normals[b_rows], offsets[b_rows]
    alpha = nA @ s - bA
    beta = np.minimum(nB @ s - bB, 0.0)
    n = alpha[:, None] * nB - beta[:, None] * nA
    norm = np.sqrt(np.einsum("ij,ij->i", n, n))
    if np.any(norm <= 1e-300):
        return None
    return n / norm[:, None], (alpha * bB - beta * bA) / norm


def _add_point(pts, count, state, f, threshold, convex_tol, centre, drop, weights, pencil=True):
    """Replace the facets that ``pts[count]`` sees by the cone over their horizon.

    ``state`` is (ids (F, p) sorted vertex ids, normals (F, p), offsets (F,),
    ridge keys (F, p): the key of the ridge without column r). Returns the
    new state and the mask of old facets kept, or None when the update is
    not a convex polytope to within ``convex_tol`` (or is degenerate).
    """
    ids, normals, offsets, rkeys = state
    s = pts[count]
    p = pts.shape[1]
    seen = normals @ s - offsets > threshold
    seen[f] = True
    vis = np.flatnonzero(seen)
    keys = rkeys[vis].ravel()  # every ridge of every visible facet
    order = np.argsort(keys, kind="stable")
    k = keys[order]
    single = np.ones(k.size, dtype=bool)  # the horizon: ridges of exactly one visible facet
    dup = k[1:] == k[:-1]
    single[1:] &= ~dup
    single[:-1] &= ~dup
    where = order[single]  # k[single] are the horizon ridges' keys, in the same order
    if where.size == 0:
        return None
    rows, cols = vis[where // p], where % p
    horizon = ids[rows[:, None], drop[cols]]
    # count exceeds every id, so the rows stay sorted
    new_ids = np.concatenate((horizon, np.full((horizon.shape[0], 1), count, dtype=np.int64)), axis=1)
    planes = _pencil_planes(state, seen, rows, k[single], s) if pencil else None
    if planes is None:
        planes = _facet_planes(pts, new_ids, centre)
        if planes is None:
            return None
    new_normals, new_offsets = planes
    if float((new_normals @ pts[: count + 1].T - new_offsets[:, None]).max()) > convex_tol:
        return None
    keep = ~seen
    new_keys = new_ids[:, drop] @ weights
    return (
        np.concatenate((ids[keep], new_ids)),
        np.concatenate((normals[keep], new_normals)),
        np.concatenate((offsets[keep], new_offsets)),
        np.concatenate((rkeys[keep], new_keys)),
    ), keep


def boundary_distance(
    support: Support,
    seeds: FloatArray,
    *,
    tol: float,
    max_points: int = MAX_POINTS,
    visible_rtol: float = VISIBLE_RTOL,
    convex_tol: float | None = None,
    pencil: bool = False,
) -> DistanceBracket:
    """Bracket the distance from the origin to the boundary of a convex set.

    Parameters
    ----------
    support : Support
        Support oracle of the set W.
    seeds : (N, p) float
        Points of W. The answer is 0 (exactly) when the origin is not in the
        interior of conv(seeds): callers pass seeds whose hull is W itself,
        or holds the origin whenever W does.
    tol : float
        Stop when ``upper − lower ≤ tol`` (same units as the points).
    max_points : int
        Give up refining (``converged=False``) beyond this many vertices.
    visible_rtol : float
        Visibility tolerance relative to the points' scale (see
        :data:`VISIBLE_RTOL`); curved sets with flat pieces want a larger one.
    convex_tol : float, optional
        How far (absolute) a vertex may lie outside a new facet before the
        step is refused; default ten visibility tolerances or
        :data:`CONVEX_RTOL` of the scale, whichever is larger. The lower end
        of the bracket is certified to within this much.
    pencil : bool
        Take new facets' planes from the two old planes at their ridge
        (:func:`_pencil_planes`) rather than solving for the plane through
        their vertices: more accurate on the slivers of curved sets, a little
        slower on polytopes. Either way the other is the first fallback.

    Every step is checked: the new facets must leave every vertex of the
    inner polytope on their inner side (to ``convex_tol``). A step that fails
    — a degenerate configuration the simplicial update cannot represent — is
    retried (the other plane computation, then nearly coplanar facets counted
    as seen, then the plain sign) and otherwise not taken: that facet is set
    aside and the search goes on with the next closest, stopping after
    :data:`MAX_FAILED_STEPS` refusals in a row or :data:`MAX_REFUSED_STEPS`
    in all (``converged=False``). ``lower`` is always the inner polytope's
    certified distance and ``upper`` the smallest support value met, so the
    bracket holds ε whether or not it converged.
    """
    seeds = np.asarray(seeds, dtype=float)
    p = seeds.shape[1]
    simplex = initial_simplex(seeds)
    if simplex is None:
        return DistanceBracket(0.0, 0.0, None, 0, True)
    scale = float(np.max(np.abs(seeds)))
    visible_tol = visible_rtol * scale
    if convex_tol is None:
        convex_tol = max(10.0 * visible_tol, CONVEX_RTOL * scale)
    max_points = min(int(max_points), MAX_POINTS, getattr(support, "size", MAX_POINTS) + p + 1)
    pts = np.zeros((max_points + 1, p))
    pts[: p + 1] = simplex
    count = p + 1
    centre = simplex.mean(axis=0)
    ids = np.array([[j for j in range(p + 1) if j != r] for r in range(p + 1)], dtype=np.int64)
    planes = _facet_planes(pts, ids, centre)
    if planes is None:
        return DistanceBracket(0.0, 0.0, None, count, False)
    normals, offsets = planes
    drop = np.array([[c for c in range(p) if c != r] for r in range(p)], dtype=np.int64)  # ridge columns
    weights = 4096 ** np.arange(p - 1, dtype=np.int64)
    state = (ids, normals, offsets, ids[:, drop] @ weights)
    best_upper, best_dir = np.inf, None
    stuck = np.zeros(offsets.size, dtype=bool)  # facets whose support point could not be added
    failures = refused = 0  # consecutive and total refused updates
    while True:
        lower = max(float(offsets.min()), 0.0)
        if best_upper - lower <= tol:
            return DistanceBracket(lower, max(best_upper, lower), best_dir, count, True)
        if count >= max_points:
            break
        masked = np.where(stuck, np.inf, offsets)
        f = int(np.argmin(masked))
        if masked[f] == np.inf:
            break
        if failures >= MAX_FAILED_STEPS or refused >= MAX_REFUSED_STEPS:
            break
        n = normals[f]
        h, s = support(n)
        if h < best_upper:
            best_upper, best_dir = float(h), n.copy()
        if h - offsets[f] <= tol:
            # f lies on W's boundary (to tol): ε ≤ its offset, and if it is the
            # closest facet the bracket has closed above
            stuck[f] = True
            continue
        pts[count] = s
        step = None
        # Points nearly coplanar with facets are the hard case: try the other
        # way to the planes, then treating them as seen, then the plain sign.
        for threshold, use_pencil in ((visible_tol, pencil), (visible_tol, not pencil), (-visible_tol, False), (0.0, False)):
            step = _add_point(pts, count, state, f, threshold, convex_tol, centre, drop, weights, use_pencil)
            if step is not None:
                break
        if step is None:
            stuck[f] = True  # leave it; other facets' points may still clear it away
            failures += 1
            refused += 1
            continue
        failures = 0
        state, keep = step
        ids, normals, offsets, _ = state
        stuck = np.concatenate((stuck[keep], np.zeros(offsets.size - int(keep.sum()), dtype=bool)))
        count += 1
    return DistanceBracket(max(float(offsets.min()), 0.0), best_upper, best_dir, count, False)
