"""Mesh bodies backed by trimesh (imported only when a mesh is used)."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from graspcli.typed import ArrayLike, FloatArray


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
    warnings: tuple[str, ...] = field(default=())
    dim: int = 3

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
        return {
            "mesh": self.source,
            "faces": int(len(self.mesh.faces)),
            "watertight": self.watertight,
        }
