"""Contact frames: the contract's tangent rule, implemented once.

Spatial: z along the inward normal n; ``t1 = normalize(e × n)`` where e is the
world axis least aligned with n (smallest |e·n|, the first of x, y, z on ties);
``t2 = n × t1``. Planar: ``t = ẑ × n = (-ny, nx)``.
"""
from __future__ import annotations

import math

import numpy as np

from graspcli.tol import ZERO_NORMAL
from graspcli.typed import ArrayLike, FloatArray


def unit(v: ArrayLike) -> FloatArray:
    """``v / ‖v‖``; raises ValueError on a (near-)zero vector."""
    v = np.asarray(v, dtype=float)
    x = v.ravel()
    n = math.sqrt(x.dot(x))  # np.linalg.norm's own arithmetic (the same float), without its per-call overhead
    if not math.isfinite(n) or n <= ZERO_NORMAL:
        raise ValueError(f"expected a non-zero vector, got {v.tolist()}")
    return v / n


def contact_frame(normal: ArrayLike) -> FloatArray:
    """Rotation ``R = [t1 t2 n]`` (3, 3) of a spatial contact frame.

    Parameters
    ----------
    normal : (3,) float
        Inward normal (need not be unit) [-].

    Returns
    -------
    (3, 3) float
        Columns t1, t2, n: a right-handed orthonormal frame with z = n.
    """
    n = unit(normal)
    nl = n.tolist()
    a = [abs(c) for c in nl]
    e = [0.0, 0.0, 0.0]
    e[a.index(min(a))] = 1.0  # the first index on ties, as argmin
    # scalar cross products: a frame is built per contact, where np.cross's per-call overhead is most of the cost
    t1 = unit(_cross(e, nl)).tolist()
    t2 = _cross(nl, t1)
    return np.array([[t1[0], t2[0], nl[0]], [t1[1], t2[1], nl[1]], [t1[2], t2[2], nl[2]]])


def _cross(a: list[float], b: list[float]) -> list[float]:
    """``a × b`` of two 3-vectors, each coordinate as np.cross computes it (a product, minus a product)."""
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def contact_tangents(normals: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """The tangents ``(t1, t2)`` of many spatial contact frames at once: :func:`contact_frame`'s rule over rows.

    Parameters
    ----------
    normals : (n, 3) float
        Unit inward normals [-] (not renormalised: callers pass unit rows).

    Returns
    -------
    t1, t2 : (n, 3) float
        ``t1 = normalize(e × n)`` with e the world axis least aligned with
        each row (the first on ties), ``t2 = n × t1``.
    """
    N = np.asarray(normals, dtype=float)
    k = np.argmin(np.abs(N), axis=1)  # argmin returns the first index on ties
    e = np.zeros_like(N)
    e[np.arange(N.shape[0]), k] = 1.0
    c = np.cross(e, N)
    norm = np.linalg.norm(c, axis=-1)
    t1 = c / np.where(norm > 0, norm, 1.0)[..., None]
    return t1, np.cross(N, t1)


def planar_contact_frame(normal: ArrayLike) -> FloatArray:
    """Rotation ``R = [t n]`` (2, 2) of a planar contact frame, ``t = ẑ × n``."""
    n = unit(normal)
    return np.array([[-n[1], n[0]], [n[0], n[1]]]).T
