"""Drawing geometry in closed form: true friction cones, shading, coarse meshes.

Primitive surfaces come from :mod:`graspcli.geometry.primitives` (each
shape's ``polygons()``), the one home of each shape.

Pure numpy (no matplotlib, no files), so every shape a picture shows can be
checked against its definition: a cone vertex satisfies ‖f_t‖ = mu·f_n
exactly, a sphere vertex lies at its radius, a box face on its plane.

Polygons are returned as ``(k, m, 3)`` float arrays of k polygons with m
vertices each, in the body frame [m].
"""
from __future__ import annotations

import math

import numpy as np

from graspcli.contact.frames import contact_frame, unit
from graspcli.tol import FORCE_BAR_RTOL
from graspcli.typed import ArrayLike, FloatArray

#: Direction *towards* the light, world frame: from the upper front left, as in
#: most CAD viewers, so top faces are brightest and no face of a box is black.
LIGHT = unit([-0.45, -0.6, 0.85])
#: Share of a face's colour that does not depend on the light.
AMBIENT = 0.42


def cluster_mesh(vertices: ArrayLike, faces: ArrayLike, cell: float) -> tuple[FloatArray, np.ndarray]:
    """A coarser triangle mesh for drawing, by vertex clustering (Rossignac & Borrel, 1993).

    Vertices are merged per cube of side ``cell`` [m] into their mean; faces
    that collapse to an edge or a point, and repeated faces, are dropped.
    Winding (hence the side a face's normal points to) is kept.

    Returns
    -------
    vertices : (n', 3) float
    faces : (k', 3) int
    """
    v = np.asarray(vertices, dtype=float)
    f = np.asarray(faces, dtype=np.int64)
    keys = np.floor((v - v.min(axis=0)) / cell).astype(np.int64)
    _, inverse, counts = np.unique(keys, axis=0, return_inverse=True, return_counts=True)
    inverse = inverse.reshape(-1)
    merged = np.zeros((len(counts), 3))
    np.add.at(merged, inverse, v)
    merged /= counts[:, None]
    g = inverse[f]
    g = g[(g[:, 0] != g[:, 1]) & (g[:, 1] != g[:, 2]) & (g[:, 0] != g[:, 2])]
    _, first = np.unique(np.sort(g, axis=1), axis=0, return_index=True)
    return merged, g[np.sort(first)]


def drawable_mesh(vertices: ArrayLike, faces: ArrayLike, max_faces: int) -> tuple[FloatArray, np.ndarray]:
    """The mesh itself when it has at most ``max_faces`` faces, else a clustered copy with at most that many.

    The cell starts at 1/200 of the bounding-box diagonal and grows until the
    face count fits (a surface's face count falls with the square of the cell).
    """
    v = np.asarray(vertices, dtype=float)
    f = np.asarray(faces, dtype=np.int64)
    if len(f) <= max_faces:
        return v, f
    diagonal = float(np.linalg.norm(v.max(axis=0) - v.min(axis=0)))
    cell = diagonal / 200.0
    while True:
        cv, cf = cluster_mesh(v, f, cell)
        if len(cf) <= max_faces:
            return cv, cf
        cell *= max(1.1, math.sqrt(len(cf) / max_faces))


def cone_polygons(apex: ArrayLike, axis: ArrayLike, mu: float, height: float, n: int = 32) -> FloatArray:
    """The true (circular) friction cone ``‖f_t‖ ≤ mu·f_n`` as triangles ``(n, 3, 3)``.

    The cone has its apex at ``apex`` [m] and opens along ``axis`` (need not
    be unit) to ``height`` [m] along the axis; the rim has radius mu·height.
    Every vertex v satisfies ‖(v − apex)_t‖ = mu·(v − apex)·axis: the
    surface drawn is the boundary of the exact cone of contract §1, not a
    linearised pyramid.
    """
    R = contact_frame(axis)
    t = np.linspace(0.0, 2.0 * np.pi, n + 1)
    rim = height * (R[:, 2][None, :] + mu * (np.cos(t)[:, None] * R[:, 0] + np.sin(t)[:, None] * R[:, 1]))
    apex = np.asarray(apex, dtype=float)
    return np.stack((np.broadcast_to(apex, (n, 3)), apex + rim[:-1], apex + rim[1:]), axis=1)


def planar_wedge(apex: ArrayLike, axis: ArrayLike, mu: float, height: float) -> FloatArray:
    """The planar friction cone ``|f_t| ≤ mu·f_n`` as a triangle (3, 2) [m]."""
    n = unit(axis)
    t = np.array([-n[1], n[0]])
    apex = np.asarray(apex, dtype=float)
    return np.array([apex, apex + height * (n + mu * t), apex + height * (n - mu * t)])


def polygon_normals(polys: FloatArray) -> FloatArray:
    """Unit normals ``(k, 3)`` of planar polygons from the cross product of their diagonals.

    Degenerate polygons (zero area) get a zero normal.
    """
    d1 = polys[:, 2] - polys[:, 0]
    d2 = polys[:, 3] - polys[:, 1] if polys.shape[1] > 3 else polys[:, 2] - polys[:, 1]
    n = np.cross(d1, d2) if polys.shape[1] > 3 else np.cross(polys[:, 1] - polys[:, 0], polys[:, 2] - polys[:, 0])
    norm = np.linalg.norm(n, axis=1, keepdims=True)
    return np.divide(n, norm, out=np.zeros_like(n), where=norm > 0)


def shade(normals: FloatArray, rgb: ArrayLike, alpha: float = 1.0, light: ArrayLike = LIGHT) -> FloatArray:
    """Lambert face colours ``(k, 4)`` RGBA for faces with unit ``normals`` (k, 3).

    Two-sided (|n·l|), so the shading does not depend on a mesh's winding.
    """
    rgb = np.asarray(rgb, dtype=float)[:3]
    lit = AMBIENT + (1.0 - AMBIENT) * np.abs(normals @ np.asarray(light, dtype=float))
    out = np.empty((len(normals), 4))
    out[:, :3] = np.clip(lit[:, None] * rgb[None, :], 0.0, 1.0)
    out[:, 3] = alpha
    return out


def force_scale(magnitudes: ArrayLike, length: float) -> tuple[float, float]:
    """A force-arrow scale: ``(metres per newton, newtons of the scale bar)``.

    The scale bar is the smallest of 1, 2, 5 × 10^k newtons not below the
    largest force and is drawn ``length`` [m] long, so every arrow is at most
    that long and arrows of different contacts compare by length. No forces
    (or all zero) give 1 N per ``length``.
    """
    m = np.asarray(magnitudes, dtype=float)
    fmax = float(np.max(m)) if m.size else 0.0
    if not (fmax > 0 and math.isfinite(fmax)):
        return length, 1.0
    decade = 10.0 ** math.floor(math.log10(fmax))
    bar = next(k * decade for k in (1.0, 2.0, 5.0, 10.0) if k * decade >= fmax * (1.0 - FORCE_BAR_RTOL))
    return length / bar, bar
