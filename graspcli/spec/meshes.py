"""Mesh files → :class:`~graspcli.geometry.mesh.MeshBody`, with input errors."""
from __future__ import annotations

import hashlib
from pathlib import Path

from graspcli.errors import MeshError, Problem
from graspcli.geometry.mesh import MeshBody


def file_sha256(path: str | Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def load_mesh(path: Path, scale: float, *, spec_path: str = "", field: str = "object.mesh") -> MeshBody:
    """Read a mesh with trimesh (any format it reads) and scale it to metres.

    Raises
    ------
    MeshError
        Missing, unreadable or empty file, or a mesh with no area.

    Degenerate faces are dropped and an inward-wound closed mesh is flipped;
    each such change, and every defect that makes the volume or centre of
    mass untrustworthy, becomes one of the body's ``warnings``.
    """
    def fail(msg: str) -> MeshError:
        return MeshError(Problem(spec_path, field, msg))

    if not path.exists():
        raise fail(f"mesh file not found: {path}")
    if not path.is_file():
        raise fail(f"mesh path is not a file: {path}")
    if path.stat().st_size == 0:
        raise fail(f"mesh file is empty: {path}")
    import trimesh

    try:
        mesh = trimesh.load(str(path), force="mesh", process=True)
    except Exception as exc:  # trimesh raises many kinds on bad input
        raise fail(f"cannot read mesh {path}: {str(exc).splitlines()[0] if str(exc) else type(exc).__name__}") from exc
    if not isinstance(mesh, trimesh.Trimesh) or len(getattr(mesh, "faces", ())) == 0:
        raise fail(f"mesh {path} has no triangles (unreadable or empty)")
    if scale != 1.0:
        mesh.apply_scale(scale)
    if not (mesh.area > 0):
        raise fail(f"mesh {path} has zero surface area")
    from graspcli.geometry.mesh import clean_mesh, diagnose

    mesh, dropped, flipped = clean_mesh(mesh)
    if len(mesh.faces) == 0 or not (mesh.area > 0):
        raise fail(f"mesh {path} has only degenerate (zero-area) faces")
    warnings = list(diagnose(mesh, label=f"mesh {path}", degenerate_faces=dropped, flipped=flipped).warnings)
    return MeshBody(mesh=mesh, source=str(path), scale=float(scale), warnings=tuple(warnings))
