"""Objects shipped as several closed pieces: the surface of their union.

Collision meshes of robotics datasets are often convex decompositions
(V-HACD and the like): closed pieces that touch or overlap, written as one
file. Part of their triangle area is then *inside* the solid, where no finger
can touch it. :func:`union_of_pieces` replaces such a mesh by the boundary of
the union of its pieces:

* with ``manifold3d`` (an exact, robust mesh boolean; Lévy's *Manifold*
  library), the union itself;
* without it, the faces of each piece whose outer side lies inside another
  piece are dropped (a point just outside the face's centroid, tested by the
  generalised winding number of each other piece). Faces partly inside are
  kept or dropped whole, so this is an approximation; it is said in a warning.

Either way the record says how many faces (and how much area) were internal.
Pieces are the connected components of the mesh; pieces whose bounding boxes
are apart are left alone, and so is a mesh of one piece.

The generalised winding number (Jacobson, Kavan & Sorkine-Hornung, "Robust
inside-outside segmentation using generalized winding numbers", SIGGRAPH
2013) sums the signed solid angles of the triangles seen from a point, each
by Van Oosterom & Strackee's formula (IEEE Trans. Biomed. Eng. 30, 1983),
over 4π: 1 inside a closed outward-wound surface, 0 outside, and for a union
of closed pieces the number of pieces containing the point.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from graspcli.tol import PIECE_AREA_RTOL, PIECE_OFFSET_RTOL, PIECE_TOUCH_RTOL, WINDING_INSIDE
from graspcli.typed import ArrayLike, FloatArray

#: Triangle–point pairs evaluated at once by :func:`winding_numbers` (memory ≈ 100 B each).
_WINDING_CHUNK = 1 << 20

UNION_ENGINES = ("auto", "manifold3d", "face-filter")


def winding_numbers(vertices: ArrayLike, faces: ArrayLike, points: ArrayLike) -> FloatArray:
    """Generalised winding number of each point (n, 3) w.r.t. the triangles ``faces`` [-]."""
    V = np.asarray(vertices, dtype=float)
    T = V[np.asarray(faces, dtype=np.int64)]  # (f, 3, 3)
    P = np.atleast_2d(np.asarray(points, dtype=float))
    out = np.zeros(P.shape[0])
    if T.shape[0] == 0 or P.shape[0] == 0:
        return out
    step = max(1, _WINDING_CHUNK // T.shape[0])
    for lo in range(0, P.shape[0], step):
        p = P[lo: lo + step]
        A = T[None, :, 0, :] - p[:, None, :]
        B = T[None, :, 1, :] - p[:, None, :]
        C = T[None, :, 2, :] - p[:, None, :]
        a, b, c = (np.linalg.norm(X, axis=2) for X in (A, B, C))
        det = np.einsum("pfi,pfi->pf", A, np.cross(B, C))
        den = (a * b * c + np.einsum("pfi,pfi->pf", A, B) * c + np.einsum("pfi,pfi->pf", B, C) * a
               + np.einsum("pfi,pfi->pf", C, A) * b)
        out[lo: lo + step] = np.arctan2(det, den).sum(axis=1) / (2.0 * np.pi)
    return out


@dataclass(frozen=True)
class PieceUnion:
    """The outcome of :func:`union_of_pieces`.

    Attributes
    ----------
    mesh : trimesh.Trimesh
        The object's surface: the union's boundary (or the kept faces).
    pieces : int
        Connected pieces of the input.
    engine : str
        ``manifold3d`` or ``face-filter``; ``none`` when nothing was merged.
    faces_in : int
        Faces of the input.
    internal_faces : int
        Input faces whose outer side lies inside another piece.
    internal_area : float
        Input area not on the union's boundary [m²].
    area_in : float
        Input area [m²].
    solid : trimesh.Trimesh or None
        With ``face-filter``: the input pieces, whose winding number decides
        what is inside the solid (the kept faces are not a closed surface).
    """

    mesh: Any
    pieces: int
    engine: str
    faces_in: int
    internal_faces: int
    internal_area: float
    area_in: float
    solid: Any = None

    @property
    def merged(self) -> bool:
        return self.engine != "none"

    def record(self) -> dict:
        """The report's ``pieces`` block."""
        return {
            "count": self.pieces,
            "union": self.engine,
            "faces_in": self.faces_in,
            "internal_faces": self.internal_faces,
            "internal_area": self.internal_area,
            "internal_area_fraction": self.internal_area / self.area_in if self.area_in > 0 else 0.0,
        }


def _boxes_touch(lo: FloatArray, hi: FloatArray, pad: float) -> bool:
    """Some two of the boxes (k, 3) overlap once grown by ``pad``."""
    k = lo.shape[0]
    for i in range(k):
        for j in range(i + 1, k):
            if np.all(lo[i] - pad <= hi[j]) and np.all(lo[j] - pad <= hi[i]):
                return True
    return False


def internal_face_mask(pieces: list[Any], offset: float) -> np.ndarray:
    """(Σ faces,) bool over the concatenated pieces: the face's outer side is inside another piece.

    A point ``offset`` [m] outside each face's centroid (along its outward
    normal) is tested against the other pieces whose bounding box holds it.
    """
    masks = []
    for i, a in enumerate(pieces):
        probe = np.asarray(a.triangles_center, dtype=float) + offset * np.asarray(a.face_normals, dtype=float)
        inside = np.zeros(len(probe), dtype=bool)
        for j, b in enumerate(pieces):
            if j == i:
                continue
            lo, hi = b.bounds
            cand = np.flatnonzero(np.all((probe >= lo - offset) & (probe <= hi + offset), axis=1) & ~inside)
            if cand.size:
                inside[cand] |= winding_numbers(b.vertices, b.faces, probe[cand]) > WINDING_INSIDE
        masks.append(inside)
    return np.concatenate(masks) if masks else np.zeros(0, dtype=bool)


def separate_pieces(raw: Any) -> Any:
    """The closed pieces of an unprocessed mesh, by the file's own vertex indices; None if it has none.

    trimesh merges coincident vertices when it processes a mesh, so pieces
    that touch at shared vertices (the hulls of a convex decomposition meet
    on their cut planes) join into one non-manifold part. Files that index
    each piece's vertices apart (OBJ, PLY, OFF, GLB) still tell them apart:
    each connected component of the raw faces is processed on its own, and
    if every one is then closed, their concatenation (vertices kept apart) is
    returned. A triangle soup (STL: no shared indices) has no such pieces.
    """
    import trimesh

    F = np.asarray(raw.faces)
    if len(F) < 8 or len(raw.vertices) >= 3 * len(F):  # a soup, or too small for two closed pieces
        return None
    labels = trimesh.graph.connected_component_labels(raw.face_adjacency, node_count=len(F))
    count = int(labels.max()) + 1 if labels.size else 0
    if count < 2 or count > len(F) // 4:  # a closed triangle mesh has at least 4 faces
        return None
    pieces = []
    for k in range(count):
        sub = F[labels == k]
        used = np.unique(sub)
        remap = np.full(len(raw.vertices), -1, dtype=np.int64)
        remap[used] = np.arange(used.size)
        piece = trimesh.Trimesh(np.asarray(raw.vertices)[used], remap[sub], process=True)
        if not piece.is_watertight:
            return None
        pieces.append(piece)
    return trimesh.util.concatenate(pieces)


def manifold_union(parts: list[Any]) -> Any:
    """The union of closed trimesh ``parts`` by manifold3d, in float64 where it can.

    trimesh's own manifold engine passes float32 vertices; manifold3d's
    ``Mesh64`` keeps the input's float64 coordinates, so faces of the union
    lie exactly on the pieces' planes.
    """
    import manifold3d as m3
    import trimesh

    mesh64 = getattr(m3, "Mesh64", None)
    if mesh64 is None:  # pragma: no cover - manifold3d before Mesh64
        return trimesh.boolean.union(parts, engine="manifold")
    solids = [m3.Manifold(mesh64(vert_properties=np.asarray(p.vertices, dtype=np.float64),
                                 tri_verts=np.asarray(p.faces, dtype=np.uint64))) for p in parts]
    out = m3.Manifold.batch_boolean(solids, m3.OpType.Add).to_mesh64()
    V = np.asarray(out.vert_properties, dtype=float)[:, :3]
    return trimesh.Trimesh(V, np.asarray(out.tri_verts, dtype=np.int64), process=False)


def manifold_available() -> bool:
    try:
        import manifold3d  # noqa: F401
    except ImportError:
        return False
    return True


def union_of_pieces(mesh: Any, *, engine: str = "auto") -> PieceUnion:
    """The boundary of the union of ``mesh``'s connected pieces (see the module docstring).

    A mesh of one piece, or of pieces whose bounding boxes are apart, comes
    back as it is (``engine`` ``none``). ``engine`` ``auto`` takes
    ``manifold3d`` when it imports and every piece is closed, else
    ``face-filter``.

    Raises
    ------
    ValueError
        For an unknown ``engine``.
    """
    import trimesh

    if engine not in UNION_ENGINES:
        raise ValueError(f"unknown union engine {engine!r}; expected one of {', '.join(UNION_ENGINES)}")
    area_in = float(mesh.area)
    faces_in = int(len(mesh.faces))
    keep = PieceUnion(mesh, 1, "none", faces_in, 0, 0.0, area_in)
    try:
        parts = list(mesh.split(only_watertight=False))
    except Exception:  # pragma: no cover - graph libraries missing
        return keep
    if len(parts) < 2:
        return keep
    diag = float(np.linalg.norm(mesh.extents))
    lo = np.array([p.bounds[0] for p in parts])
    hi = np.array([p.bounds[1] for p in parts])
    keep = PieceUnion(mesh, len(parts), "none", faces_in, 0, 0.0, area_in)
    if not _boxes_touch(lo, hi, PIECE_TOUCH_RTOL * diag):
        return keep
    for p in parts:  # each piece wound outward, as a closed solid should be
        with np.errstate(divide="ignore", invalid="ignore"):  # a flat piece's zero volume: trimesh's COM divides by it
            inward = p.is_watertight and float(p.volume) < 0
        if inward:
            p.invert()
    cat = trimesh.util.concatenate(parts)
    internal = internal_face_mask(parts, PIECE_OFFSET_RTOL * diag)
    closed = all(p.is_watertight for p in parts)
    use = engine
    if use == "auto":
        use = "manifold3d" if closed and manifold_available() else "face-filter"
    union = None
    if use == "manifold3d":
        try:
            union = manifold_union(parts)
        except Exception:  # manifold3d refuses input it cannot make a manifold of: filter faces instead
            union = None
        if union is not None and not (union.is_watertight and len(union.faces)):
            union = None
    if union is not None:
        lost = max(area_in - float(union.area), 0.0)
        if not internal.any() and lost <= PIECE_AREA_RTOL * area_in:
            return keep  # the boxes overlap but the pieces do not: nothing is inside
        return PieceUnion(union, len(parts), "manifold3d", faces_in, int(internal.sum()), lost, area_in)
    if not internal.any():
        return keep
    kept = cat.copy()
    kept.update_faces(~internal)
    kept.remove_unreferenced_vertices()
    lost = float(np.asarray(cat.area_faces)[internal].sum())
    return PieceUnion(kept, len(parts), "face-filter", faces_in, int(internal.sum()), lost, area_in, solid=cat)


def solid_contains(body_mesh: Any, points: ArrayLike, solid: Any = None) -> np.ndarray | None:
    """(n,) bool: the points lie inside the solid, or None when the surface bounds no solid.

    ``solid`` (closed pieces) is decided by winding number; a watertight
    ``body_mesh`` by trimesh's ray containment test.
    """
    P = np.atleast_2d(np.asarray(points, dtype=float))
    if solid is not None:
        return winding_numbers(solid.vertices, solid.faces, P) > WINDING_INSIDE
    if body_mesh.is_watertight:
        return np.asarray(body_mesh.contains(P), dtype=bool)
    return None
