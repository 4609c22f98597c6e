"""Volume of a Minkowski sum ⊕_i G_i C_i without its facets: a coherent tiling.

The L∞ wrench space is W∞ = Σ_i G_i C_i with C_i = conv({0} ∪ primitives_i)
a small polytope in the contact's force coordinates (a pyramid over the
linearised cone's section) and G_i its λ-scaled grasp map: the image of the
product C = Π C_i under G = [G_1 … G_k]. A full hull of W∞ has 10⁵ facets
for four contacts; its volume needs none of them.

For a generic lifting ψ, the p-dimensional faces F = Π F_i of C that
maximise ψ − λ∘G for some λ ∈ R^p map one-to-one onto a tiling of G(C)
(Billera & Sturmfels 1992, fiber polytopes; the mixed subdivisions of
Huber & Sturmfels 1995). F maximises (ψ − Gᵀλ) iff every F_i maximises
c_i = ψ_i − G_iᵀλ over C_i, which fixes λ by the p equations
``c_i ⟂ aff(F_i)`` (Σ dim F_i = p). So: enumerate the tuples of faces with
Σ dim F_i = p, solve for λ, keep the tuples where each F_i really is c_i's
maximal face, and add up the tiles' volumes

.. math:: \\operatorname{vol}(\\textstyle\\sum_i G_i F_i)
          = |\\det[G_1 E_1, …, G_k E_k]| \\prod_i \\operatorname{vol}(S_i)

with E_i a basis of aff(F_i) and S_i the face in those coordinates. The
same matrix decides solvability and gives the volume.
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from graspcli.typed import FloatArray
from graspcli.tol import FACE_RTOL, TIE_RTOL, TILE_SINGULAR_RTOL

#: Face tuples solved per batch (bounds memory at ~40 MB of 6×6 systems).
BATCH = 150_000


#: The random lifting is drawn from this seed: the result does not depend on
#: it (any generic lifting tiles the same set), but reports must be
#: byte-stable, so the rounding of the sum is fixed too.
LIFTING_SEED = 20240917


@dataclass(frozen=True)
class Face:
    """A face of a small polytope: vertex indices, affine basis, volume in it."""

    vertices: tuple[int, ...]
    basis: FloatArray  # (m, d) columns spanning aff(F) − v0
    volume: float  # Lebesgue volume of F in the basis coordinates (1 for a vertex)

    @property
    def dim(self) -> int:
        return int(self.basis.shape[1])


def _affine_basis(P: FloatArray, tol: float) -> FloatArray:
    """Columns spanning aff(P) − P[0], picked greedily from the points' offsets."""
    rel = P[1:] - P[0]
    cols: list[np.ndarray] = []
    for v in rel:
        if not cols:
            if np.linalg.norm(v) > tol:
                cols.append(v)
            continue
        B = np.array(cols).T
        r = v - B @ np.linalg.lstsq(B, v, rcond=None)[0]
        if np.linalg.norm(r) > tol:
            cols.append(v)
    return np.array(cols).T if cols else np.zeros((P.shape[1], 0))


def _volume_in(P: FloatArray, basis: FloatArray) -> float:
    """Volume of conv(P) in the coordinates of ``basis`` (P lies in P[0] + span)."""
    d = basis.shape[1]
    if d == 0:
        return 1.0
    coords = np.linalg.lstsq(basis, (P - P[0]).T, rcond=None)[0].T
    if d == 1:
        return float(coords.max() - coords.min())
    from scipy.spatial import ConvexHull

    return float(ConvexHull(coords).volume)


def polytope_faces(V: FloatArray) -> list[Face]:
    """Every non-empty face of conv(V) (V (n, m), full-dimensional in R^m), by dimension.

    Facets come from qhull (coplanar simplices merged by their equation); the
    other faces are their intersections.
    """
    V = np.asarray(V, dtype=float)
    n, m = V.shape
    tol = FACE_RTOL * max(1.0, float(np.abs(V).max()))
    if m == 1:
        lo, hi = int(np.argmin(V[:, 0])), int(np.argmax(V[:, 0]))
        sets = {frozenset([lo]), frozenset([hi]), frozenset([lo, hi])}
    else:
        from scipy.spatial import ConvexHull

        hull = ConvexHull(V)
        eq = hull.equations
        facets = set()
        for e in eq:
            on = np.flatnonzero(np.abs(V @ e[:-1] + e[-1]) <= tol)
            facets.add(frozenset(int(i) for i in on))
        sets = set(facets) | {frozenset(int(i) for i in hull.vertices)}
        frontier = set(facets)
        while frontier:  # close under intersection
            new = set()
            for a, b in itertools.combinations(frontier | facets, 2):
                c = a & b
                if c and c not in sets:
                    new.add(c)
            sets |= new
            frontier = new
    faces = []
    for s in sets:
        idx = tuple(sorted(s))
        P = V[list(idx)]
        B = _affine_basis(P, tol)
        faces.append(Face(idx, B, _volume_in(P, B)))
    faces.sort(key=lambda f: (f.dim, f.vertices))
    return faces


@dataclass(frozen=True)
class _FaceTable:
    """The faces of one dimension of one contact's polytope, as arrays for the batch solve."""

    rows: FloatArray  # (F, d, p): (G_i E)ᵀ
    rhs: FloatArray  # (F, d): Eᵀψ_i
    volume: FloatArray  # (F,)
    member: np.ndarray  # (F, n_i) bool: the face's vertices


def _tables(G: FloatArray, V: FloatArray, psi: FloatArray) -> dict[int, _FaceTable]:
    out = {}
    faces = polytope_faces_cache(V)
    for d in range(V.shape[1] + 1):
        fl = [f for f in faces if f.dim == d]
        if not fl:
            continue
        B = np.array([f.basis for f in fl]).reshape(len(fl), V.shape[1], d)
        member = np.zeros((len(fl), V.shape[0]), dtype=bool)
        for j, f in enumerate(fl):
            member[j, list(f.vertices)] = True
        out[d] = _FaceTable(
            np.einsum("pm,fmd->fdp", G, B), np.einsum("m,fmd->fd", psi, B), np.array([f.volume for f in fl]), member
        )
    return out


def face_counts(V: FloatArray) -> list[int]:
    """Number of faces of conv(V) of each dimension 0 … m (V (n, m) full-dimensional)."""
    faces = polytope_faces_cache(V)
    return [sum(1 for f in faces if f.dim == d) for d in range(V.shape[1] + 1)]


def tile_count(polytopes: list[FloatArray], p: int) -> int:
    """How many face tuples :func:`minkowski_volume` solves (its cost is ~5 µs each).

    The count is Σ over compositions d_1 + … + d_k = p of Π_i (faces of C_i of
    dimension d_i): the coefficient of z^p in Π_i Σ_d faces_i(d)·z^d. It is
    multiplied out as polynomials truncated at degree p, in Python integers
    (O(k·p²) operations, exact at any size: 30 point contacts give ~10¹³
    tuples, far beyond int64 products of a per-composition sum, and 200
    contacts ~10¹⁸ compositions to enumerate).
    """
    poly = [1] + [0] * p
    for V in polytopes:
        counts = face_counts(V)
        out = [0] * (p + 1)
        for i, a in enumerate(poly):
            if a:
                for d, c in enumerate(counts[: p + 1 - i]):
                    out[i + d] += a * c
        poly = out
    return int(poly[p])


def minkowski_volume(maps: list[FloatArray], polytopes: list[FloatArray]) -> float:
    """vol_p(Σ_i G_i conv(V_i)) for G_i (p, m_i) and V_i (n_i, m_i) full-dimensional in R^{m_i}.

    0 when the sum is flat (every face tuple is singular).
    """
    p = maps[0].shape[0]
    rng = np.random.default_rng(LIFTING_SEED)
    lifts = [rng.standard_normal(V.shape[1]) for V in polytopes]
    tables = [_tables(G, V, psi) for G, V, psi in zip(maps, polytopes, lifts)]
    total = 0.0
    for comp in _compositions(p, [V.shape[1] for V in polytopes]):
        if any(d not in t for t, d in zip(tables, comp)):
            continue
        sizes = [int(t[d].volume.size) for t, d in zip(tables, comp)]
        count = math.prod(sizes)  # Python integers: no int64 overflow
        for start in range(0, count, BATCH):
            chunk = np.array(np.unravel_index(np.arange(start, min(start + BATCH, count)), sizes)).T  # (T, k)
            total += _tiles_volume(maps, polytopes, lifts, [t[d] for t, d in zip(tables, comp)], comp, chunk)
    return float(total)


def _compositions(total: int, caps: list[int]):
    """Tuples (d_1, …, d_k), 0 ≤ d_i ≤ caps[i], summing to ``total``."""
    if not caps:
        if total == 0:
            yield ()
        return
    for d in range(min(total, caps[0]) + 1):
        for rest in _compositions(total - d, caps[1:]):
            yield (d, *rest)


def _tiles_volume(maps, polytopes, lifts, tabs: list[_FaceTable], comp: tuple[int, ...], chunk: np.ndarray) -> float:
    """Total volume of the valid tiles among the face tuples in ``chunk`` (T, k)."""
    p = maps[0].shape[0]
    T = chunk.shape[0]
    M = np.empty((T, p, p))
    r = np.empty((T, p))
    vol = np.ones(T)
    row = 0
    for i, (d, tab) in enumerate(zip(comp, tabs)):
        if d:
            M[:, row : row + d, :] = tab.rows[chunk[:, i]]
            r[:, row : row + d] = tab.rhs[chunk[:, i]]
            vol *= tab.volume[chunk[:, i]]
            row += d
    det = np.linalg.det(M)
    scale = np.abs(M).max(axis=(1, 2)) ** p
    ok = np.abs(det) > TILE_SINGULAR_RTOL * scale
    if not np.any(ok):
        return 0.0
    lam = np.linalg.solve(M[ok], r[ok][..., None])[..., 0]  # (T', p)
    keep = np.ones(lam.shape[0], dtype=bool)
    for i, tab in enumerate(tabs):
        score = (lifts[i][None, :] - lam @ maps[i]) @ polytopes[i].T  # (ψ_i − G_iᵀλ)·v, (T', n_i)
        mem = tab.member[chunk[ok, i]]
        top = np.where(mem, score, -np.inf).max(axis=1)
        low = np.where(mem, score, np.inf).min(axis=1)
        other = np.where(mem, -np.inf, score).max(axis=1)
        tol = TIE_RTOL * np.maximum(1.0, np.abs(score).max(axis=1))
        keep &= (top - low <= tol) & (other < low - tol)
    return float(np.sum(np.abs(det[ok][keep]) * vol[ok][keep]))


_FACE_CACHE: dict[bytes, list[Face]] = {}


def polytope_faces_cache(V: FloatArray) -> list[Face]:
    """:func:`polytope_faces`, memoised on the vertex array's bytes (one sum reuses them)."""
    key = np.ascontiguousarray(V).tobytes() + bytes(str(V.shape), "ascii")
    if key not in _FACE_CACHE:
        if len(_FACE_CACHE) > 256:
            _FACE_CACHE.clear()
        _FACE_CACHE[key] = polytope_faces(V)
    return _FACE_CACHE[key]
