"""Many candidate grasps at once: their scaled grasp maps and the closure screen, as arrays.

The per-candidate path builds a :class:`~graspcli.contact.models.Contact` per
contact and a :class:`~graspcli.wrench.system.WrenchSystem` per grasp, and
spends ~1 ms of Python on each of 10⁴ candidates. Here the same numbers come
from (n, k, 3) arrays in a few numpy calls: the contract's contact frames
(:func:`graspcli.contact.frames.contact_tangents`), the λ-scaled grasp maps
S G C (n, 6, m) of :attr:`WrenchSystem.scaled_grasp_map`, their singular
values, and :func:`graspcli.sampling.screen.closure_screen`'s verdicts.
They agree with the per-candidate numbers to rounding (~1e-16 relative):
the frames are the same formulas, evaluated row-wise.
"""
from __future__ import annotations

import numpy as np

from graspcli.contact.frames import contact_tangents
from graspcli.contact.models import ContactModel
from graspcli.contact.primitives import force_directions
from graspcli.tol import RANK_RTOL, SCREEN_MARGIN
from graspcli.typed import FloatArray

#: Screen verdicts: decided closure, decided not, left to the conic test.
CLOSED, NOT_CLOSED, UNDECIDED = 1, 0, -1


def scaled_grasp_maps(points: FloatArray, normals: FloatArray, model: ContactModel, reference_point: FloatArray,
                      torque_length: float) -> FloatArray:
    """(n, 6, m) λ-scaled grasp maps S G C of n spatial grasps of k contacts of one model (see :func:`grasp_maps`)."""
    return grasp_maps(points, normals, model, reference_point, torque_length)[1]


def grasp_maps(points: FloatArray, normals: FloatArray, model: ContactModel, reference_point: FloatArray,
               torque_length: float) -> tuple[FloatArray, FloatArray]:
    """(S G, S G C), each (n, 6, m): the torque-scaled and the fully scaled grasp maps of n spatial grasps.

    S G divides torque rows by λ (:attr:`WrenchSystem.torque_scaled_grasp_map`,
    the maps of the wrench-space metrics); S G C also takes a soft moment
    coordinate as mn/λ (:attr:`WrenchSystem.scaled_grasp_map`).

    Parameters
    ----------
    points : (n, k, 3) float
        Contact positions [m].
    normals : (n, k, 3) float
        Inward normals [-] (normalised here, as a Contact does).
    model : ContactModel
        Every contact's model (frictionless, point, soft or soft-linear).
    reference_point : (3,) float
        Torque reference point [m].
    torque_length : float
        λ [m]: torque rows are divided by it, a soft moment coordinate is mn/λ.
    """
    P = np.asarray(points, dtype=float)
    N = np.asarray(normals, dtype=float)
    n, k, _ = P.shape
    model = ContactModel(model)
    N = N / np.linalg.norm(N, axis=-1, keepdims=True)
    t1, t2 = contact_tangents(N.reshape(-1, 3))
    t1, t2 = t1.reshape(n, k, 3), t2.reshape(n, k, 3)
    r = P - np.asarray(reference_point, dtype=float)
    inv = 1.0 / float(torque_length)  # as WrenchSystem.row_scale: torque rows times 1/λ
    cols = force_directions(model, t1, t2, N)
    dim = model.dim(False)
    G = np.zeros((n, 6, k * dim))
    for j, b in enumerate(cols):  # column j of every contact's force basis
        G[:, :3, j::dim] = b.transpose(0, 2, 1)
        G[:, 3:, j::dim] = inv * np.cross(r, b).transpose(0, 2, 1)
    if not model.has_torsion:
        return G, G
    Gr = G.copy()  # mn is a moment about n: torque row n/λ, and in S G C column scale λ
    Gr[:, 3:, 3::dim] = inv * N.transpose(0, 2, 1)
    G[:, 3:, 3::dim] = Gr[:, 3:, 3::dim] * float(torque_length)
    return Gr, G


def singular_values(G: FloatArray) -> FloatArray:
    """(n, p) singular values of each of (n, p, m) maps, largest first, padded with zeros."""
    n, p, m = G.shape
    sv = np.linalg.svd(G, compute_uv=False)
    if sv.shape[1] < p:
        sv = np.concatenate((sv, np.zeros((n, p - sv.shape[1]))), axis=1)
    return sv


def line_depths(points: FloatArray, normals: FloatArray, mu: float) -> FloatArray:
    """(n,) :func:`graspcli.sampling.screen.line_internal_force_depth` of n two-contact grasps."""
    P = np.asarray(points, dtype=float)
    N = np.asarray(normals, dtype=float)
    N = N / np.linalg.norm(N, axis=-1, keepdims=True)
    d = P[:, 1] - P[:, 0]
    length = np.linalg.norm(d, axis=-1)
    out = np.full(P.shape[0], -np.inf)
    ok = length > 0
    d = d[ok] / length[ok, None]
    cos = np.stack((np.einsum("ij,ij->i", N[ok, 0], d), -np.einsum("ij,ij->i", N[ok, 1], d)), axis=1)
    inside = np.all(cos > 0, axis=1)
    c = cos[inside]
    fn = 2.0 * c / c.sum(axis=1, keepdims=True)
    tan = np.sqrt(np.maximum(1.0 - c**2, 0.0)) / c
    depth = np.full(cos.shape[0], -np.inf)
    depth[inside] = np.min(fn * (1.0 - tan / mu), axis=1)
    out[ok] = depth
    return out


def screen(points: FloatArray, normals: FloatArray, model: ContactModel, mu: float, sv: FloatArray) -> np.ndarray:
    """(n,) int8 verdicts of :func:`graspcli.sampling.screen.closure_screen` over a stack of spatial grasps.

    ``sv`` are the grasp maps' singular values (:func:`singular_values`).
    NOT_CLOSED where the map is rank deficient; CLOSED where two contacts with
    torsion have the line between them inside both cones by SCREEN_MARGIN
    (and full rank); UNDECIDED otherwise.
    """
    model = ContactModel(model)
    p = sv.shape[1]
    top = sv[:, 0]
    full = (top > 0) & (np.sum(sv > RANK_RTOL * top[:, None], axis=1) >= p)
    out = np.where(full, UNDECIDED, NOT_CLOSED).astype(np.int8)
    if np.asarray(points).shape[1] == 2 and model.has_torsion:
        out[full & (line_depths(points, normals, mu) > SCREEN_MARGIN)] = CLOSED
    return out


__all__ = ["CLOSED", "NOT_CLOSED", "UNDECIDED", "grasp_maps", "scaled_grasp_maps", "singular_values", "line_depths", "screen"]
