"""Mesh and URDF object files → :class:`~graspcli.geometry.mesh.MeshBody`, with input errors.

Also the checks that tie a spec's numbers to its object: sizes and densities
plausible for a graspable object (warnings), contact normals that point into
the object and feet whose normals hold the body up against gravity (errors).
"""
from __future__ import annotations

import hashlib
import math
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from graspcli.errors import MeshError, Problem
from graspcli.geometry.mesh import MeshBody
from graspcli.spec.yamlio import Unreadable, file_problem, read_regular
from graspcli.tol import (DENSITY_MAX, DENSITY_MIN, MESH_EXTENT_MAX, MESH_EXTENT_MIN, NORMAL_SCREEN_MARGIN_DEG,
                          NORMAL_TOLERANCE_DEG)

if TYPE_CHECKING:  # the URDF reader imports it where it parses (load_urdf_object)
    import xml.etree.ElementTree as ET


#: Largest mesh (or URDF object) file read [bytes]: a binary STL of 21 million
#: triangles, far beyond what a grasp analysis samples; a path swapped for a
#: huge file cannot exhaust memory. The file is read whole, hashed, and parsed
#: from those bytes.
MAX_MESH_BYTES = 1 << 30


def file_sha256(path: str | Path) -> str:
    """The sha256 hex digest of the file at ``path``, read in 1 MiB chunks (the digest a report records for each file a spec names)."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def read_file_bytes(path: Path, fail, what: str = "mesh file") -> bytes:
    """The bytes of ``path``, read once, if it is a bounded regular file (at most :data:`MAX_MESH_BYTES`).

    As :func:`graspcli.spec.yamlio.read_spec_bytes` reads a spec (:func:`~graspcli.spec.yamlio.read_regular`):
    a FIFO, a device or a directory is refused before it is opened, and again on the open file, so a path
    swapped for a FIFO cannot block the read. ``fail(message)`` makes the exception to raise; the messages
    begin with ``what``.
    """
    why = file_problem(path)
    if why is not None:
        raise fail(f"{what} {why}: {path}")
    limit = MAX_MESH_BYTES
    try:
        return read_regular(path, limit)
    except Unreadable as exc:
        if exc.kind == "not_regular":
            raise fail(f"{what} is not a regular file: {path}") from None
        if exc.kind == "too_large":
            size = "" if exc.size is None else f" of {exc.size} bytes"
            raise fail(f"{what}{size} exceeds the limit of {limit} bytes: {path}") from None
        raise fail(f"{what} cannot be read ({exc.detail}): {path}") from None


def record_digest(digests: dict[str, str] | None, path: Path, data: bytes, fail) -> None:
    """Put the sha256 of ``data`` in ``digests`` under ``path``; a second read of other bytes is refused."""
    if digests is None:
        return
    sha = hashlib.sha256(data).hexdigest()
    if digests.setdefault(str(path), sha) != sha:
        raise fail(changed_message(path))


def changed_message(path: str | Path) -> str:
    """The problem of a file read twice for one spec that held other bytes the second time."""
    return f"mesh file {path} changed while it was read; run again"


def _stl_count_problem(data: bytes, path: Path) -> str | None:
    """Why a binary STL's triangle count (bytes 80–84) does not fit its size, if it is a binary STL that does not."""
    if len(data) < 84 or (data.lstrip()[:5].lower() == b"solid" and b"\0" not in data[:134]):
        return None  # shorter than a header, or ASCII: trimesh's own answer stands
    count = int.from_bytes(data[80:84], "little")
    need = 84 + 50 * count
    if need == len(data):
        return None
    fits = f" ({(len(data) - 84) // 50} triangles)" if (len(data) - 84) % 50 == 0 else ""
    return (f"mesh {path}: its binary STL header gives {count} triangles ({need} bytes), but the file has "
            f"{len(data)} bytes{fits}: the file is cut short or its header's count is wrong")


_OBJ_BLANK = np.zeros(256, dtype=bool)
_OBJ_BLANK[[ord(" "), ord("\t")]] = True
_OBJ_FIELD_END = _OBJ_BLANK.copy()
_OBJ_FIELD_END[[ord("/"), ord("\r"), ord("\n")]] = True
_OBJ_CHUNK = 1 << 24  # bytes scanned at a time: the scan's temporary arrays stay small for a big file


def _obj_problem(data: bytes, path: Path) -> str | None:
    """A face line (``f`` first) of an OBJ file whose vertex index is 0, located.

    OBJ numbers vertices from 1 (and back from −1); trimesh reads an index 0
    as the first vertex, so ``f 0 1 2`` became a degenerate face dropped with
    a warning. The fields that start with a 0 after a blank are found by
    comparing byte pairs (a chunk at a time, as 16-bit words at even and odd
    offsets); only those ending right after their zeros, on a face line, are
    looked at one by one.
    """
    b = np.frombuffer(data, dtype=np.uint8)
    n = b.size
    for lo in range(0, n - 1, _OBJ_CHUNK):  # the byte pairs (b[p], b[p + 1]) for lo <= p < hi
        hi = min(n - 1, lo + _OBJ_CHUNK)
        found = []
        for off in (0, 1):
            pairs = np.frombuffer(data, dtype="<u2", count=(hi - lo - off + 1) // 2, offset=lo + off)
            found.append(np.flatnonzero((pairs == 0x3020) | (pairs == 0x3009)) * 2 + (lo + off + 1))  # " 0", "\t0"
        at = np.sort(np.concatenate(found))  # where a 0 follows a blank
        after = b[np.minimum(at + 1, n - 1)]
        at = at[(at + 1 == n) | _OBJ_FIELD_END[after] | (after == ord("0"))]
        if not at.size:
            continue
        breaks = np.flatnonzero(b[lo:hi] == ord("\n")) + lo
        k = np.searchsorted(breaks, at) - 1
        before = data.rfind(b"\n", 0, lo)  # the line break before the chunk (-1: none)
        start = np.where(k >= 0, breaks[np.maximum(k, 0)] if breaks.size else before, before) + 1
        face = (b[start] == ord("f")) & _OBJ_BLANK[b[np.minimum(start + 1, n - 1)]]
        for i, first in zip(at[face].tolist(), start[face].tolist()):
            j = i
            while j < n and b[j] == ord("0"):
                j += 1
            if j == n or _OBJ_FIELD_END[b[j]]:  # the whole field is zeros: vertex index 0
                end = data.find(b"\n", first)
                line = data[first:n if end < 0 else end].strip().decode("utf-8", "replace")
                if len(line) > 60:
                    line = line[:57] + "..."
                number = data.count(b"\n", 0, first) + 1
                return (f"mesh {path}: line {number}: {line!r} refers to vertex 0, but OBJ numbers vertices "
                        "from 1 (and back from -1)")
    return None


_PLY_PLURALS = {"vertex": "vertices", "face": "faces", "edge": "edges"}


def _ply_problem(data: bytes, path: Path) -> str | None:
    """An ASCII PLY file with fewer lines of data than its header declares elements (trimesh reads what is there)."""
    end = data.find(b"end_header", 0, 1 << 16)
    if end < 0:
        return None
    elements: list[tuple[str, int]] = []
    ascii_ = False
    for line in data[:end].decode("latin-1").splitlines():
        words = line.split()
        if words[:1] == ["format"]:
            ascii_ = words[1:2] == ["ascii"]
        elif words[:1] == ["element"] and len(words) >= 3 and words[2].isdigit():
            elements.append((words[1], int(words[2])))
    if not ascii_:
        return None  # binary PLY: trimesh checks its length ("PLY is unexpected length!")
    need = sum(n for _, n in elements)
    start = data.find(b"\n", end) + 1  # the data begin on the line after end_header, one element a line
    if start == 0:
        start = len(data)
    lines = data.count(b"\n", start) + (0 if data.endswith(b"\n") or start == len(data) else 1)
    if lines >= need:
        return None
    lines = len(data[start:].decode("utf-8", "replace").splitlines())  # other line ends, as trimesh splits lines
    if lines >= need:
        return None
    said = [f"{n} {_PLY_PLURALS.get(name, name) if n != 1 else name}" for name, n in elements if n]
    said_ = said[0] if len(said) == 1 else ", ".join(said[:-1]) + " and " + said[-1]
    return (f"mesh {path} is truncated: its PLY header declares {said_}, one line each ({need} lines), "
            f"but the file has {lines} lines after the header")


def parse_trimesh(data: bytes, path: Path, fail) -> Any:
    """The bytes of the mesh file ``path`` → an unprocessed trimesh, as ``trimesh.load(path, process=False)`` reads the file.

    The file type is the path's extension and side files (an OBJ's ``.mtl``,
    a glTF's buffers) are looked up next to it, as trimesh does for a path.
    A file whose contents contradict its own header is refused: a binary STL
    whose triangle count does not fit its size, an OBJ face of vertex 0, an
    ASCII PLY with fewer lines than its header declares elements.
    """
    import io

    import trimesh
    from trimesh.resolvers import FilePathResolver
    from trimesh.util import split_extension

    where = os.path.abspath(os.path.expanduser(str(path)))  # what trimesh.load(str(path)) makes of a path
    kind = split_extension(where, special=["tar.gz", "tar.bz2"]).lower()
    try:
        mesh = trimesh.load(io.BytesIO(data), file_type=kind, resolver=FilePathResolver(where), force="mesh",
                            process=False)
    except Exception as exc:  # trimesh raises many kinds on bad input
        why = _stl_count_problem(data, path) if kind == "stl" else None
        raise fail(why or f"cannot read mesh {path}: {_first_line(exc)}") from exc
    if not isinstance(mesh, trimesh.Trimesh) or len(getattr(mesh, "faces", ())) == 0:
        why = _stl_count_problem(data, path) if kind == "stl" else None
        raise fail(why or f"mesh {path} has no triangles (unreadable or empty)")
    why = _obj_problem(data, path) if kind == "obj" else _ply_problem(data, path) if kind == "ply" else None
    if why is not None:
        raise fail(why)
    return mesh


def read_trimesh(path: Path, fail, digests: dict[str, str] | None = None) -> Any:
    """Read ``path`` with trimesh (any format it reads), refusing non-finite vertices.

    ``fail(message)`` makes the exception to raise. The file is read once
    (:func:`read_file_bytes`) and parsed from those bytes
    (:func:`parse_trimesh`); ``digests``, when given, gets their sha256
    under ``str(path)``, the digest the run record then holds: a file
    replaced during the run cannot be recorded with bytes it did not give
    (a file already in ``digests`` that now reads otherwise is refused).
    trimesh's processing would drop vertices with NaN or infinite
    coordinates (and the faces using them) without a word, so the file is
    read raw, checked, then processed exactly as
    ``trimesh.load(..., process=True)`` does.
    """
    data = read_file_bytes(path, fail)
    if not data:
        raise fail(f"mesh file is empty: {path}")
    record_digest(digests, path, data, fail)
    mesh = parse_trimesh(data, path, fail)
    del data
    V = np.asarray(mesh.vertices, dtype=float)
    bad = np.flatnonzero(~np.all(np.isfinite(V), axis=1))
    if bad.size:
        raise fail(f"mesh {path} has {bad.size} vertices with NaN or infinite coordinates "
                   f"(first: vertex {int(bad[0])}, {V[bad[0]].tolist()}); fix the file")
    raw = mesh.copy()
    try:
        mesh.process()
    except Exception as exc:  # pragma: no cover - trimesh's processing of a readable mesh
        raise fail(f"cannot read mesh {path}: {_first_line(exc)}") from exc
    if not mesh.is_watertight:  # closed pieces joined at shared vertices: keep them apart
        from graspcli.geometry.pieces import separate_pieces

        pieces = separate_pieces(raw)
        if pieces is not None:
            return pieces
    return mesh


def plausibility_warnings(mesh: Any, label: str, mass: float | None, volume_trusted: bool) -> list[str]:
    """Units warnings for an object mesh in metres: its size, and its density when ``mass`` [kg] is given."""
    out = []
    size = float(np.max(mesh.extents))
    if not MESH_EXTENT_MIN <= size <= MESH_EXTENT_MAX:
        hint = ""
        for factor, unit in ((1e-3, "millimetres"), (1e-2, "centimetres"), (0.0254, "inches")):
            if size > MESH_EXTENT_MAX and MESH_EXTENT_MIN <= size * factor <= MESH_EXTENT_MAX:
                hint = f"; if the file is in {unit}, set object.scale: {factor:g}"
                break
        out.append(f"{label} is {size:.4g} m across (largest extent), outside the {MESH_EXTENT_MIN:g}–{MESH_EXTENT_MAX:g} m "
                   f"of a graspable object: check its units{hint}")
    if mass is not None and volume_trusted and float(mesh.volume) > 0:
        rho = mass / float(mesh.volume)
        if not DENSITY_MIN <= rho <= DENSITY_MAX:
            out.append(f"{label}: object.mass {mass:g} kg over its volume {float(mesh.volume):.4g} m^3 is a density of "
                       f"{rho:.4g} kg/m^3, outside the {DENSITY_MIN:g}–{DENSITY_MAX:g} kg/m^3 of real materials: "
                       "check the mesh's units (object.scale) and the mass")
    return out


def body_from_trimesh(mesh: Any, path: Path, scale: float, fail, *, mass: float | None = None,
                      origin: dict | None = None, files: tuple[str, ...] = (), label: str | None = None,
                      source: str | None = None, digests: tuple[tuple[str, str], ...] = ()) -> MeshBody:
    """A scaled trimesh → cleaned, merged (multi-piece) and diagnosed :class:`MeshBody`.

    ``digests`` are the (path, sha256) of the bytes each file was parsed from (:func:`read_trimesh`).
    """
    from graspcli.geometry.mesh import clean_mesh, diagnose
    from graspcli.geometry.pieces import union_of_pieces

    label = label or f"mesh {path}"
    if scale != 1.0:
        mesh.apply_scale(scale)
    if not (mesh.area > 0):
        raise fail(f"mesh {path} has zero surface area")
    mesh, dropped, flipped = clean_mesh(mesh)
    if len(mesh.faces) == 0 or not (mesh.area > 0):
        raise fail(f"mesh {path} has only degenerate (zero-area) faces")
    if not _any_normal(mesh):
        raise fail(_too_small(mesh, path, scale))
    merged = union_of_pieces(mesh)
    warnings: list[str] = []
    if merged.merged:
        mesh = merged.mesh
        r = merged.record()
        from graspcli.geometry.pieces import manifold_available

        why = ("a piece is not closed, or manifold3d refused the pieces" if manifold_available()
               else "pip install manifold3d for the exact union")
        how = ("its surface is their union (manifold3d)" if merged.engine == "manifold3d" else
               f"faces inside another piece were dropped, whole ({why})")
        warnings.append(f"{label} is {merged.pieces} touching or overlapping pieces: {how}; {merged.internal_faces} of "
                        f"{merged.faces_in} faces ({100 * r['internal_area_fraction']:.3g} % of the area) lay inside the solid")
    diag = diagnose(mesh, label=label, degenerate_faces=dropped, flipped=flipped)
    warnings.extend(diag.warnings)
    warnings.extend(plausibility_warnings(mesh, label, mass, diag.volume_trusted))
    return MeshBody(mesh=mesh, source=str(path) if source is None else source, scale=float(scale), warnings=tuple(warnings),
                    pieces=merged.record() if merged.merged else None, solid=merged.solid,
                    origin=origin, files=files, digests=digests)


def _any_normal(mesh: Any) -> bool:
    """Whether trimesh gives some face of ``mesh`` a normal (its test: a cross product longer than ``tol.zero``)."""
    from trimesh import tol
    from trimesh.triangles import normals

    if float(np.max(mesh.area_faces)) > tol.zero:  # a cross product of twice that length: surely one (the usual case)
        return True
    return bool(np.any(normals(crosses=np.asarray(mesh.triangles_cross))[1]))


def _too_small(mesh: Any, path: Path, scale: float) -> str:
    """The problem of a mesh none of whose faces has a normal: scaled below trimesh's zero (area < tol.zero / 2)."""
    from trimesh import tol

    size = float(np.max(mesh.extents))
    hint = ""
    for factor, unit in ((1e-3, "millimetres"), (1e-2, "centimetres"), (0.0254, "inches")):
        if scale > 0 and MESH_EXTENT_MIN <= size / scale * factor <= MESH_EXTENT_MAX:
            hint = f" (if the file is in {unit}, set object.scale: {factor:g})"
            break
    return (f"mesh {path} is {size:.4g} m across after scale {scale:g}: its faces are too small for trimesh to give "
            f"them normals (each face's area is below {tol.zero / 2:g} m^2), so no contact can be placed on it; "
            f"check its units{hint}")


def load_mesh(path: Path, scale: float, *, spec_path: str = "", field: str = "object.mesh",
              mass: float | None = None) -> MeshBody:
    """Read a mesh with trimesh (any format it reads) and scale it to metres.

    Raises
    ------
    MeshError
        Missing, unreadable or empty file, vertices with NaN or infinite
        coordinates, or a mesh with no area.

    Degenerate faces are dropped and an inward-wound closed mesh is flipped;
    a mesh of touching or overlapping closed pieces becomes the surface of
    their union (:func:`graspcli.geometry.pieces.union_of_pieces`). Each such
    change, every defect that makes the volume or centre of mass
    untrustworthy, and a size or density (with ``mass`` [kg]) implausible for
    a graspable object becomes one of the body's ``warnings``.
    """
    def fail(msg: str) -> MeshError:
        return MeshError(Problem(spec_path, field, msg))

    digests: dict[str, str] = {}
    mesh = read_trimesh(path, fail, digests)
    return body_from_trimesh(mesh, path, scale, fail, mass=mass, digests=tuple(digests.items()))


# -- URDF objects ---------------------------------------------------------------------

def _floats(text: str | None, n: int, default: tuple[float, ...]) -> tuple[float, ...] | None:
    if text is None:
        return default
    try:
        vals = tuple(float(x) for x in text.split())
    except ValueError:
        return None
    if n == 3 and len(vals) == 1:
        vals = vals * 3
    return vals if len(vals) == n and all(math.isfinite(v) for v in vals) else None


def _origin(elem: ET.Element | None, where: str, fail) -> np.ndarray:
    """The 4×4 transform of a URDF ``<origin xyz rpy>`` (rpy: fixed-axis X, Y, Z) [m, rad]."""
    from graspcli.geometry.se3 import rpy_matrix

    T = np.eye(4)
    if elem is None:
        return T
    xyz = _floats(elem.get("xyz"), 3, (0.0, 0.0, 0.0))
    rpy = _floats(elem.get("rpy"), 3, (0.0, 0.0, 0.0))
    if xyz is None or rpy is None:
        raise fail(f"{where}: expected <origin xyz=\"x y z\" rpy=\"r p y\"> with three finite numbers each, "
                   f"got xyz={elem.get('xyz')!r} rpy={elem.get('rpy')!r}")
    T[:3, :3] = rpy_matrix(rpy)
    T[:3, 3] = xyz
    return T


def _resolve(filename: str, urdf: Path) -> tuple[Path, list[Path]]:
    """A URDF mesh filename (relative, ``file://`` or ``package://``) → a path, and the paths tried."""
    name = filename
    for prefix in ("file://",):
        if name.startswith(prefix):
            name = name[len(prefix):]
    tried = []
    if name.startswith("package://"):
        rest = Path(name[len("package://"):])
        for base in [urdf.parent, *urdf.parent.parents][:4]:
            for cand in (base / rest, base / Path(*rest.parts[1:]) if len(rest.parts) > 1 else base / rest):
                tried.append(cand)
                if cand.is_file():
                    return cand, tried
        return tried[0], tried
    p = Path(name)
    cand = p if p.is_absolute() else urdf.parent / p
    return cand, [cand]


def _geometry(geom: ET.Element, urdf: Path, where: str, fail,
              digests: dict[str, str] | None = None) -> tuple[Any, dict, Path | None]:
    """One URDF ``<geometry>`` as a trimesh (in its element's frame), its record and the mesh file read (its digest into ``digests``)."""
    import trimesh

    mesh_el = geom.find("mesh")
    if mesh_el is not None:
        fn = mesh_el.get("filename")
        if not fn:
            raise fail(f"{where}.mesh: expected a filename attribute")
        scale = _floats(mesh_el.get("scale"), 3, (1.0, 1.0, 1.0))
        if scale is None or not all(s > 0 for s in scale):
            raise fail(f"{where}.mesh: expected scale=\"sx sy sz\" with positive numbers, got {mesh_el.get('scale')!r}")
        path, tried = _resolve(fn, urdf)
        if not path.is_file():
            raise fail(f"{where}.mesh: mesh file {fn!r} not found (tried {', '.join(str(t) for t in tried)})")

        def wrap(msg: str) -> MeshError:
            return fail(f"{where}.mesh: {msg}")

        m = read_trimesh(path, wrap, digests)
        if scale != (1.0, 1.0, 1.0):
            m.apply_transform(np.diag([*scale, 1.0]))
        return m, {"mesh": str(path), "mesh_scale": list(scale)}, path
    for kind in ("box", "cylinder", "sphere"):
        el = geom.find(kind)
        if el is None:
            continue
        if kind == "box":
            size = _floats(el.get("size"), 3, ())
            if not size or not all(s > 0 for s in size):
                raise fail(f"{where}.box: expected size=\"x y z\" with positive numbers, got {el.get('size')!r}")
            return trimesh.creation.box(extents=size), {"box": list(size)}, None
        r = _floats(el.get("radius"), 1, ())
        if not r or not r[0] > 0:
            raise fail(f"{where}.{kind}: expected a positive radius, got {el.get('radius')!r}")
        if kind == "sphere":
            return trimesh.creation.icosphere(subdivisions=4, radius=r[0]), {"sphere": r[0]}, None
        h = _floats(el.get("length"), 1, ())
        if not h or not h[0] > 0:
            raise fail(f"{where}.cylinder: expected a positive length, got {el.get('length')!r}")
        return trimesh.creation.cylinder(radius=r[0], height=h[0], sections=64), {"cylinder": [r[0], h[0]]}, None
    raise fail(f"{where}: expected a <mesh>, <box>, <cylinder> or <sphere> geometry")


def load_urdf_object(path: Path, scale: float, *, spec_path: str = "", field: str = "object.urdf",
                     mass: float | None = None) -> MeshBody:
    """An object described by a URDF: the collision (else visual) geometry of its root link.

    The root link and every link fixed to it (fixed joints, their origins
    composed) contribute their ``<collision>`` elements, or their
    ``<visual>`` ones when no link has a collision element; each element's
    ``<origin>`` and ``<mesh scale>`` are applied, then ``scale`` (the spec's
    ``object.scale``). Several elements, or a mesh of several pieces, become
    the surface of their union (:func:`load_mesh`'s rules).

    Raises
    ------
    MeshError
        A missing or malformed URDF, no usable geometry, a mesh file it names
        that is missing or unreadable.
    """
    import xml.etree.ElementTree as ET  # URDF objects only

    import trimesh

    def fail(msg: str) -> MeshError:
        return MeshError(Problem(spec_path, field, msg))

    if not path.exists():
        raise fail(f"URDF file not found: {path}")
    if not path.is_file():
        raise fail(f"URDF path is not a file: {path}")
    data = read_file_bytes(path, fail, "URDF file")  # parsed and hashed from these bytes: the run records what was read
    digests = {str(path): hashlib.sha256(data).hexdigest()}
    try:
        root = ET.fromstring(data)
    except ET.ParseError as exc:
        line, col = exc.position
        raise fail(f"URDF {path} does not parse: line {line}, column {col + 1}") from None
    if root.tag != "robot":
        raise fail(f"URDF {path}: the root element is <{root.tag}>, expected <robot>")
    links = {lk.get("name"): lk for lk in root.findall("link")}
    if not links:
        raise fail(f"URDF {path} has no <link>")
    joints = root.findall("joint")
    children = {j.find("child").get("link") for j in joints if j.find("child") is not None}
    roots = [n for n in links if n not in children]
    base = roots[0] if roots else next(iter(links))
    # the root link and the links fixed to it, with their poses in the root's frame
    poses = {base: np.eye(4)}
    frontier = [base]
    while frontier:
        parent = frontier.pop(0)
        for j in joints:
            p, c = j.find("parent"), j.find("child")
            if p is None or c is None or p.get("link") != parent or j.get("type") != "fixed":
                continue
            child = c.get("link")
            if child in links and child not in poses:
                poses[child] = poses[parent] @ _origin(j.find("origin"), f"joint {j.get('name')!r}", fail)
                frontier.append(child)
    kind = "collision" if any(links[n].find("collision") is not None for n in poses) else "visual"
    parts, records, files = [], [], [str(path)]
    for name, T in poses.items():
        for k, el in enumerate(links[name].findall(kind)):
            where = f"URDF {path}: link {name!r} {kind}[{k}]"
            geom = el.find("geometry")
            if geom is None:
                raise fail(f"{where}: expected a <geometry>")
            m, rec, mesh_path = _geometry(geom, path, where, fail, digests)
            m.apply_transform(T @ _origin(el.find("origin"), where, fail))
            parts.append(m)
            records.append({"link": name, **rec})
            if mesh_path is not None and str(mesh_path) not in files:
                files.append(str(mesh_path))
    if not parts:
        raise fail(f"URDF {path}: link {base!r} (and the links fixed to it) has no <collision> or <visual> geometry")
    mesh = parts[0] if len(parts) == 1 else trimesh.util.concatenate(parts)  # pieces stay apart: merged below
    origin = {"urdf": str(path), "link": base, "geometry": kind, "elements": records}
    meshes = [r["mesh"] for r in records if "mesh" in r]
    return body_from_trimesh(mesh, path, scale, fail, mass=mass, origin=origin, files=tuple(files),
                             label=f"URDF object {path}", source=meshes[0] if len(records) == 1 and meshes else str(path),
                             digests=tuple((f, digests[f]) for f in files))


# -- normals that point the right way -------------------------------------------------

def contact_normal_problems(body: Any, contacts, feature_tol: float, tolerance_deg: float | None,
                            path: str, where: str = "contacts", indices: list[int] | None = None) -> list[Problem]:
    """One problem per contact whose normal is more than the tolerance [deg] from the inward normal.

    ``feature_tol`` [m] is the spec's surface tolerance (faces that close to
    a contact count as meeting there); ``tolerance_deg`` defaults to
    :data:`~graspcli.tol.NORMAL_TOLERANCE_DEG` (``object.normal_tolerance``).
    ``indices`` limits the check to those contacts (e.g. the ones on the surface).
    """
    from graspcli.geometry.normals import inward_normal_candidate_lists, inward_normal_deviation

    idx = list(range(len(contacts))) if indices is None else list(indices)
    if not idx:
        return []
    tol = NORMAL_TOLERANCE_DEG if tolerance_deg is None else float(tolerance_deg)
    if not isinstance(body, MeshBody):  # primitives: the candidates cost little; meshes go the one way
        candidates = inward_normal_candidate_lists(body, [contacts[i].position.tolist() for i in idx], feature_tol)
        if candidates is None or all(_within(contacts[i].normal.tolist(), c, tol) for i, c in zip(idx, candidates)):
            return []
    points = np.array([contacts[i].position for i in idx])
    normals = np.array([contacts[i].normal for i in idx])
    found = inward_normal_deviation(body, points, normals, feature_tol)
    if found is None:
        return []
    angles, nearest = found
    out = []
    for i, a, n in zip(idx, np.degrees(angles), nearest):
        if a > tol:
            given = [float(f"{x:.4g}") + 0.0 for x in contacts[i].normal]
            inward = [float(f"{x:.4g}") + 0.0 for x in n]
            out.append(Problem(path, f"{where}[{i}].normal",
                               f"normal {given} is {a:.3g}° from the surface's inward normal {inward} at the contact "
                               f"(tolerance {tol:g}°): a contact normal points into the object; "
                               "set object.normal_tolerance to change it"))
    return out


def _within(normal: list[float], candidates: list, tol_deg: float) -> bool:
    """Whether ``normal`` is plainly within ``tol_deg`` of one of the candidate inward normals.

    A screen in scalar arithmetic for the common case, where every normal is
    fine and no message is written: the exact deviation
    (:func:`~graspcli.geometry.normals.inward_normal_deviation`) is at most
    the angle to any one candidate, so a normal that clears the tolerance by
    :data:`~graspcli.tol.NORMAL_SCREEN_MARGIN_DEG` here clears it there. A
    normal that does not is measured the exact way, so every message is the
    exact one.
    """
    d = len(normal)
    nn = math.hypot(*normal)
    if not nn > 0 or d not in (2, 3):
        return False
    limit = tol_deg - NORMAL_SCREEN_MARGIN_DEG
    for c in candidates:
        if len(c) != d:
            continue
        nc = math.hypot(*c)
        if not nc > 0:
            continue
        scale = nn * nc
        if d == 2:
            cos = (c[0] * normal[0] + c[1] * normal[1]) / scale
            sin = abs(c[0] * normal[1] - c[1] * normal[0]) / scale
        else:
            cos = (c[0] * normal[0] + c[1] * normal[1] + c[2] * normal[2]) / scale
            sin = math.hypot(c[1] * normal[2] - c[2] * normal[1], c[2] * normal[0] - c[0] * normal[2],
                             c[0] * normal[1] - c[1] * normal[0]) / scale
        if math.degrees(math.atan2(sin, cos)) <= limit:
            return True
    return False


def foot_normal_problems(feet, gravity, path: str, where: str = "feet") -> list[Problem]:
    """One problem per foot whose normal does not point up against gravity (n·(−g) ≤ 0).

    A foot's normal points up out of the ground into the foot; a normal at
    or past horizontal cannot carry the body's weight by pressing on the
    ground. No check without gravity (a zero vector).
    """
    g = np.asarray(gravity, dtype=float)
    norm = float(np.linalg.norm(g))
    if not norm > 0:
        return []
    up = -g / norm
    out = []
    for i, f in enumerate(feet):
        n = np.asarray(f.normal, dtype=float)
        n = n / np.linalg.norm(n)
        s = float(n @ up)
        if s < 0:  # a horizontal normal (a wall, a chimney stance) can still carry load by friction
            out.append(Problem(path, f"{where}[{i}].normal",
                               f"normal {[float(f'{x:.4g}') + 0.0 for x in n]} makes {math.degrees(math.acos(max(-1.0, min(1.0, s)))):.3g}° "
                               f"with the support direction {[float(f'{x:.4g}') + 0.0 for x in up]} (against gravity): "
                               "a foot's normal points up out of the ground into the foot, or sideways from a wall (n·(−g) ≥ 0)"))
    return out
