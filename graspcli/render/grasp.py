"""The grasp picture: object, contacts, inward normals, friction cones, forces, fingertips.

Spatial grasps get four orthographic views (isometric, front x–z, side y–z,
top x–y) and planar grasps one view, beside bar charts of each contact's
normal force and friction use; the caption gives the verdict and the key
metrics. What is drawn, in the body frame, about the torque reference point:

- each contact's inward normal n, from the contact into the object;
- its exact friction cone ‖f_t‖ ≤ mu·f_n as a translucent surface with the
  apex at the contact, opening out of the object (the side the finger pushes
  from), of a fixed height (a set of forces has no length);
- its contact force f to scale (one scale for the whole picture, given in the
  caption), as an arrow ending at the contact, so a force inside its cone
  lies inside the drawn cone;
- fingertip spheres of known radius r, centred at p − r·n (touching the
  surface at the contact from outside);
- the torque reference point (the centre of mass) and the external force on
  the body, on the same force scale.

The geometry of all of this is computed in :func:`grasp_geometry` without
matplotlib; the ``draw_*`` functions only place it.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspcli.contact.models import ContactModel
from graspcli.geometry.primitives import from_description, sphere_quads
from graspcli.render import draw
from graspcli.render import geometry as geo
from graspcli.render.figure import figure, png_bytes
from graspcli.render.scene import ObjectGeometry, ReportContext, finger_radii, grasp_label
from graspcli.typed import FloatArray

WIDTH, HEIGHT = 1200, 900  # [px]

#: (title, elevation, azimuth) [deg] of the spatial views.
VIEWS: tuple[tuple[str, float, float], ...] = (
    ("isometric", 24.0, -58.0),
    ("front (x–z)", 0.0, -90.0),
    ("side (y–z)", 0.0, 0.0),
    ("top (x–y)", 90.0, -90.0),
)

#: Lengths in the picture, as fractions of the scene size (the object's
#: bounding-box diagonal): the longest force arrow, the cone height, the normal.
FORCE_LENGTH, CONE_HEIGHT, NORMAL_LENGTH = 0.40, 0.22, 0.16
ALPHA = {"object": 0.42, "cone": 0.30, "finger": 0.38}


@dataclass(frozen=True)
class GraspGeometry:
    """What the grasp picture places, in the body frame [m] (d = 2 or 3).

    Attributes
    ----------
    positions, normals : (k, d) float
        Contact points [m] and unit inward normals [-].
    mu : (k,) float
    models, labels : tuple of str
    forces : (k, d) float or None
        Contact forces on the object [N] (None when the force problem had no solution).
    radii : tuple of (float or None)
        Fingertip radii [m].
    com : (d,) float
        Torque reference point [m].
    external_force : (d,) float
        Force part of the external wrench [N].
    size : float
        Scene size [m]: the object's bounding-box diagonal (or the contacts' spread).
    metres_per_newton, bar_newtons : float
        Force scale: an arrow of ``bar_newtons`` [N] is ``FORCE_LENGTH·size`` long.
    patches : tuple of (4, 3) float
        The rectangles of patch contacts (the report's ``forces.patches``) [m].
    """

    positions: FloatArray
    normals: FloatArray
    mu: FloatArray
    models: tuple[str, ...]
    labels: tuple[str, ...]
    forces: FloatArray | None
    radii: tuple[float | None, ...]
    com: FloatArray
    external_force: FloatArray
    size: float
    metres_per_newton: float
    bar_newtons: float
    patches: tuple[FloatArray, ...] = ()

    @property
    def dim(self) -> int:
        return int(self.positions.shape[1])

    @property
    def cone_height(self) -> float:
        return CONE_HEIGHT * self.size

    def normal_arrows(self) -> tuple[FloatArray, FloatArray]:
        """(tails, vectors): from each contact into the object."""
        return self.positions, NORMAL_LENGTH * self.size * self.normals

    def force_arrows(self) -> tuple[FloatArray, FloatArray]:
        """(tails, vectors) of the contact forces to scale, heads at the contacts."""
        if self.forces is None:
            return np.zeros((0, self.dim)), np.zeros((0, self.dim))
        v = self.metres_per_newton * self.forces
        return self.positions - v, v

    def external_arrow(self) -> tuple[FloatArray, FloatArray]:
        """(tail, vector) of the external force, from the torque reference point."""
        return self.com[None, :], self.metres_per_newton * self.external_force[None, :]

    def cones(self) -> list[FloatArray]:
        """Each frictional contact's exact cone: triangles (n, 3, 3), or a wedge (3, 2) when planar."""
        out = []
        for p, n, mu, model in zip(self.positions, self.normals, self.mu, self.models):
            if not ContactModel(model).has_friction:
                continue
            if self.dim == 3:
                out.append(geo.cone_polygons(p, -n, mu, self.cone_height))
            else:
                out.append(geo.planar_wedge(p, -n, mu, self.cone_height))
        return out

    def fingertips(self) -> list[tuple[FloatArray, float]]:
        """(centre, radius) of each fingertip of known radius, touching its contact from outside."""
        return [(p - r * n, r) for p, n, r in zip(self.positions, self.normals, self.radii) if r]

    def bounds(self, obj: ObjectGeometry) -> FloatArray:
        """(2, d) corners of a box holding everything drawn."""
        pts = [self.positions, self.com[None, :]]
        b = obj.bounds()
        if b is not None:
            pts.append(b)
        for tails, vecs in (self.force_arrows(), self.external_arrow(), self.normal_arrows()):
            pts += [tails, tails + vecs]
        for c in self.cones():
            pts.append(c.reshape(-1, self.dim))
        for centre, r in self.fingertips():
            pts += [centre[None, :] - r, centre[None, :] + r]
        allp = np.concatenate([np.atleast_2d(p) for p in pts])
        return np.array([allp.min(axis=0), allp.max(axis=0)])


def _vector(x, d: int) -> FloatArray:
    v = np.asarray(x if x is not None else np.zeros(d), dtype=float).reshape(-1)
    return v[:d] if v.size >= d else np.concatenate((v, np.zeros(d - v.size)))


def grasp_geometry(report: dict, grasp: dict, obj: ObjectGeometry, radii: list[float | None] | None = None) -> GraspGeometry:
    """Place one grasp entry of a report (contract §4) for drawing.

    Raises
    ------
    ValueError
        A grasp with no contacts, or contacts of the wrong dimension.
    """
    d = 2 if report.get("planar") else 3
    contacts = grasp.get("contacts") or []
    if not contacts:
        raise ValueError("the grasp has no contacts")
    P = np.array([_vector(c.get("position"), d) for c in contacts])
    N = np.array([geo.unit(_vector(c.get("normal"), d)) for c in contacts])
    mu = np.array([float(c.get("mu") or 0.0) for c in contacts])
    models = tuple(str(c.get("model", "point")) for c in contacts)
    labels = tuple(str(c.get("name", i)) for i, c in enumerate(contacts))
    f = grasp.get("forces") or {}
    forces = None
    if f.get("status") == "optimal" and f.get("contact_forces") is not None:
        forces = np.array([_vector(v, d) for v in f["contact_forces"]])
    com = _vector(report.get("center_of_mass"), d)
    ext = _vector(report.get("external_wrench"), d)
    b = obj.bounds()
    if b is not None:
        size = float(np.linalg.norm(b[1] - b[0]))
    else:
        spread = float(np.max(np.linalg.norm(P - com, axis=1)))
        size = 2.0 * spread if spread > 0 else 0.1
    mags = [np.linalg.norm(ext)] + ([] if forces is None else list(np.linalg.norm(forces, axis=1)))
    per_newton, bar = geo.force_scale(mags, FORCE_LENGTH * size)
    rr = tuple(radii) if radii is not None else (None,) * len(contacts)
    return GraspGeometry(P, N, mu, models, labels, forces, rr, com, ext, size, per_newton, bar,
                         _patch_rectangles(f.get("patches") or [], size) if d == 3 else ())


def _patch_rectangles(entries: list[dict], size: float) -> tuple[FloatArray, ...]:
    """The rectangles of a grasp's ``forces.patches`` (corners ±a/2, ±b/2 along t1, t2), lifted off the surface
    by a hair along the outward normal so that they do not z-fight with the face they lie on."""
    signs = np.array([[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]])
    out = []
    for e in entries:
        R, c = np.asarray(e["frame"], dtype=float), np.asarray(e["position"], dtype=float)
        out.append(c - 0.004 * size * R[:, 2] + (signs * 0.5 * np.asarray(e["size"])) @ R[:, :2].T)
    return tuple(out)


#: Mesh faces drawn at most in the main picture and in a small multiple:
#: at these picture sizes a face of a finer mesh covers a few pixels only, and
#: matplotlib's cost grows with the faces drawn (20,480 faces: ~5 s a picture).
MAX_FACES, MAX_FACES_SMALL = 6000, 1500


def object_polygons(obj: ObjectGeometry) -> FloatArray:
    """The object's surface polygons (k, m, 3) [m]: closed-form primitive or mesh triangles."""
    if obj.vertices is not None:
        return obj.vertices[obj.faces]
    if obj.shape is not None:
        return from_description(obj.shape).polygons()
    return np.zeros((0, 3, 3))


def _surface_layers(obj: ObjectGeometry, gg: GraspGeometry) -> tuple[list[FloatArray], FloatArray, FloatArray]:
    """Object, cones and fingertips as one list of polygons with face and edge
    colours (RGBA), so that they depth-sort together."""
    polys: list[FloatArray] = []
    faces: list[FloatArray] = []
    edges: list[FloatArray] = []

    def add(group: FloatArray, kind: str, edge_alpha: float = 0.0) -> None:
        if len(group):
            polys.extend(group)
            faces.append(geo.shade(geo.polygon_normals(group), draw.COLORS[kind], ALPHA[kind]))
            edges.append(np.tile([0.2, 0.2, 0.25, edge_alpha], (len(group), 1)))

    # a box's few faces read better with their edges; a tessellated surface's edges are noise
    add(object_polygons(obj), "object", 0.45 if obj.shape is not None and "box" in obj.shape else 0.0)
    for cone in gg.cones():
        add(cone, "cone")
    for centre, r in gg.fingertips():
        add(sphere_quads(centre, r, 16, 8), "finger")
    if gg.patches:  # finger pads: their rectangles
        add(np.array(gg.patches), "finger", 0.8)
    if not polys:
        return polys, np.zeros((0, 4)), np.zeros((0, 4))
    return polys, np.concatenate(faces), np.concatenate(edges)


def draw_grasp_3d(ax, obj: ObjectGeometry, gg: GraspGeometry, *, detailed: bool = True,
                  bounds: FloatArray | None = None) -> None:
    """Place a spatial grasp on a 3-D axes, with limits around ``bounds`` (default: the grasp's own)."""
    polys, faces, edges = _surface_layers(obj, gg)
    draw.polygons3d(ax, polys, faces, edges=edges, zorder=1.0)
    _draw_marks(ax, obj, gg, detailed, bounds)


def draw_grasp_planar(ax, obj: ObjectGeometry, gg: GraspGeometry, *, detailed: bool = True,
                      bounds: FloatArray | None = None) -> None:
    """Place a planar grasp on a 2-D axes, with limits around ``bounds`` (default: the grasp's own)."""
    from matplotlib.patches import Circle, Ellipse, Polygon, Rectangle

    face = (*draw.COLORS["object"], ALPHA["object"] + 0.1)
    s = obj.shape or {}
    if "box" in s:
        a, b = (float(v) for v in s["box"])
        ax.add_patch(Rectangle((-a / 2, -b / 2), a, b, facecolor=face, edgecolor="0.3", lw=0.8))
    elif "sphere" in s:
        ax.add_patch(Circle((0.0, 0.0), float(s["sphere"]), facecolor=face, edgecolor="0.3", lw=0.8))
    elif "ellipsoid" in s:
        a, b = (float(v) for v in s["ellipsoid"])
        ax.add_patch(Ellipse((0.0, 0.0), 2 * a, 2 * b, facecolor=face, edgecolor="0.3", lw=0.8))
    for wedge in gg.cones():
        ax.add_patch(Polygon(wedge, closed=True, facecolor=(*draw.COLORS["cone"], ALPHA["cone"]), edgecolor="none"))
    for centre, r in gg.fingertips():
        ax.add_patch(Circle(tuple(centre), r, facecolor=(*draw.COLORS["finger"], ALPHA["finger"]), edgecolor="0.4", lw=0.6))
    _draw_marks(ax, obj, gg, detailed, bounds)
    ax.grid(True, lw=0.3, alpha=0.5)


def _draw_marks(ax, obj: ObjectGeometry, gg: GraspGeometry, detailed: bool, bounds: FloatArray | None) -> None:
    """Normals, forces, contacts, the reference point (and external force, labels), limits and ticks."""
    tails, vecs = gg.normal_arrows()
    draw.arrows(ax, tails, vecs, draw.COLORS["normal"], size=gg.size, width=1.3, zorder=3.0)
    tails, vecs = gg.force_arrows()
    draw.arrows(ax, tails, vecs, draw.COLORS["force"], size=gg.size, width=2.2, zorder=4.0)
    draw.points(ax, gg.positions, draw.COLORS["contact"], s=15 if detailed else 8)
    draw.points(ax, gg.com[None, :], draw.COLORS["com"], marker="*", s=100 if detailed else 45)
    if detailed:
        tail, vec = gg.external_arrow()
        draw.arrows(ax, tail, vec, draw.COLORS["external"], size=gg.size, width=2.0, zorder=4.0)
        draw.label_points(ax, gg.positions, gg.labels, offset=-0.065 * gg.size * gg.normals)
    draw.cube_limits(ax, gg.bounds(obj) if bounds is None else bounds)
    draw.mm_ticks(ax, "xyz"[: gg.dim])


def draw_grasp(fig, spec, obj: ObjectGeometry, gg: GraspGeometry, *, title: str = "", detailed: bool = True,
               view: tuple[float, float] = VIEWS[0][1:], bounds: FloatArray | None = None):
    """One view of a grasp in a subplot slot ``spec``; returns the axes."""
    if gg.dim == 3:
        ax = draw.add_axes3d(fig, spec, elev=view[0], azim=view[1], title=title)
        draw_grasp_3d(ax, obj, gg, detailed=detailed, bounds=bounds)
    else:
        ax = fig.add_subplot(spec)
        if title:
            ax.set_title(title, pad=2)
        draw_grasp_planar(ax, obj, gg, detailed=detailed, bounds=bounds)
    return ax


def common_scale(ggs: list[GraspGeometry]) -> list[GraspGeometry]:
    """The same grasps on one force scale and scene size, so that they compare by eye."""
    from dataclasses import replace

    size = max(gg.size for gg in ggs)
    mags = [float(np.linalg.norm(gg.external_force)) for gg in ggs]
    for gg in ggs:
        if gg.forces is not None:
            mags.extend(np.linalg.norm(gg.forces, axis=1).tolist())
    per_newton, bar = geo.force_scale(mags, FORCE_LENGTH * size)
    return [replace(gg, size=size, metres_per_newton=per_newton, bar_newtons=bar) for gg in ggs]


def verdict_text(grasp: dict) -> str:
    """'force closure (margin 0.41)' / 'not force closure' / '' (optimize reports carry no verdict)."""
    fc = grasp.get("force_closure")
    if fc is None:
        return ""
    if fc:
        return f"force closure (margin {draw.fmt(grasp.get('closure_margin'))})"
    return "not force closure (separating wrench in the report)"


def forces_text(forces: dict) -> str:
    """The force problem's outcome in one phrase."""
    if not forces:
        return "forces: not computed"
    status = forces.get("status")
    objective = forces.get("objective", "")
    if status == "optimal":
        return (f"forces: optimal, {objective} = {draw.fmt(forces.get('value'), 4)}, "
                f"residual ‖Gx + w‖ = {draw.fmt(forces.get('residual'), 2)} N")
    if status == "infeasible":
        return f"forces: infeasible for {objective} (certificate wrench in the report)"
    return f"forces: {status}: {forces.get('message', '')}".rstrip(": ")


def quality_text(quality: dict | None, order: list[str] | None = None) -> str:
    """'quality: epsilon_l1 = 0.188 · min_singular = 1.41 …' in the report's metric order."""
    if not quality:
        return ""
    names = [n for n in (order or []) if n in quality] + sorted(k for k in quality if k not in (order or []))
    return "quality: " + " · ".join(f"{n} = {draw.fmt(quality[n])}" for n in names)


def grasp_caption(report: dict, grasp: dict, gg: GraspGeometry, n_grasps: int,
                  mesh_faces: tuple[int, int] | None = None) -> list[str]:
    """The caption's lines: name and grasp, verdict, forces, quality, scales."""
    head = f"{report.get('name', '')} · grasp {grasp.get('id', 0)}"
    grasps = report.get("grasps") or []
    index = next((i for i, g in enumerate(grasps) if g is grasp), 0)
    label = grasp_label(report, index) if n_grasps > 1 or grasp.get("role") else ""
    if label == "synthesized":
        start = next((g for g in grasps if g.get("role") == "start"), None)
        label += "" if start is None else f", from the start grasp {start.get('id', 0)}"
    if label:
        head += f" ({label})"
    head += f" · {report.get('command', '')}".rstrip(" ·")
    verdict = verdict_text(grasp)
    lines = [head, " · ".join(t for t in (verdict, forces_text(grasp.get("forces") or {})) if t)]
    q = quality_text(grasp.get("quality"), report.get("quality_metrics"))
    if q:
        lines.append(q)
    bar_len = FORCE_LENGTH * gg.size * 1e3
    if mesh_faces is not None and mesh_faces[0] < mesh_faces[1]:
        lines[0] += f" · mesh drawn with {mesh_faces[0]} of its {mesh_faces[1]} faces (vertex clustering)"
    lines.append(
        f"force arrows to scale: {bar_len:.3g} mm = {draw.fmt(gg.bar_newtons)} N · "
        f"external force |f_ext| = {draw.fmt(float(np.linalg.norm(gg.external_force)))} N drawn at the torque "
        f"reference point (COM) · cones: exact friction cones, height not to scale · lengths in mm"
    )
    return lines


def _contact_bars(fig, spec_fn, spec_use, grasp: dict, fn_max: float | None) -> None:
    forces = grasp.get("forces") or {}
    k = len(grasp.get("contacts") or [])
    idx = np.arange(k)
    labels = [str(c.get("name", i)) for i, c in enumerate(grasp.get("contacts") or [])]
    ok = forces.get("status") == "optimal"
    for spec, key, title, color in ((spec_fn, "normal_forces", "normal force f_n [N]", draw.COLORS["force"]),
                                    (spec_use, "friction_use", "friction use [-]", draw.COLORS["cone"])):
        ax = fig.add_subplot(spec)
        ax.set_title(title, pad=2)
        values = forces.get(key) if ok else None
        if values is None:
            ax.text(0.5, 0.5, f"forces {forces.get('status', 'not computed')}", ha="center", va="center",
                    transform=ax.transAxes)
            ax.set_xticks([])
            ax.set_yticks([])
            continue
        ax.bar(idx, np.asarray(values, dtype=float), color=color, width=0.6)
        ax.set_xticks(idx, labels)
        ax.grid(True, axis="y", lw=0.3, alpha=0.6)
        if key == "friction_use":
            ax.axhline(1.0, color="0.2", lw=0.8, ls="--")
            ax.set_ylim(0.0, 1.1)
        elif fn_max is not None:
            ax.axhline(fn_max, color="0.2", lw=0.8, ls="--")
            ax.text(k - 0.5, fn_max, f" bound {draw.fmt(fn_max)} N", va="bottom", ha="right", fontsize=7)


def grasp_picture(ctx: ReportContext, obj: ObjectGeometry, index: int = 0) -> bytes:
    """The PNG of grasp ``index`` of a report: views, per-contact bars, caption."""

    report = ctx.report
    grasps = report.get("grasps") or []
    grasp = grasps[index]
    gg = grasp_geometry(report, grasp, obj, finger_radii(ctx, grasp))
    fn_max = getattr(getattr(ctx.spec, "forces", None), "max_normal_force", None)
    drawn = obj.coarsened(MAX_FACES)
    with figure(WIDTH, HEIGHT) as fig:
        caption_h = 0.13
        gs = fig.add_gridspec(2, 3, left=0.03, right=0.985, bottom=caption_h + 0.04, top=0.92,
                              width_ratios=(1.0, 1.0, 0.62), wspace=0.18, hspace=0.24)
        if gg.dim == 3:
            slots = (gs[0, 0], gs[0, 1], gs[1, 0], gs[1, 1])
            for slot, (title, elev, azim) in zip(slots, VIEWS):
                ax = draw.add_axes3d(fig, slot, elev=elev, azim=azim, title=title)
                draw_grasp_3d(ax, drawn, gg)
                draw.hide_depth_axis(ax, elev, azim)
        else:
            ax = fig.add_subplot(gs[:, 0:2])
            ax.set_title("plane (x–y)", pad=2)
            draw_grasp_planar(ax, drawn, gg)
        _contact_bars(fig, gs[0, 2], gs[1, 2], grasp, fn_max)
        entries = [("patch", "object", draw.COLORS["object"]), ("o", "contact", draw.COLORS["contact"]),
                   ("line", "inward normal", draw.COLORS["normal"]), ("patch", "friction cone", draw.COLORS["cone"]),
                   ("line", "contact force", draw.COLORS["force"]), ("line", "external force", draw.COLORS["external"]),
                   ("*", "torque reference (COM)", draw.COLORS["com"])]
        if gg.fingertips():
            entries.append(("patch", "fingertip", draw.COLORS["finger"]))
        draw.legend(fig, entries, loc="upper center", ncol=len(entries), anchor=(0.5, 0.995))
        mesh_faces = None if obj.faces is None else (len(drawn.faces), len(obj.faces))
        draw.caption(fig, grasp_caption(report, grasp, gg, len(grasps), mesh_faces), height=caption_h)
        return png_bytes(fig)
