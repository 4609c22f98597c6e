"""Mesh bodies backed by trimesh (imported only when a mesh is used).

Besides the body protocol, a :class:`MeshBody` answers what contact sampling
needs: area-weighted surface samples, inward normals (per face, or smoothed by
barycentric interpolation of the vertex normals), first hits of rays (embree
through ``embreex`` when installed, trimesh's own intersector otherwise),
closest points and per-vertex curvature. :func:`diagnose` says what a mesh's
defects mean for the numbers computed from it.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from graspcli.typed import ArrayLike, FloatArray, IntArray
from graspcli.tol import DEGENERATE_AREA_RTOL

#: Ray engines: ``embree`` (embreex, float32 BVH traversal, exact float64 hit
#: points on the hit face's plane) and ``triangle`` (trimesh's pure-numpy
#: fallback); ``auto`` takes embree when it can be imported.
RAY_ENGINES = ("auto", "embree", "triangle")

#: Smoothed normals average across edges whose faces meet at less than this
#: angle [rad]: a 64-gon cylinder's sides (5.6°) are smoothed, a box edge or a
#: cylinder's rim (90°) stays a feature edge. 30° is the usual crease angle of
#: mesh normal smoothing in graphics and CAD viewers.
CREASE_ANGLE = np.deg2rad(30.0)


@dataclass(frozen=True)
class MeshDiagnosis:
    """What a mesh's defects mean for the quantities derived from it.

    Attributes
    ----------
    watertight : bool
        Every edge is shared by exactly two faces, consistently wound.
    volume_trusted, com_trusted : bool
        The enclosed volume and the uniform-density centre of mass are exact
        for this triangulation (watertight, outward winding, positive volume).
    degenerate_faces : int
        Faces with (near-)zero area, dropped when the mesh was loaded.
    components : int
        Connected parts (all treated as one rigid body).
    warnings : tuple of str
    """

    watertight: bool
    volume_trusted: bool
    com_trusted: bool
    degenerate_faces: int
    components: int
    warnings: tuple[str, ...]


@dataclass(frozen=True)
class Winding:
    """How :func:`clean_mesh` changed the winding of a mesh's faces; true when it changed any.

    Attributes
    ----------
    inverted : bool
        The whole closed, consistently wound mesh was wound inward (negative
        volume): every face was reversed.
    rewound : int
        Faces wound against their neighbours (the two faces on an edge walk it
        the same way), reversed to agree with the rest of their piece.
    turned : int
        Closed pieces wound consistently but inward, reversed, when another
        piece of the same mesh had to be rewound.
    """

    inverted: bool = False
    rewound: int = 0
    turned: int = 0

    def __bool__(self) -> bool:
        return self.inverted or self.rewound > 0 or self.turned > 0


def mesh_volume(mesh: Any) -> float:
    """trimesh's signed volume [m^3], without the RuntimeWarning its centre of mass raises at zero volume.

    trimesh computes the volume with the centre of mass (the first moments
    over the volume), which divides by zero for a surface enclosing none; the
    result is cached on the mesh, so later reads of ``volume`` or
    ``center_mass`` do not warn either.
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        return float(mesh.volume)


@dataclass(frozen=True)
class _Orientation:
    """The faces' pieces and the two windings each piece can take (see :func:`_orientation`)."""

    piece: IntArray  # (n_f,) connected piece of each face, across edges shared by two faces
    other: np.ndarray  # (n_f,) bool: winds against its piece's first face (reversing these makes the piece agree)
    disagree: np.ndarray  # (pieces,) bool: some edge of the piece is walked the same way by its two faces
    one_sided: np.ndarray  # (pieces,) bool: no winding of the piece agrees on every edge (a Möbius strip)
    closed: np.ndarray  # (pieces,) bool: every edge of the piece is on two of its faces


def _orientation(mesh: Any) -> _Orientation:
    """Which faces must be reversed for each piece of ``mesh`` to be consistently wound.

    Two faces sharing an edge agree when they walk it in opposite
    directions. Each face gets two nodes, one per winding; an agreeing pair
    joins like windings, a disagreeing pair opposite ones. In the connected
    components of that doubled graph a face's two windings fall apart when
    its piece can be wound consistently (the component of its first face's
    own winding holds the faces wound as that one), and together when no
    winding of the piece agrees everywhere (a one-sided surface). Edges on
    more than two faces join nothing, as in trimesh's own winding check.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    F = np.asarray(mesh.faces, dtype=np.int64)
    nf = len(F)
    adj = np.asarray(mesh.face_adjacency, dtype=np.int64).reshape(-1, 2)
    edge = np.asarray(mesh.face_adjacency_edges, dtype=np.int64).reshape(-1, 2)

    def forward(f: IntArray) -> np.ndarray:  # face f walks the shared edge from edge[:, 0] to edge[:, 1]
        T = F[f]
        at = np.argmax(T == edge[:, :1], axis=1)
        return T[np.arange(len(f)), (at + 1) % 3] == edge[:, 1]

    agree = forward(adj[:, 0]) != forward(adj[:, 1])
    a, b = adj[:, 0], adj[:, 1]
    rows = np.concatenate((a, a + nf))
    cols = np.concatenate((np.where(agree, b, b + nf), np.where(agree, b + nf, b)))
    doubled = coo_matrix((np.ones(rows.size, dtype=np.int8), (rows, cols)), shape=(2 * nf, 2 * nf))
    _, lab = connected_components(doubled, directed=False)
    plain = coo_matrix((np.ones(a.size, dtype=np.int8), (a, b)), shape=(nf, nf))
    count, piece = connected_components(plain, directed=False)
    first = np.full(count, nf, dtype=np.int64)
    np.minimum.at(first, piece, np.arange(nf))
    other = lab[:nf] != lab[first[piece]]
    disagree = np.zeros(count, dtype=bool)
    disagree[piece[a[~agree]]] = True
    one_sided = np.zeros(count, dtype=bool)
    one_sided[piece[lab[:nf] == lab[nf:]]] = True
    # closed: each edge of the piece's faces is on exactly two of them
    e = np.sort(np.stack((F, np.roll(F, -1, axis=1)), axis=2).reshape(-1, 2), axis=1)
    nv = max(len(mesh.vertices), 1)
    closed = np.ones(count, dtype=bool)
    if count * nv * nv < 2**62:  # one int64 per (piece, edge): a flat sort, far faster than rows
        keys, times = np.unique((np.repeat(piece, 3) * nv + e[:, 0]) * nv + e[:, 1], return_counts=True)
        closed[keys[times != 2] // (nv * nv)] = False
    else:  # pragma: no cover - beyond two billion vertices
        rows, times = np.unique(np.column_stack((np.repeat(piece, 3), e)), axis=0, return_counts=True)
        closed[rows[times != 2, 0]] = False
    return _Orientation(piece, other, disagree, one_sided, closed)


def _rewind(mesh: Any) -> Winding:
    """Make each piece of ``mesh`` consistently wound, in place, turning closed pieces outward.

    A closed piece takes the winding of positive volume (its normals then
    point out, whichever winding most of its faces had in the file); an open
    piece, which has no inside, keeps the winding of most of its area. Closed
    pieces already consistent but inward are turned outward too (the whole
    mesh's volume sign would otherwise undo the repaired pieces). A piece no
    winding of which agrees on every edge (one-sided: a Möbius strip, a
    projective plane) is left as read; :func:`diagnose` says its normals may
    be wrong (it is kept rather than refused: a fold of a few faces in a
    large scan should not cost the whole object, and the warning names the
    faces' count so the user can judge).
    """
    o = _orientation(mesh)
    F = np.asarray(mesh.faces, dtype=np.int64)
    area = np.asarray(mesh.area_faces, dtype=float)
    V = np.asarray(mesh.vertices, dtype=float)
    T = V[F] - V.mean(axis=0)
    det = np.einsum("ij,ij->i", T[:, 0], np.cross(T[:, 1], T[:, 2]))  # six times the signed volume of each face's cone
    count = len(o.disagree)
    sign = np.where(o.other, -1.0, 1.0)
    vol = np.bincount(o.piece, weights=sign * det, minlength=count)  # with the faces in ``other`` reversed
    area_other = np.bincount(o.piece, weights=np.where(o.other, area, 0.0), minlength=count)
    area_all = np.bincount(o.piece, weights=area, minlength=count)
    # reverse the faces in ``other`` (keep = True) or the others (keep = False)
    keep = np.where(o.closed & (vol != 0), vol > 0, area_other <= area_all - area_other)
    reverse = np.where(keep[o.piece], o.other, ~o.other) & ~o.one_sided[o.piece]
    if not reverse.any():
        return Winding()
    rewound_piece = o.disagree & ~o.one_sided
    rewound = int(np.count_nonzero(reverse & rewound_piece[o.piece]))
    turned = int(np.count_nonzero(np.bincount(o.piece[reverse & ~rewound_piece[o.piece]], minlength=count)))
    F[reverse] = F[reverse][:, ::-1]
    mesh.faces = F
    return Winding(rewound=rewound, turned=turned)


def diagnose(mesh: Any, *, label: str = "mesh", degenerate_faces: int = 0, flipped: bool | Winding = False) -> MeshDiagnosis:
    """Check a (scaled, cleaned) trimesh and word its defects for users.

    ``degenerate_faces`` and ``flipped`` say what :func:`clean_mesh` changed
    (``flipped`` a :class:`Winding`, or true for a whole mesh inverted).
    ``watertight`` needs every edge on two faces *and* the two faces on each
    edge to walk it in opposite directions: trimesh's ``is_watertight``
    counts faces only, and a closed surface wound inconsistently has no
    trustworthy inside (its volume, centre of mass and inward normals).
    """
    warnings: list[str] = []
    closed = bool(mesh.is_watertight)
    consistent = bool(mesh.is_winding_consistent)  # cached by trimesh with is_watertight: no further pass
    watertight = closed and consistent
    volume_ok = watertight and mesh_volume(mesh) > 0
    winding = flipped if isinstance(flipped, Winding) else Winding(inverted=bool(flipped))
    if degenerate_faces:
        warnings.append(f"{label}: dropped {degenerate_faces} degenerate (zero-area) faces")
    if winding.inverted:
        warnings.append(f"{label}: faces were wound inward (negative volume); the winding was flipped so normals point out")
    if winding.rewound:
        warnings.append(f"{label}: {winding.rewound} faces were wound against their neighbours and were flipped "
                        "(the file's winding is inconsistent)")
    if winding.turned:
        warnings.append(f"{label}: {winding.turned} closed piece{'s were' if winding.turned > 1 else ' was'} wound inward "
                        "(negative volume); the winding was flipped so normals point out")
    if not consistent and len(mesh.faces):
        o = _orientation(mesh)
        odd = int(np.count_nonzero(o.one_sided[o.piece]))
        also = "; its volume and centre of mass cannot be trusted" if closed else ""
        if odd:
            warnings.append(
                f"{label}: the winding of {odd} of {len(mesh.faces)} faces cannot be made consistent (they lie on a "
                "one-sided surface, like a Möbius strip): which side is inside is unknown there, so their normals "
                f"may point out of the object and contacts on them cannot be trusted{also}")
        else:  # not cleaned by clean_mesh
            warnings.append(f"{label}: its faces are wound inconsistently (some wound against their neighbours), "
                            f"so some normals point out of the object{also}")
    if not closed:
        warnings.append(
            f"{label} is not watertight: its volume and centre of mass cannot be trusted (the area centroid is used); "
            "set object.center_of_mass and check sampled contacts near holes"
        )
    elif consistent and not volume_ok:
        warnings.append(f"{label} encloses no volume: its volume and centre of mass cannot be trusted")
    try:
        parts = int(len(mesh.split(only_watertight=False)))
    except Exception:  # pragma: no cover - graph libraries missing: not worth failing a load
        parts = 1
    if parts > 1:
        warnings.append(f"{label} has {parts} disconnected parts, treated as one rigid body")
    return MeshDiagnosis(watertight, volume_ok, volume_ok, degenerate_faces, parts, tuple(warnings))


def clean_mesh(mesh: Any) -> tuple[Any, int, Winding]:
    """Drop degenerate faces and make the winding consistent and outward, in place.

    Faces wound against their neighbours are reversed to agree, each closed
    piece is wound outward and each open piece keeps the winding of most of
    its area (:func:`_rewind`); a consistently wound closed mesh of negative
    volume is inverted. A consistently wound mesh is checked at no cost
    beyond trimesh's ``is_watertight`` (which finds the winding consistency
    in the same pass) and is otherwise left exactly as it was.

    Returns ``(mesh, dropped_faces, winding)``; ``winding`` (a
    :class:`Winding`) is true when any face was reversed.
    """
    area = np.asarray(mesh.area_faces)
    keep = mesh.nondegenerate_faces() & (area > DEGENERATE_AREA_RTOL * max(float(area.mean()) if area.size else 0.0, 1e-300))
    dropped = int(np.count_nonzero(~keep))
    if dropped and np.any(keep):
        mesh.update_faces(keep)
        mesh.remove_unreferenced_vertices()
    winding = Winding()
    if len(mesh.faces) and not mesh.is_winding_consistent:
        winding = _rewind(mesh)
    elif mesh.is_watertight and mesh_volume(mesh) < 0:
        mesh.invert()
        winding = Winding(inverted=True)
    return mesh, dropped, winding


@dataclass(frozen=True)
class MeshBody:
    """A triangle mesh body in its own frame [m].

    Attributes
    ----------
    mesh : trimesh.Trimesh
        Already scaled to metres.
    source : str
        Where it came from (for reports).
    warnings : tuple of str
        What cannot be trusted (e.g. COM of a mesh that is not watertight).
    """

    mesh: Any
    source: str = ""
    scale: float = 1.0  # file units → metres, already applied to ``mesh``
    warnings: tuple[str, ...] = field(default=())
    dim: int = 3
    pieces: dict | None = None  # the ``pieces`` record of a merged multi-piece mesh (:mod:`.pieces`)
    solid: Any = None  # closed pieces deciding containment when the surface kept is not closed
    origin: dict | None = None  # where the mesh came from, when not a plain file (e.g. a URDF link)
    files: tuple[str, ...] = ()  # every file read (URDF and meshes), for the report's hashes
    #: (path, sha256) of every file read, of the very bytes parsed (a file replaced since has another digest): what
    #: the run record holds, so ``--resume`` compares the files with what the results were computed on
    digests: tuple[tuple[str, str], ...] = ()

    @property
    def kind(self) -> str:
        return "mesh"

    @property
    def watertight(self) -> bool:
        """Closed (every edge on two faces) and consistently wound (:func:`diagnose`)."""
        return bool(self.mesh.is_watertight) and bool(self.mesh.is_winding_consistent)

    @property
    def centroid(self) -> FloatArray:
        """Centre of mass at uniform density; the area centroid if not watertight."""
        m = self.mesh
        if self.watertight and mesh_volume(m) > 0:
            return np.asarray(m.center_mass, dtype=float)
        return np.asarray(m.triangles_center.T @ m.area_faces / m.area, dtype=float)

    @property
    def diagonal(self) -> float:
        return float(np.linalg.norm(self.mesh.extents))

    @property
    def volume(self) -> float:
        return mesh_volume(self.mesh) if self.watertight else float("nan")

    def surface_distance(self, points: ArrayLike) -> FloatArray:
        import trimesh

        p = np.atleast_2d(np.asarray(points, dtype=float))
        _, dist, _ = trimesh.proximity.closest_point(self.mesh, p)
        return np.asarray(dist, dtype=float)

    def closest_points(self, points: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Nearest surface points (n, 3) [m] and the outward unit normals of their faces (n, 3)."""
        import trimesh

        p = np.atleast_2d(np.asarray(points, dtype=float))
        q, _, tri = trimesh.proximity.closest_point(self.mesh, p)
        return np.asarray(q, dtype=float), np.asarray(self.mesh.face_normals[tri], dtype=float)

    def max_distance(self, point: ArrayLike) -> float:
        # the farthest point of a triangle mesh from any point is a vertex
        return float(np.max(np.linalg.norm(self.mesh.vertices - np.asarray(point, dtype=float), axis=1)))

    def describe(self) -> dict:
        out = {
            "mesh": self.source,
            "scale": self.scale,
            "faces": int(len(self.mesh.faces)),
            "watertight": self.watertight,
        }
        if self.origin is not None:
            out.update(self.origin)
        if self.pieces is not None:
            out["pieces"] = dict(self.pieces)
        return out

    def solid_contains(self, points: ArrayLike) -> np.ndarray | None:
        """(n,) bool: inside the solid (the union of a multi-piece mesh); None when the surface bounds none."""
        from graspcli.geometry.pieces import solid_contains

        return solid_contains(self.mesh, points, self.solid)

    # -- contact sampling --------------------------------------------------
    @cached_property
    def inward_face_normals(self) -> FloatArray:
        """(n_f, 3) unit normals of the faces pointing into the body."""
        n = -np.asarray(self.mesh.face_normals, dtype=float)
        n.setflags(write=False)
        return n

    @cached_property
    def shape_operators(self) -> FloatArray:
        """Per-vertex shape operators (n_v, 3, 3) [1/m]; see :func:`~graspcli.geometry.surface.vertex_shape_operators`."""
        from graspcli.geometry.surface import vertex_shape_operators

        m = self.mesh
        S = vertex_shape_operators(m.vertices, m.faces, m.vertex_normals, m.face_normals)
        S.setflags(write=False)
        return S

    def sample_surface(self, rng: np.random.Generator, n: int) -> tuple[FloatArray, IntArray]:
        """``n`` points uniform by area: ((n, 3) points [m], (n,) face indices).

        Faces are drawn with probability proportional to area and points
        uniformly inside them (the square-root trick), from ``rng`` alone, so
        the same generator state gives the same points on every machine.
        """
        m = self.mesh
        cdf = np.cumsum(np.asarray(m.area_faces, dtype=float))
        face = np.minimum(np.searchsorted(cdf, rng.random(n) * cdf[-1], side="right"), len(cdf) - 1)
        r1, r2 = rng.random(n), rng.random(n)
        s = np.sqrt(r1)
        w = np.stack((1.0 - s, s * (1.0 - r2), s * r2), axis=1)
        tri = np.asarray(m.triangles, dtype=float)[face]
        return np.einsum("nj,nji->ni", w, tri), face.astype(np.int64)

    @cached_property
    def corner_normals(self) -> FloatArray:
        """(n_f, 3, 3) outward normals at each face's corners, smoothed up to feature edges.

        The normal at corner (f, v) is the mean of the normals of the faces
        around v that meet f at less than :data:`CREASE_ANGLE`, weighted by
        their angle at v (Thürmer & Wüthrich's weights, exact for a prism's
        sides however they are split), so a tessellated curve is smoothed and
        a box edge or a cylinder rim stays sharp.
        """
        m = self.mesh
        F = np.asarray(m.faces, dtype=np.int64)
        fn = np.asarray(m.face_normals, dtype=float)
        nbr = np.asarray(m.vertex_faces, dtype=np.int64)[F]  # (n_f, 3, degree), −1 padded
        valid = nbr >= 0
        g = np.where(valid, nbr, 0)
        nb = fn[g]
        close = np.einsum("fcdi,fi->fcd", nb, fn) >= np.cos(CREASE_ANGLE)
        at_v = F[g] == F[:, :, None, None]  # which corner of the neighbour is this vertex
        angle = np.sum(np.asarray(m.face_angles, dtype=float)[g] * at_v, axis=3)
        w = np.where(valid & close, angle, 0.0)
        out = np.einsum("fcd,fcdi->fci", w, nb)
        out /= np.linalg.norm(out, axis=2, keepdims=True)
        out.setflags(write=False)
        return out

    def inward_normals(self, face: ArrayLike, points: ArrayLike | None = None, *, smooth: bool = False) -> FloatArray:
        """Inward unit normals at points on faces ``face`` (n,).

        ``smooth`` interpolates the face's :attr:`corner_normals` with the
        points' barycentric coordinates, which suits tessellated curved
        surfaces; otherwise each point takes its face's normal.
        """
        face = np.asarray(face, dtype=np.int64)
        if not smooth:
            return self.inward_face_normals[face]
        if points is None:
            raise ValueError("smoothed normals need the points as well as the faces")
        from graspcli.geometry.surface import barycentric

        m = self.mesh
        F = np.asarray(m.faces)[face]
        w = barycentric(np.asarray(m.vertices, dtype=float)[F], np.atleast_2d(np.asarray(points, dtype=float)))
        n = -np.einsum("nj,nji->ni", w, self.corner_normals[face])
        return n / np.linalg.norm(n, axis=1, keepdims=True)

    @staticmethod
    def ray_engine(engine: str = "auto") -> str:
        """The engine ``engine`` stands for: ``auto`` is ``embree`` when embreex imports."""
        if engine not in RAY_ENGINES:
            raise ValueError(f"unknown ray engine {engine!r}; expected one of {', '.join(RAY_ENGINES)}")
        if engine != "auto":
            return engine
        try:
            import embreex  # noqa: F401
        except ImportError:
            return "triangle"
        return "embree"

    def intersector(self, engine: str = "auto") -> Any:
        """trimesh's ray intersector for ``engine`` (see :data:`RAY_ENGINES`), built once."""
        engine = self.ray_engine(engine)
        cache = self.__dict__.setdefault("_intersectors", {})
        if engine not in cache:
            if engine == "embree":
                from trimesh.ray.ray_pyembree import RayMeshIntersector
            else:
                from trimesh.ray.ray_triangle import RayMeshIntersector
            cache[engine] = RayMeshIntersector(self.mesh)
        return cache[engine]

    def first_hits(
        self, origins: ArrayLike, directions: ArrayLike, *, engine: str = "auto"
    ) -> tuple[np.ndarray, FloatArray, IntArray]:
        """First surface hit ahead of each ray's origin (t > 0).

        Returns ``(hit (n,) bool, points (n, 3) [m], faces (n,) int)``; rows
        without a hit hold NaN points and face −1. Hit points are computed in
        float64 on the plane of the hit face, so they lie on the surface.
        trimesh's fallback intersector also reports hits up to 1e-6 m *behind*
        an origin, so it is asked for every hit and the first ahead is kept.
        A ray without a direction (a zero or non-finite vector, e.g. the
        normal of a face too small to have one) hits nothing.
        """
        o = np.atleast_2d(np.asarray(origins, dtype=float))
        d = np.atleast_2d(np.asarray(directions, dtype=float))
        length = np.linalg.norm(d, axis=1, keepdims=True)
        aimed = np.isfinite(length[:, 0]) & (length[:, 0] > 0)
        n = o.shape[0]
        pts = np.full((n, 3), np.nan)
        faces = np.full(n, -1, dtype=np.int64)
        if n == 0 or not aimed.any():
            return np.zeros(n, dtype=bool), pts, faces
        every = bool(aimed.all())
        if every:
            d = d / length
        else:  # the rays with a direction only, numbered as given
            rows = np.flatnonzero(aimed)
            o, d = o[rows], d[rows] / length[rows]
        engine = self.ray_engine(engine)
        tri, ray, loc = self.intersector(engine).intersects_id(
            o, d, multiple_hits=engine != "embree", return_locations=True)
        tri, ray, loc = np.asarray(tri, dtype=np.int64), np.asarray(ray, dtype=np.int64), np.asarray(loc, dtype=float)
        if ray.size:
            t = np.einsum("ij,ij->i", loc - o[ray], d[ray])
            ahead = t > 0
            tri, ray, loc, t = tri[ahead], ray[ahead], loc[ahead], t[ahead]
        if ray.size:
            order = np.lexsort((t, ray))
            first = order[np.r_[True, ray[order][1:] != ray[order][:-1]]]
            at = ray[first] if every else rows[ray[first]]
            pts[at] = loc[first]
            faces[at] = tri[first]
        return faces >= 0, pts, faces

    def nearest_faces(self, points: ArrayLike) -> tuple[FloatArray, FloatArray, IntArray]:
        """Nearest surface points with their faces: ((n, 3) points [m], (n,) distances [m], (n,) faces).

        :meth:`closest_points` is the body protocol's form (points and normals).
        """
        import trimesh

        p = np.atleast_2d(np.asarray(points, dtype=float))
        q, dist, face = trimesh.proximity.closest_point(self.mesh, p)
        return np.asarray(q, dtype=float), np.asarray(dist, dtype=float), np.asarray(face, dtype=np.int64)

    def contains(self, points: ArrayLike) -> np.ndarray:
        """(n,) bool: inside the closed surface (meaningful for watertight meshes only)."""
        return np.asarray(self.mesh.contains(np.atleast_2d(np.asarray(points, dtype=float))), dtype=bool)
