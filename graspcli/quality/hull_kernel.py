"""Compiled expanding-polytope and convex-hull kernels for finite wrench sets.

The arithmetic of :func:`graspcli.quality.expanding_polytope.boundary_distance`
on a finite support (the linearised L1 set, the hull of primitive wrenches, and
the L∞ set, a Minkowski sum of per-contact hulls), and a beneath–beyond hull
of a point set for its volume, compiled with numba. The Python search spends
~95 % of its time in per-call numpy overhead on arrays of a few hundred
entries; here one grasp's search is a few µs of arithmetic.

Both kernels keep a simplicial inner polytope as (F, p) sorted vertex ids,
unit outward normals and offsets; ridges are the p − 1 ids left when one is
dropped, packed base 4096 into an int64 key (:data:`KEY_BASE`), and the
horizon of a new point is the set of ridges of exactly one visible facet.
Facet planes are solved through a point strictly inside, (v_j − c)·y = 1,
by Gaussian elimination with partial pivoting. Every update is checked: the
new facets must leave every vertex on their inner side to ``convex_tol``;
an update that fails is retried with nearly coplanar facets counted as seen,
then with the plain sign, and is otherwise refused (the facet is set aside),
as in the Python search. The kernels are imported on first use (numba
compiles or loads them then). The entry points that can run for minutes
(the searches, the hull volume) release the GIL, so that a stop signal the
main thread cannot take while in them still ends a run in time
(:mod:`graspcli.cli.stopguard`).
"""
from __future__ import annotations

import numpy as np

from graspcli.kernel_cache import njit
from graspcli.tol import NNLS_TOL_FACTOR

EPS = float(np.finfo(float).eps)  # 2.22e-16, the unit roundoff's double

#: Base of the packed ridge keys: vertex ids stay below it (the searches are
#: capped well below; a 6-D ridge has 5 ids, 4096⁵ < 2⁶³).
KEY_BASE = 4096

#: The search stops after this many consecutive refused updates, or this
#: many in all (the Python search's MAX_FAILED_STEPS, MAX_REFUSED_STEPS).
MAX_FAILED = 8
MAX_REFUSED = 24


@njit(cache=True)
def _plane(pts, ids, centre, out_n):
    """Unit outward normal (into out_n) and offset of the facet through pts[ids]; nan if singular."""
    p = ids.size
    A = np.empty((p, p + 1))
    for r in range(p):
        for c in range(p):
            A[r, c] = pts[ids[r], c] - centre[c]
        A[r, p] = 1.0
    for c in range(p):  # elimination with partial pivoting
        piv = c
        big = abs(A[c, c])
        for r in range(c + 1, p):
            if abs(A[r, c]) > big:
                big = abs(A[r, c])
                piv = r
        if big == 0.0:
            return np.nan
        if piv != c:
            for j in range(c, p + 1):
                tmp = A[c, j]
                A[c, j] = A[piv, j]
                A[piv, j] = tmp
        for r in range(c + 1, p):
            f = A[r, c] / A[c, c]
            if f != 0.0:
                for j in range(c, p + 1):
                    A[r, j] -= f * A[c, j]
    norm2 = 0.0
    for c in range(p - 1, -1, -1):
        s = A[c, p]
        for j in range(c + 1, p):
            s -= A[c, j] * out_n[j]
        out_n[c] = s / A[c, c]
        norm2 += out_n[c] * out_n[c]
    norm = np.sqrt(norm2)
    if not (norm > 0.0) or not np.isfinite(norm):
        return np.nan
    off = 1.0 / norm
    for c in range(p):
        out_n[c] /= norm
        off += out_n[c] * centre[c]
    return off


@njit(cache=True)
def _ridge_key(ids_row, drop):
    key = 0
    w = 1
    for j in range(ids_row.size):
        if j != drop:
            key += ids_row[j] * w
            w *= KEY_BASE
    return key


@njit(cache=True)
def _add_point(pts, count, ids, normals, offsets, F, f, threshold, convex_tol, centre):
    """Facets after adding pts[count]: (ids, normals, offsets, F, seen mask, sources) or F = -1 when refused.

    The facets kept (not seen) come first, in their order, then one new facet per horizon ridge;
    ``sources`` holds, per new facet, the seen facet and the column it replaced (row * p + column).
    """
    p = pts.shape[1]
    s = pts[count]
    seen = np.zeros(F, dtype=np.bool_)
    nvis = 0
    for i in range(F):
        d = -offsets[i]
        for c in range(p):
            d += normals[i, c] * s[c]
        if d > threshold or i == f:
            seen[i] = True
            nvis += 1
    keys = np.empty(nvis * p, dtype=np.int64)
    src = np.empty(nvis * p, dtype=np.int64)  # facet * p + dropped column
    t = 0
    for i in range(F):
        if seen[i]:
            for r in range(p):
                keys[t] = _ridge_key(ids[i], r)
                src[t] = i * p + r
                t += 1
    order = np.argsort(keys)
    nh = 0
    horizon = np.empty(keys.size, dtype=np.int64)
    for j in range(keys.size):
        kj = keys[order[j]]
        if (j > 0 and keys[order[j - 1]] == kj) or (j + 1 < keys.size and keys[order[j + 1]] == kj):
            continue
        horizon[nh] = src[order[j]]
        nh += 1
    if nh == 0:
        return ids, normals, offsets, -1, seen, horizon[:0]
    new_ids = np.empty((nh, p), dtype=np.int64)
    new_n = np.empty((nh, p))
    new_off = np.empty(nh)
    for h in range(nh):
        row, col = horizon[h] // p, horizon[h] % p
        t = 0
        for j in range(p):
            if j != col:
                new_ids[h, t] = ids[row, j]
                t += 1
        new_ids[h, p - 1] = count  # count exceeds every id: the row stays sorted
        off = _plane(pts, new_ids[h], centre, new_n[h])
        if np.isnan(off):
            return ids, normals, offsets, -1, seen, horizon[:0]
        new_off[h] = off
    worst = -np.inf
    for h in range(nh):
        for v in range(count + 1):
            d = -new_off[h]
            for c in range(p):
                d += new_n[h, c] * pts[v, c]
            if d > worst:
                worst = d
    if worst > convex_tol:
        return ids, normals, offsets, -1, seen, horizon[:0]
    G = F - nvis + nh
    out_ids = np.empty((G, p), dtype=np.int64)
    out_n = np.empty((G, p))
    out_off = np.empty(G)
    t = 0
    for i in range(F):
        if not seen[i]:
            out_ids[t] = ids[i]
            out_n[t] = normals[i]
            out_off[t] = offsets[i]
            t += 1
    for h in range(nh):
        out_ids[t] = new_ids[h]
        out_n[t] = new_n[h]
        out_off[t] = new_off[h]
        t += 1
    return out_ids, out_n, out_off, G, seen, horizon[:nh]


@njit(cache=True)
def _initial_facets(pts, p, centre):
    ids = np.empty((p + 1, p), dtype=np.int64)
    for r in range(p + 1):
        t = 0
        for j in range(p + 1):
            if j != r:
                ids[r, t] = j
                t += 1
    normals = np.empty((p + 1, p))
    offsets = np.empty(p + 1)
    for r in range(p + 1):
        offsets[r] = _plane(pts, ids[r], centre, normals[r])
    return ids, normals, offsets


@njit(cache=True)
def _support(W, bounds, minkowski, u, point):
    """h(u) of conv(W) (minkowski False) or of ⊕_b conv({0} ∪ W[bounds[b]:bounds[b+1]]); point into ``point``."""
    p = W.shape[1]
    if not minkowski:
        best, jb = -np.inf, 0
        for j in range(W.shape[0]):
            s = 0.0
            for c in range(p):
                s += W[j, c] * u[c]
            if s > best:
                best, jb = s, j
        for c in range(p):
            point[c] = W[jb, c]
        return best
    total = 0.0
    for c in range(p):
        point[c] = 0.0
    for b in range(bounds.size - 1):
        best, jb = -np.inf, bounds[b]
        for j in range(bounds[b], bounds[b + 1]):
            s = 0.0
            for c in range(p):
                s += W[j, c] * u[c]
            if s > best:
                best, jb = s, j
        if best > 0.0:  # else the contact's best is to push nothing (the 0 vertex)
            total += best
            for c in range(p):
                point[c] += W[jb, c]
    return total


@njit(cache=True, nogil=True)
def boundary_distance(W, bounds, minkowski, simplex, tol, visible_tol, convex_tol, max_points):
    """The expanding-polytope bracket of the finite set's boundary distance.

    Parameters
    ----------
    W : (N, p) float
        Points (the primitive wrenches); with ``minkowski`` the set is
        ⊕_b conv({0} ∪ W[bounds[b]:bounds[b+1]]), else conv(W).
    simplex : (p + 1, p) float
        Affinely independent points of the set whose hull holds the origin.
    tol, visible_tol, convex_tol : float
        As in :func:`graspcli.quality.expanding_polytope.boundary_distance`.

    Returns
    -------
    (lower, upper, points, converged) : (float, float, int, bool)
    """
    p = W.shape[1]
    pts = np.zeros((max_points + 1, p))
    pts[: p + 1] = simplex
    count = p + 1
    centre = np.zeros(p)
    for j in range(p + 1):
        for c in range(p):
            centre[c] += simplex[j, c]
    for c in range(p):
        centre[c] /= p + 1
    ids, normals, offsets = _initial_facets(pts, p, centre)
    F = p + 1
    for i in range(F):
        if np.isnan(offsets[i]):
            return 0.0, 0.0, count, False
    stuck = np.zeros(F, dtype=np.bool_)
    best_upper = np.inf
    failures = 0
    refused = 0
    s = np.empty(p)
    while True:
        lower = np.inf
        for i in range(F):
            if offsets[i] < lower:
                lower = offsets[i]
        lower = max(lower, 0.0)
        if best_upper - lower <= tol:
            return lower, max(best_upper, lower), count, True
        if count >= max_points:
            break
        f, fv = -1, np.inf
        for i in range(F):
            if not stuck[i] and offsets[i] < fv:
                f, fv = i, offsets[i]
        if f < 0 or failures >= MAX_FAILED or refused >= MAX_REFUSED:
            break
        h = _support(W, bounds, minkowski, normals[f], s)
        if h < best_upper:
            best_upper = h
        if h - offsets[f] <= tol:
            stuck[f] = True
            continue
        pts[count] = s
        G = -1
        for attempt in range(3):
            threshold = visible_tol if attempt == 0 else (-visible_tol if attempt == 1 else 0.0)
            ids2, n2, off2, G, seen, _ = _add_point(pts, count, ids, normals, offsets, F, f, threshold, convex_tol, centre)
            if G >= 0:
                break
        if G < 0:
            stuck[f] = True
            failures += 1
            refused += 1
            continue
        failures = 0
        stuck2 = np.zeros(G, dtype=np.bool_)
        t = 0
        for i in range(F):
            if not seen[i]:
                stuck2[t] = stuck[i]
                t += 1
        ids, normals, offsets, F, stuck = ids2, n2, off2, G, stuck2
        count += 1
    lower = np.inf
    for i in range(F):
        if offsets[i] < lower:
            lower = offsets[i]
    return max(lower, 0.0), best_upper, count, False


@njit(cache=True, nogil=True)
def hull_volume(points, simplex_idx, visible_tol, convex_tol):
    """Volume of conv(points) by beneath–beyond insertion; nan when an update is refused.

    ``simplex_idx`` (p + 1,) are affinely independent rows of ``points``.
    Points are inserted in order; one beyond some facet by more than
    ``visible_tol`` replaces the facets it sees (a point inside the hull so
    far is never a vertex of the final one); the volume is then the signed
    sum of the cones from an interior point over the simplicial facets, each
    facet oriented as the surface is.

    The orientation is carried combinatorially, not read off the facet's
    normal: a new facet takes its seen facet's, with the new point in place of
    the vertex it replaced. Within the tolerances the surface can fold over
    itself on nearly coplanar points (soft contacts' primitives on a box's
    faces): a few facets then lie over others in one hyperplane, with the
    opposite orientation. Their cones cancel in the signed sum, as they must;
    a sum of absolute values counts them twice (+7e-4 relative, three facets
    of 1324, in such a grasp). On a surface that does not fold every term is
    the absolute value, bit for bit.
    """
    n, p = points.shape
    pts = np.empty((n, p))
    used = np.zeros(n, dtype=np.bool_)
    for j in range(p + 1):
        pts[j] = points[simplex_idx[j]]
        used[simplex_idx[j]] = True
    count = p + 1
    centre = np.zeros(p)
    for j in range(p + 1):
        for c in range(p):
            centre[c] += pts[j, c]
    for c in range(p):
        centre[c] /= p + 1
    ids, normals, offsets = _initial_facets(pts, p, centre)
    F = p + 1
    for i in range(F):
        if np.isnan(offsets[i]):
            return np.nan
    M = np.empty((p, p))
    # +1 or −1: the orientation of facet i's sorted ids that points out of the hull
    sign = np.empty(F)
    for i in range(F):
        for r in range(p):
            for c in range(p):
                M[r, c] = pts[ids[i, r], c] - centre[c]
        d = _det(M)
        if d == 0.0:
            return np.nan
        sign[i] = 1.0 if d > 0.0 else -1.0
    for jb in range(n):
        if used[jb]:
            continue
        best, fb = visible_tol, -1  # the facet the point is farthest beyond
        for i in range(F):
            d = -offsets[i]
            for c in range(p):
                d += normals[i, c] * points[jb, c]
            if d > best:
                best, fb = d, i
        if fb < 0:
            continue  # inside (or on) the hull so far: never a vertex
        pts[count] = points[jb]
        G = -1
        for attempt in range(3):
            threshold = visible_tol if attempt == 0 else (-visible_tol if attempt == 1 else 0.0)
            ids2, n2, off2, G, seen, sources = _add_point(pts, count, ids, normals, offsets, F, fb, threshold,
                                                          convex_tol, centre)
            if G >= 0:
                break
        if G < 0:
            return np.nan
        sign2 = np.empty(G)
        t = 0
        for i in range(F):
            if not seen[i]:
                sign2[t] = sign[i]
                t += 1
        for h in range(sources.size):
            # the new point replaced column col, then moved to the end of the sorted row: p − 1 − col swaps
            row, col = sources[h] // p, sources[h] % p
            sign2[t] = sign[row] if (p - 1 - col) % 2 == 0 else -sign[row]
            t += 1
        ids, normals, offsets, F, sign = ids2, n2, off2, G, sign2
        count += 1
    fact = 1.0
    for j in range(2, p + 1):
        fact *= j
    vol = 0.0
    for i in range(F):
        for r in range(p):
            for c in range(p):
                M[r, c] = pts[ids[i, r], c] - centre[c]
        vol += sign[i] * _det(M)
    return vol / fact if vol > 0.0 else np.nan


@njit(cache=True)
def _det(M):
    """Determinant of a small square matrix by elimination with partial pivoting (overwrites M)."""
    p = M.shape[0]
    det = 1.0
    for c in range(p):
        piv = c
        big = abs(M[c, c])
        for r in range(c + 1, p):
            if abs(M[r, c]) > big:
                big = abs(M[r, c])
                piv = r
        if big == 0.0:
            return 0.0
        if piv != c:
            for j in range(c, p):
                tmp = M[c, j]
                M[c, j] = M[piv, j]
                M[piv, j] = tmp
            det = -det
        det *= M[c, c]
        for r in range(c + 1, p):
            f = M[r, c] / M[c, c]
            if f != 0.0:
                for j in range(c + 1, p):
                    M[r, j] -= f * M[c, j]
    return det


@njit(cache=True)
def _lstsq(A, cols, nc, b, out):
    """Least squares min ‖A[:, cols[:nc]] s − b‖ by Householder QR; s into out[:nc]; False if rank-deficient."""
    m = A.shape[0]
    R = np.empty((m, nc))
    for r in range(m):
        for c in range(nc):
            R[r, c] = A[r, cols[c]]
    y = b.copy()
    for c in range(nc):
        norm = 0.0
        for r in range(c, m):
            norm += R[r, c] * R[r, c]
        norm = np.sqrt(norm)
        if norm == 0.0:
            return False
        alpha = -norm if R[c, c] > 0 else norm
        v = np.zeros(m)
        for r in range(c, m):
            v[r] = R[r, c]
        v[c] -= alpha
        vv = 0.0
        for r in range(c, m):
            vv += v[r] * v[r]
        if vv == 0.0:
            continue
        for j in range(c, nc):
            d = 0.0
            for r in range(c, m):
                d += v[r] * R[r, j]
            d *= 2.0 / vv
            for r in range(c, m):
                R[r, j] -= d * v[r]
        d = 0.0
        for r in range(c, m):
            d += v[r] * y[r]
        d *= 2.0 / vv
        for r in range(c, m):
            y[r] -= d * v[r]
    for c in range(nc - 1, -1, -1):
        if R[c, c] == 0.0:
            return False
        s = y[c]
        for j in range(c + 1, nc):
            s -= R[c, j] * out[j]
        out[c] = s / R[c, c]
    return True


@njit(cache=True)
def nnls(A, b, max_iter):
    """Lawson–Hanson non-negative least squares min ‖A x − b‖, x ≥ 0: (x, residual, ok)."""
    m, n = A.shape
    x = np.zeros(n)
    passive = np.zeros(n, dtype=np.bool_)
    cols = np.empty(n, dtype=np.int64)
    s_p = np.empty(n)
    anorm = 0.0
    for j in range(n):
        colsum = 0.0
        for r in range(m):
            colsum += abs(A[r, j])
        anorm = max(anorm, colsum)
    tol = NNLS_TOL_FACTOR * EPS * anorm * max(m, n)
    it = 0
    ok = True
    while True:
        resid = b - A @ x
        w = A.T @ resid
        jbest, wbest = -1, tol
        for j in range(n):
            if not passive[j] and w[j] > wbest:
                jbest, wbest = j, w[j]
        if jbest < 0:
            break
        passive[jbest] = True
        while True:
            it += 1
            if it > max_iter:
                ok = False
                break
            nc = 0
            for j in range(n):
                if passive[j]:
                    cols[nc] = j
                    nc += 1
            if not _lstsq(A, cols, nc, b, s_p):
                ok = False
                break
            smin = np.inf
            for c in range(nc):
                smin = min(smin, s_p[c])
            if smin > 0.0:
                for j in range(n):
                    x[j] = 0.0
                for c in range(nc):
                    x[cols[c]] = s_p[c]
                break
            alpha = np.inf
            for c in range(nc):
                if s_p[c] <= 0.0:
                    j = cols[c]
                    alpha = min(alpha, x[j] / (x[j] - s_p[c]))
            for c in range(nc):
                j = cols[c]
                x[j] += alpha * (s_p[c] - x[j])
                if x[j] <= tol:
                    x[j] = 0.0
                    passive[j] = False
        if not ok:
            break
    resid = b - A @ x
    return x, np.sqrt(np.sum(resid * resid)), ok


@njit(cache=True)
def initial_simplex(seeds, origin_rtol, flat_rtol):
    """p + 1 affinely independent seeds whose hull holds the origin: (simplex, found).

    The compiled :func:`graspcli.quality.expanding_polytope.initial_simplex`:
    NNLS on Σ c_j w_j = 0, Σ c_j = 1 picks affinely independent points around
    the origin, completed by the seeds farthest from their affine span.
    """
    n, p = seeds.shape
    out = np.zeros((p + 1, p))
    scale = 0.0
    for j in range(n):
        for c in range(p):
            scale = max(scale, abs(seeds[j, c]))
    if n <= p or scale == 0.0:
        return out, False
    A = np.empty((p + 1, n))
    for j in range(n):
        for c in range(p):
            A[c, j] = seeds[j, c]
        A[p, j] = scale
    b = np.zeros(p + 1)
    b[p] = scale
    coef, residual, ok = nnls(A, b, 3 * n)
    if not ok or residual > origin_rtol * scale * np.sqrt(n):
        return out, False
    chosen = np.empty(p + 1, dtype=np.int64)
    nc = 0
    for j in range(n):
        if coef[j] > 0.0 and nc < p + 1:
            chosen[nc] = j
            nc += 1
    if nc == 0:
        return out, False
    base = seeds[chosen[0]].copy()
    Q = np.zeros((p, p))  # orthonormal basis of the chosen points' span, row by row
    nq = 0
    for c in range(1, nc):
        v = seeds[chosen[c]] - base
        for q in range(nq):
            v -= (v @ Q[q]) * Q[q]
        norm = np.sqrt(v @ v)
        if norm > 0.0:
            Q[nq] = v / norm
            nq += 1
    while nc < p + 1:
        jbest, dbest = -1, -1.0
        for j in range(n):
            v = seeds[j] - base
            for q in range(nq):
                v -= (v @ Q[q]) * Q[q]
            d = np.sqrt(v @ v)
            if d > dbest:
                jbest, dbest = j, d
        if dbest <= flat_rtol * scale:
            return out, False
        v = seeds[jbest] - base
        for q in range(nq):
            v -= (v @ Q[q]) * Q[q]
        Q[nq] = v / np.sqrt(v @ v)
        nq += 1
        chosen[nc] = jbest
        nc += 1
    for r in range(p + 1):
        out[r] = seeds[chosen[r]]
    return out, True


@njit(cache=True)
def affine_basis(points, flat_rtol):
    """Indices of p + 1 affinely independent points, each the farthest from the span so far: (idx, found)."""
    n, p = points.shape
    idx = np.zeros(p + 1, dtype=np.int64)
    if n <= p:
        return idx, False
    scale = 0.0
    for j in range(n):
        for c in range(p):
            scale = max(scale, abs(points[j, c]))
    centroid = np.zeros(p)
    for j in range(n):
        centroid += points[j]
    centroid /= n
    jbest, dbest = 0, -1.0
    for j in range(n):
        d = np.sum((points[j] - centroid) ** 2)
        if d > dbest:
            jbest, dbest = j, d
    idx[0] = jbest
    base = points[jbest].copy()
    Q = np.zeros((p, p))
    for nq in range(p):
        jbest, dbest = -1, -1.0
        for j in range(n):
            v = points[j] - base
            for q in range(nq):
                v -= (v @ Q[q]) * Q[q]
            d = np.sqrt(v @ v)
            if d > dbest:
                jbest, dbest = j, d
        if dbest <= flat_rtol * max(scale, 1e-300):
            return idx, False
        v = points[jbest] - base
        for q in range(nq):
            v -= (v @ Q[q]) * Q[q]
        Q[nq] = v / np.sqrt(v @ v)
        idx[nq + 1] = jbest
    return idx, True


@njit(cache=True, nogil=True)
def epsilon_stack(W, origin_rtol, flat_rtol, gap_rtol, visible_rtol, convex_rtol, interior_tol, max_points):
    """ε of conv(W[j]) for a stack (n, N, p) of point sets, in one call: (eps (n,), converged (n,)).

    Per set the steps of ``wrench_space.compiled_bracket``: the NNLS start
    (:func:`initial_simplex`; 0 when the origin is not inside), then
    :func:`boundary_distance` with tolerances relative to the set's scale;
    ε is the certified lower end, 0 below ``interior_tol``. A set whose
    search did not converge has converged[j] False (the caller falls back).
    """
    n, N, p = W.shape
    eps = np.zeros(n)
    conv = np.ones(n, dtype=np.bool_)
    bounds = np.array([0, N], dtype=np.int64)
    cap = min(max_points, N + p + 1)
    for j in range(n):
        pts = np.ascontiguousarray(W[j])
        simplex, found = initial_simplex(pts, origin_rtol, flat_rtol)
        if not found:
            continue
        scale = 0.0
        for a in range(N):
            for c in range(p):
                scale = max(scale, abs(pts[a, c]))
        vt = visible_rtol * scale
        lower, upper, count, ok = boundary_distance(pts, bounds, False, simplex, gap_rtol * scale, vt,
                                                    max(10.0 * vt, convex_rtol * scale), cap)
        conv[j] = ok
        eps[j] = lower if lower > interior_tol else 0.0
    return eps, conv
