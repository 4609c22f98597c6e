"""Available wrench sets of bounded tensions and the capacity margin, by hyperplane shifting.

With tensions t ∈ [t_min, t_max] (k cables) the wrenches the cables can apply
at one pose form the zonotope

.. math::  \\mathcal{A} = \\{ S A^T t : t_{min} \\le t \\le t_{max} \\}
           = c \\oplus \\textstyle\\bigoplus_i [-\\tfrac12, \\tfrac12]\\, g_i,
   \\quad c = S A^T \\tfrac{t_{min} + t_{max}}{2},\\; g_i = (t_{max,i} - t_{min,i})\\, S A^T_{:,i}

in torque-scaled wrench coordinates: S = diag(1, …, 1, 1/λ, …, 1/λ) divides
the torque rows by the robot's torque length λ, the project's convention for
grasps (:attr:`graspcli.wrench.system.WrenchSystem.torque_scaled_grasp_map`),
so that every coordinate is in newtons.

Hyperplane shifting (Bouchard, Gosselin & Moore, "On the ability of a
cable-driven robot to generate a prescribed set of wrenches", ASME J.
Mechanisms Robotics 2(1), 2010 — first at ASME IDETC 2008): every facet of
a zonotope in R^p is parallel to p − 1 linearly independent generators; for
each such choice the unit normal n (their generalised cross product) gives the
facet pair

.. math::  n \\cdot w = n \\cdot c \\pm h, \\qquad h = \\tfrac12 \\textstyle\\sum_i |n \\cdot g_i|

and 𝒜 is the intersection of all those slabs. The capacity margin (Guay,
Cardou, Cruz-Ruiz & Caro, "Measuring how well a structure supports varying
external wrenches", New Advances in Mechanisms, Transmissions and
Applications, Springer 2014) of a required polytope with vertices r_v is

.. math::  s = \\min_{n} \\min_v \\; \\big(h_n - |n \\cdot (r_v - c)|\\big)

positive when the required set lies inside 𝒜 (then s is the smallest
distance from a required vertex to 𝒜's boundary), negative when some vertex
is outside (then −s is the largest violation of a facet plane, a lower bound
of that vertex's distance to 𝒜). It is computed exactly from the facets: no
sampling of tensions or directions.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from itertools import combinations, product

import numpy as np

from graspcli.tol import RANK_RTOL, ZONOTOPE_FACET_RTOL
from graspcli.typed import ArrayLike, FloatArray, IntArray

#: Poses per chunk: keeps the (chunk, facets, p, p-1, p-1) minors arrays small.
_CHUNK_ELEMENTS = 2_000_000


def _generalised_cross(M: FloatArray) -> FloatArray:
    """(…, p) vector orthogonal to the p − 1 columns of M (…, p, p − 1): cofactors along the missing column.

    n_r = (−1)^r det(M without row r); zero when the columns are dependent.
    """
    p = M.shape[-2]
    if p == 1:
        return np.ones(M.shape[:-1])
    out = np.empty(M.shape[:-1])
    for r in range(p):
        minor = np.delete(M, r, axis=-2)
        out[..., r] = (-1.0) ** r * np.linalg.det(minor)
    return out


def facet_combinations(k: int, p: int) -> IntArray:
    """(C, p − 1) int: every choice of p − 1 of the k generators, in lexicographic order."""
    if k < p - 1:
        return np.zeros((0, max(p - 1, 0)), dtype=np.int64)
    return np.array(list(combinations(range(k), p - 1)), dtype=np.int64).reshape(-1, p - 1)


def zonotope_facets(generators: ArrayLike) -> tuple[FloatArray, np.ndarray]:
    """Unit facet normals of the zonotopes spanned by ``generators``, one per choice of p − 1 of them.

    Parameters
    ----------
    generators : (N, p, k) float
        Generators g_i as columns, per pose.

    Returns
    -------
    normals : (N, C, p) float
        Unit normals, C = binom(k, p − 1) in :func:`facet_combinations` order.
    valid : (N, C) bool
        The chosen generators are independent (the normal is a facet's):
        ‖n‖ > ZONOTOPE_FACET_RTOL with the generators scaled to unit length.
    """
    G = np.asarray(generators, dtype=float)
    norms = np.linalg.norm(G, axis=1, keepdims=True)
    unit = G / np.where(norms > 0, norms, 1.0)
    combos = facet_combinations(G.shape[2], G.shape[1])
    M = unit[:, :, combos]                      # (N, p, C, p-1)
    n = _generalised_cross(np.moveaxis(M, 2, 1))  # (N, C, p)
    size = np.linalg.norm(n, axis=2)
    valid = size > ZONOTOPE_FACET_RTOL
    return n / np.where(valid, size, 1.0)[:, :, None], valid


@dataclass(frozen=True)
class CapacityMargin:
    """Capacity margins of a scan, with where each is attained.

    Attributes
    ----------
    margin : (N,) float
        s [N, torque-scaled]; NaN where the available set has no interior
        (rank of the generators below p: no facets to measure from).
    rank : (N,) int
        Rank of the generators g_i (relative tolerance RANK_RTOL).
    normal : (N, p) float
        Outward unit normal of the limiting facet (NaN where margin is NaN).
    offset : (N,) float
        That facet's plane n·w = offset [N].
    required_index : (N,) int
        The required wrench (vertex) at which the margin is attained (−1 where NaN).
    """

    margin: FloatArray
    rank: IntArray
    normal: FloatArray
    offset: FloatArray
    required_index: IntArray


def _chunk(A: FloatArray, t_min: FloatArray, t_max: FloatArray, R: FloatArray) -> tuple:
    N, p, _ = A.shape
    centre = A @ (0.5 * (t_min + t_max))          # (N, p)
    G = A * (t_max - t_min)[None, None, :]        # (N, p, k)
    norms = np.linalg.norm(G, axis=1, keepdims=True)
    sv = np.linalg.svd(G / np.where(norms > 0, norms, 1.0), compute_uv=False)
    rank = np.sum(sv > RANK_RTOL * np.maximum(sv[:, :1], np.finfo(float).tiny), axis=1).astype(np.int64)
    n, valid = zonotope_facets(G)                 # (N, C, p)
    if n.shape[1] == 0:  # fewer than p − 1 cables: no facet, and no interior
        return (np.full(N, np.nan), rank, np.full((N, p), np.nan), np.full(N, np.nan), np.full(N, -1, dtype=np.int64))
    half = 0.5 * np.sum(np.abs(np.einsum("ncp,npk->nck", n, G)), axis=2)         # (N, C)
    dev = np.einsum("ncp,nvp->ncv", n, R - centre[:, None, :])                  # (N, C, V)
    slack = np.where(valid[:, :, None], half[:, :, None] - np.abs(dev), np.inf)  # (N, C, V)
    flat = slack.reshape(N, -1)
    at = np.argmin(flat, axis=1)
    margin = flat[np.arange(N), at]
    c_idx, v_idx = np.divmod(at, R.shape[1])
    sign = np.where(dev[np.arange(N), c_idx, v_idx] < 0, -1.0, 1.0)
    normal = sign[:, None] * n[np.arange(N), c_idx]
    offset = np.einsum("np,np->n", normal, centre) + half[np.arange(N), c_idx]
    bad = (rank < p) | ~np.isfinite(margin)
    margin = np.where(bad, np.nan, margin)
    normal[bad] = np.nan
    offset = np.where(bad, np.nan, offset)
    return margin, rank, normal, offset, np.where(bad, -1, v_idx).astype(np.int64)


def capacity_margin(structure: ArrayLike, t_min: ArrayLike, t_max: ArrayLike, required: ArrayLike) -> CapacityMargin:
    """Capacity margin of the required wrenches at every pose.

    Parameters
    ----------
    structure : (N, p, k) float
        Torque-scaled structure matrices S Aᵀ [N/N], per pose.
    t_min, t_max : (k,) float
        Finite tension bounds [N], t_min ≤ t_max.
    required : (V, p) or (N, V, p) float
        Vertices of the required wrench set: the wrenches the cables must
        apply (−w_ext for each external wrench), torque-scaled [N]. A list of
        wrenches stands for its convex hull.

    Raises
    ------
    ValueError
        Infinite tension bounds (the available set is unbounded), or shapes that do not match.
    """
    A = np.asarray(structure, dtype=float)
    if A.ndim != 3:
        raise ValueError(f"structure: expected (N, p, k), got shape {A.shape}")
    N, p, k = A.shape
    lo, hi = np.asarray(t_min, dtype=float), np.asarray(t_max, dtype=float)
    if lo.shape != (k,) or hi.shape != (k,):
        raise ValueError(f"t_min, t_max: expected {k} bounds each, got shapes {lo.shape}, {hi.shape}")
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        raise ValueError("t_min, t_max: the capacity margin needs finite tension bounds")
    R = np.asarray(required, dtype=float)
    if R.ndim == 2:
        R = np.broadcast_to(R, (N, *R.shape))
    if R.ndim != 3 or R.shape[0] != N or R.shape[2] != p:
        raise ValueError(f"required: expected (V, {p}) or ({N}, V, {p}), got shape {R.shape}")
    per_pose = max(1, math.comb(k, p - 1) * max(p * (p - 1) ** 2, R.shape[1]))
    step = max(1, _CHUNK_ELEMENTS // per_pose)
    parts = [_chunk(A[s:s + step], lo, hi, R[s:s + step]) for s in range(0, N, step)]
    if not parts:
        z = np.zeros(0)
        return CapacityMargin(z, z.astype(np.int64), np.zeros((0, p)), z, z.astype(np.int64))
    return CapacityMargin(*(np.concatenate(col) for col in zip(*parts)))


def box_vertices(lower: ArrayLike, upper: ArrayLike) -> FloatArray:
    """(2^q, p) vertices of the box [lower, upper] (p,), q the coordinates with lower < upper (others fixed)."""
    lo, hi = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    free = np.flatnonzero(hi > lo)
    out = np.repeat(lo[None, :], 2 ** free.size, axis=0)
    for row, corner in zip(out, product((False, True), repeat=free.size)):
        row[free] = np.where(corner, hi[free], lo[free])
    return out
