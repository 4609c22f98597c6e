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


def diagnose(mesh: Any, *, label: str = "mesh", degenerate_faces: int = 0, flipped: bool = False) -> MeshDiagnosis:
    """Check a (scaled, cleaned) trimesh and word its defects for users.

    ``degenerate_faces`` and ``flipped`` say what :func:`clean_mesh` changed.
    """
    warnings: list[str] = []
    watertight = bool(mesh.is_watertight)
    volume_ok = watertight and float(mesh.volume) > 0
    if degenerate_faces:
        warnings.append(f"{label}: dropped {degenerate_faces} degenerate (zero-area) faces")
    if flipped:
        warnings.append(f"{label}: faces were wound inward (negative volume); the winding was flipped so normals point out")
    if not watertight:
        warnings.append(
            f"{label} is not watertight: its volume and centre of mass cannot be trusted (the area centroid is used); "
            "set object.center_of_mass and check sampled contacts near holes"
        )
    elif not volume_ok:
        warnings.append(f"{label} encloses no volume: its volume and centre of mass cannot be trusted")
    try:
        parts = int(len(mesh.split(only_watertight=False)))
    except Exception:  # pragma: no cover - graph libraries missing: not worth failing a load
        parts = 1
    if parts > 1:
        warnings.append(f"{label} has {parts} disconnected parts, treated as one rigid body")
    return MeshDiagnosis(watertight, volume_ok, volume_ok, degenerate_faces, parts, tuple(warnings))


def clean_mesh(mesh: Any) -> tuple[Any, int, bool]:
    """Drop degenerate faces and flip an inward-wound closed mesh, in place.

    Returns ``(mesh, dropped_faces, flipped)``.
    """
    area = np.asarray(mesh.area_faces)
    keep = mesh.nondegenerate_faces() & (area > DEGENERATE_AREA_RTOL * max(float(area.mean()) if area.size else 0.0, 1e-300))
    dropped = int(np.count_nonzero(~keep))
    if dropped and np.any(keep):
        mesh.update_faces(keep)
        mesh.remove_unreferenced_vertices()
    flipped = False
    if mesh.is_watertight and float(mesh.volume) < 0:
        mesh.invert()
        flipped = True
    return mesh, dropped, flipped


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
        return bool(self.mesh.is_watertight)

    @property
    def centroid(self) -> FloatArray:
        """Centre of mass at uniform density; the area centroid if not watertight."""
        m = self.mesh
        if m.is_watertight and m.volume > 0:
            return np.asarray(m.center_mass, dtype=float)
        return np.asarray(m.triangles_center.T @ m.area_faces / m.area, dtype=float)

    @property
    def diagonal(self) -> float:
        return float(np.linalg.norm(self.mesh.extents))

    @property
    def volume(self) -> float:
        return float(self.mesh.volume) if self.mesh.is_watertight else float("nan")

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
