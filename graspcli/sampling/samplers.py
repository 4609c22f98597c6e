"""Contact samplers: k-contact candidate grasps on an object's surface.

``surface``: every contact independent and uniform by area.

``antipodal`` (Dex-Net / ACRONYM style): a first contact uniform by area, a
ray from it along its inward normal to where it leaves the body (the far
side), and the friction-cone test at both ends: the line between the two
contacts must lie strictly inside both friction cones,

.. math:: n_1·d > \\cos(\\arctan μ),\\quad -n_2·d > \\cos(\\arctan μ),\\qquad d = \\frac{p_2 - p_1}{\\|p_2 - p_1\\|}

(MLS Theorems 5.6/5.7: the condition for two-finger force closure with soft
fingers). Contacts beyond the second are drawn uniformly by area.

Both samplers draw from one ``numpy.random.Generator`` only, in an order that
depends on nothing but the arguments, so a seed fixes the candidates.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspcli.sampling.surfaces import SamplingSurface
from graspcli.tol import RAY_OFFSET_RTOL
from graspcli.typed import FloatArray, frozen

METHODS = ("antipodal", "surface")


@dataclass(frozen=True)
class CandidateSet:
    """Candidate grasps, in sampling order.

    Attributes
    ----------
    points : (n, k, 3) float
        Contact positions on the surface [m].
    normals : (n, k, 3) float
        Inward unit normals [-].
    tip_normals : (n, k, 3) float
        Normals along which fingertips are placed (see :mod:`graspcli.sampling.surfaces`).
    method : str
    draws : int
        First contacts drawn (antipodal) or candidates drawn (surface).
    rejected_antipodal : int
        Antipodal draws whose ray found no far side or failed the cone test.
    """

    points: FloatArray
    normals: FloatArray
    tip_normals: FloatArray
    method: str
    draws: int
    rejected_antipodal: int = 0

    @property
    def n(self) -> int:
        return int(self.points.shape[0])

    @property
    def k(self) -> int:
        return int(self.points.shape[1])


def antipodal_test(p1: FloatArray, n1: FloatArray, p2: FloatArray, n2: FloatArray, mu: float) -> np.ndarray:
    """(n,) bool: the segment p1→p2 lies strictly inside both friction cones (half-angle arctan μ)."""
    d = p2 - p1
    length = np.linalg.norm(d, axis=1)
    d = d / np.where(length > 0, length, 1.0)[:, None]
    cos_limit = 1.0 / np.sqrt(1.0 + mu * mu)
    return (length > 0) & (np.einsum("ij,ij->i", n1, d) > cos_limit) & (np.einsum("ij,ij->i", n2, -d) > cos_limit)


def surface_candidates(surface: SamplingSurface, rng: np.random.Generator, n: int, fingers: int) -> CandidateSet:
    """``n`` grasps of ``fingers`` contacts, each uniform by area."""
    if fingers < 1 or n < 0:
        raise ValueError(f"expected fingers ≥ 1 and n ≥ 0, got fingers={fingers}, n={n}")
    pts, nrm, tip = surface.sample(rng, n * fingers)
    shape = (n, fingers, 3)
    return CandidateSet(frozen(pts.reshape(shape)), frozen(nrm.reshape(shape)), frozen(tip.reshape(shape)), "surface", n)


def antipodal_candidates(
    surface: SamplingSurface,
    rng: np.random.Generator,
    n: int,
    fingers: int,
    mu: float,
    max_draws: int | None = None,
) -> CandidateSet:
    """Up to ``n`` antipodal grasps; stops after ``max_draws`` first contacts (default 20 n).

    Fewer than ``n`` come back only when the draws run out (a shape with few
    antipodal pairs at this μ); ``draws`` and ``rejected_antipodal`` say so.
    """
    if fingers < 2:
        raise ValueError(f"antipodal sampling places two contacts first; got fingers={fingers}")
    if not mu > 0:
        raise ValueError(f"antipodal sampling needs friction (mu > 0), got mu={mu}")
    max_draws = 20 * n if max_draws is None else int(max_draws)
    offset = RAY_OFFSET_RTOL * surface.diagonal
    firsts, seconds = [], []
    have = draws = 0
    while have < n and draws < max_draws:
        m = min(max(256, 2 * (n - have)), max_draws - draws)
        p1, n1, t1 = surface.sample(rng, m)
        hit, p2, n2, t2 = surface.exit_hits(p1 + offset * n1, n1)
        ok = hit.copy()
        ok[hit] = antipodal_test(p1[hit], n1[hit], p2[hit], n2[hit], mu)
        # a ray that came back within the start offset hit its own face: no far side
        ok[ok] &= np.linalg.norm(p2[ok] - p1[ok], axis=1) > 2.0 * offset
        idx = np.flatnonzero(ok)[: n - have]
        firsts.append(np.stack((p1[idx], n1[idx], t1[idx]), axis=1))
        seconds.append(np.stack((p2[idx], n2[idx], t2[idx]), axis=1))
        have += idx.size
        # draws are counted up to the last one used, so the count does not depend on batch sizes
        draws += m if have < n else int(np.flatnonzero(ok)[idx.size - 1]) + 1
    a = np.concatenate(firsts) if firsts else np.zeros((0, 3, 3))
    b = np.concatenate(seconds) if seconds else np.zeros((0, 3, 3))
    arrays = [np.stack((a[:, j], b[:, j]), axis=1) for j in range(3)]  # points, normals, tip normals
    if fingers > 2:
        extra = surface.sample(rng, have * (fingers - 2))
        arrays = [np.concatenate((arr, e.reshape(have, fingers - 2, 3)), axis=1) for arr, e in zip(arrays, extra)]
    pts, nrm, tip = arrays
    return CandidateSet(frozen(pts), frozen(nrm), frozen(tip), "antipodal", draws, draws - have)
