"""What a picture is drawn from: a report, the spec it names, the object's geometry.

Reports are the source of every number a picture shows (contacts, forces,
verdicts, metrics). The spec is read only for what a report does not carry:
the object's mesh (a report names the file but not its scale), fingertip
radii, force bounds, and for legged and cable systems the geometry when a
report leaves it out.

A report's ``spec`` is the path as given on the command line of the run, so
it is looked up relative to the current folder, then the report's folder and
its parent (the usual ``specs/`` beside ``out/``).
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from graspcli import REPORT_FORMAT
from graspcli.errors import Problem, SpecError
from graspcli.geometry.primitives import from_description
from graspcli.render.geometry import drawable_mesh
from graspcli.typed import FloatArray

REPORT_SUFFIX = ".report.json"


def report_stem(path: Path) -> str:
    """``out/NAME.report.json`` → ``NAME`` (the prefix of every file of that spec)."""
    name = path.name
    return name[: -len(REPORT_SUFFIX)] if name.endswith(REPORT_SUFFIX) else path.stem


def read_report(path: Path) -> dict:
    """Parse a report file strictly (no NaN/Infinity) and check it is a graspcli report.

    Raises
    ------
    SpecError
        Unreadable file, invalid JSON, or not a ``graspcli-report/…``.
    """
    def bad_constant(c: str) -> Any:
        raise ValueError(f"non-standard JSON constant {c}")

    where = str(path)
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"), parse_constant=bad_constant)
    except OSError as exc:
        raise SpecError(Problem(where, "", f"cannot read report: {exc.strerror or exc}")) from exc
    except ValueError as exc:
        raise SpecError(Problem(where, "", f"not a graspcli report (invalid JSON: {exc})")) from exc
    fmt = data.get("format") if isinstance(data, dict) else None
    if not (isinstance(fmt, str) and fmt.startswith("graspcli-report/")):
        raise SpecError(Problem(where, "format", f"not a graspcli report (expected format {REPORT_FORMAT!r}, got {fmt!r})"))
    if fmt != REPORT_FORMAT:  # another version's keys may mean other things: drawing it would guess
        raise SpecError(Problem(where, "format", f"a report of another format version ({fmt!r}); this graspcli draws "
                                f"{REPORT_FORMAT!r}: render it with the graspcli that wrote it"))
    return data


def result_index(report: dict) -> int:
    """Index of the grasp that is the report's result: the synthesized grasp of a
    synthesis report (whose first grasp is the start), else the first (best) one."""
    for i, g in enumerate(report.get("grasps") or []):
        if isinstance(g, dict) and g.get("role") == "synthesized":
            return i
    return 0


def is_synthesis(report: dict) -> bool:
    """True for a report whose grasps carry roles (a start and a synthesized grasp)."""
    return any(isinstance(g, dict) and g.get("role") for g in report.get("grasps") or [])


def grasp_label(report: dict, index: int) -> str:
    """How a grasp is named in captions: 'start', 'synthesized', 'best of N kept', or ''."""
    grasps = report.get("grasps") or []
    role = grasps[index].get("role") if 0 <= index < len(grasps) and isinstance(grasps[index], dict) else None
    if role:
        return str(role)
    if len(grasps) > 1:
        return f"best of {len(grasps)} kept" if index == 0 else f"#{index + 1} of {len(grasps)} kept"
    return ""


def find_spec(report: dict, report_path: Path) -> Path | None:
    """The spec file a report names, if it can be found (see the module docstring)."""
    spec = report.get("spec")
    if not isinstance(spec, str) or not spec:
        return None
    p = Path(spec)
    folder = Path(report_path).resolve().parent
    candidates = [p] if p.is_absolute() else [Path.cwd() / p, folder / p, folder.parent / p]
    for c in candidates:
        if c.is_file():
            return c
    return None


@dataclass(frozen=True)
class ObjectGeometry:
    """The grasped object's surface for drawing, in the body frame [m].

    Exactly one of ``shape`` (a primitive, as in a report's ``object``) or
    ``vertices``/``faces`` (a triangle mesh) is set; neither when the object
    could not be found (then only contacts are drawn).
    """

    dim: int
    shape: dict | None = None
    vertices: FloatArray | None = None
    faces: np.ndarray | None = None

    @property
    def known(self) -> bool:
        return self.shape is not None or self.vertices is not None

    def coarsened(self, max_faces: int) -> "ObjectGeometry":
        """The same object with a mesh of at most ``max_faces`` faces (vertex clustering), for drawing."""
        if self.faces is None or len(self.faces) <= max_faces:
            return self
        v, f = drawable_mesh(self.vertices, self.faces, max_faces)
        return ObjectGeometry(self.dim, vertices=v, faces=f)

    def bounds(self) -> FloatArray | None:
        """``(2, dim)`` lower and upper corner of the object's bounding box, or None."""
        if self.vertices is not None:
            return np.array([self.vertices.min(axis=0), self.vertices.max(axis=0)])
        if self.shape is None:
            return None
        h = from_description(self.shape, self.dim).half_extents
        return np.array([-h, h])


@dataclass
class ReportContext:
    """One report and what was found beside it, handed to a system's picture function.

    ``notes`` collects what a picture had to leave out (for stderr).
    """

    path: Path
    report: dict
    spec_path: Path | None = None
    spec: Any = None  # the validated spec record, when it could be loaded
    raw_spec: dict | None = None  # the spec's YAML as read, when it could be read
    max_grasps: int = 12
    notes: list[str] = field(default_factory=list)

    @property
    def stem(self) -> str:
        return report_stem(self.path)

    @property
    def folder(self) -> Path:
        return self.path.parent

    def note(self, message: str) -> None:
        self.notes.append(f"{self.path}: note: {message}")


def open_context(path: Path, *, max_grasps: int = 12, load_spec: bool = True) -> ReportContext:
    """Read a report and, where it can, the spec it names (raw YAML and validated record).

    Raises
    ------
    SpecError
        The report itself is unreadable (see :func:`read_report`).
    """
    path = Path(path)
    ctx = ReportContext(path, read_report(path), max_grasps=max_grasps)
    ctx.spec_path = find_spec(ctx.report, path)
    if ctx.spec_path is None:
        if ctx.report.get("spec"):
            ctx.note(f"spec {ctx.report['spec']} not found; drawing from the report alone")
        return ctx
    from graspcli.spec.yamlio import load_yaml

    try:
        raw = load_yaml(ctx.spec_path)
        ctx.raw_spec = raw if isinstance(raw, dict) else None
    except SpecError:
        ctx.note(f"spec {ctx.spec_path} is not readable YAML; drawing from the report alone")
        return ctx
    if load_spec:
        from graspcli.spec import load_spec as load

        try:
            ctx.spec = load(ctx.spec_path)
        except (SpecError, KeyError):
            # another system's spec (not known to this version) or an edited spec:
            # the raw YAML still gives geometry
            ctx.spec = None
    return ctx


def object_geometry(ctx: ReportContext) -> ObjectGeometry:
    """The object of a grasp report: from the validated spec, else the report's ``object``.

    A mesh needs the spec (its scale is not in the report); without it the
    object is left out and a note says so.
    """
    report = ctx.report
    dim = 2 if report.get("planar") else 3
    body = getattr(ctx.spec, "body", None)
    if body is not None:
        mesh = getattr(body, "mesh", None)
        if mesh is not None:
            return ObjectGeometry(dim, vertices=np.asarray(mesh.vertices, dtype=float),
                                  faces=np.asarray(mesh.faces, dtype=np.int64))
        return ObjectGeometry(dim, shape=body.describe())
    desc = report.get("object")
    if isinstance(desc, dict) and any(k in desc for k in ("box", "sphere", "cylinder", "ellipsoid")):
        return ObjectGeometry(dim, shape=desc)
    if isinstance(desc, dict) and "mesh" in desc:
        ctx.note(f"the mesh {desc['mesh']} is drawn only when the spec can be read (its scale is in the spec)")
    return ObjectGeometry(dim)


def finger_radii(ctx: ReportContext, grasp: dict) -> list[float | None]:
    """Each contact's fingertip radius [m], where one is known (None: a point fingertip).

    A contact record's own ``radius`` (a hand's fingertip) comes first, then
    the report's ``sampling.finger_radius``, then the spec's. Zero means a
    point fingertip.
    """
    common = None
    for source in (ctx.report.get("sampling"), spec_section(ctx, "sampling")):
        if isinstance(source, dict) and _number(source.get("finger_radius")):
            common = float(source["finger_radius"])
            break
    out = []
    for c in grasp.get("contacts", ()):
        r = c.get("radius") if isinstance(c, dict) and _number(c.get("radius")) else common
        out.append(float(r) if r is not None and r > 0 else None)
    return out


def _number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and bool(np.isfinite(x))


def members(ctx: ReportContext, key: str) -> tuple[int, list[dict], dict, tuple[str, ...]]:
    """A system's members (``feet``, ``cables``): from the report, else from its spec.

    Returns ``(d, records, spec defaults, names)``; d is 2 for planar reports.

    Raises
    ------
    ValueError
        Neither the report nor the spec lists any.
    """
    d = 2 if ctx.report.get("planar") else 3
    records = ctx.report.get(key) or spec_section(ctx, key)
    if not records:
        raise ValueError(f"no {key} in the report or its spec")
    names = tuple(str(m.get("name", i)) for i, m in enumerate(records))
    return d, records, spec_section(ctx, "defaults") or {}, names


def spec_section(ctx: ReportContext, key: str) -> Any:
    """``key`` of the raw spec (None when there is no readable spec)."""
    return (ctx.raw_spec or {}).get(key)
