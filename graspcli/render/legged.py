"""The legged-stance picture: support polygon, centre-of-mass projection, foot forces.

Drawn from a legged report (contract §4: a top-level ``forces`` block with
``foot_forces`` in the world frame) and, for the stance's geometry when the
report leaves it out, the spec (contract §2.2: ``feet``, ``body``, ``task``).
Report keys used when present: ``feet`` (contact records), ``center_of_mass``,
``gravity``, ``support_polygon`` (names of the vertices, in order) and
``stability_margin``, drawn as given; a report without them gets them from
:func:`graspcli.geometry.support.support_polygon`, the function that writes
them, so a picture never disagrees with its report. The support plane is
drawn in :func:`graspcli.geometry.support.ground_basis` (the contract's frame
rule), the basis the polygon's order refers to.

Without gravity (``task.gravity`` zero) a stance has no support polygon and
its report gives ``stability_margin: null``: the picture draws the feet, cones
and forces all the same, seen along the ground's normal (the mean of the feet's
normals, or the world's up, +z or +y planar, when they cancel), and says that
the margin is undefined instead of drawing one.

Left: an isometric view with each foot's exact friction cone (opening along
its normal, the side the ground's force comes from), the foot forces to scale,
the centre of mass with the weight, and its projection along gravity onto the
support plane. Right: the support plane seen along gravity, with the polygon,
the projected centre of mass, the largest circle about it inside the polygon
(radius = stability margin), and the tangential part of each foot force.
Planar stances (positions [x, y], gravity in the plane) show the support
interval on the ground line instead.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspcli.render import draw
from graspcli.geometry.support import ground_basis, has_gravity, support_polygon
from graspcli.render import geometry as geo
from graspcli.render.figure import figure, png_bytes
from graspcli.render.grasp import forces_text
from graspcli.render.scene import ReportContext, members, spec_section
from graspcli.tol import WORLD_AXIS_TOL, ZERO_NORMAL
from graspcli.typed import FloatArray

WIDTH, HEIGHT = 1200, 700  # [px]
FORCE_LENGTH, CONE_HEIGHT = 0.45, 0.12  # fractions of the stance's size


@dataclass(frozen=True)
class Stance:
    """A legged stance for drawing, world frame [m] (d = 2 or 3).

    Attributes
    ----------
    names : tuple of str
    positions, normals : (k, d) float
    mu : (k,) float
    forces : (k, d) float or None
        Foot forces on the robot [N].
    com : (d,) float
    gravity : (d,) float
        [m/s²]
    mass : float or None
        [kg]
    hull : (h,) int
        Indices of the support polygon's vertices (the report's ``support_polygon``),
        counter-clockwise in the ground basis; empty without gravity (no polygon).
    basis : (d−1, d) float
        Orthonormal axes of the plane (line) perpendicular to gravity: the rows
        of :func:`graspcli.geometry.support.ground_basis`; without gravity, of
        the plane perpendicular to :attr:`up`.
    patches : tuple of (4, 3) float
        The rectangles of patch feet (``forces.patches``), world frame [m].
    cops : (q, 3) float
        Their centres of pressure (those with a load), world frame [m].
    """

    names: tuple[str, ...]
    positions: FloatArray
    normals: FloatArray
    mu: FloatArray
    forces: FloatArray | None
    com: FloatArray
    gravity: FloatArray
    mass: float | None
    hull: np.ndarray
    basis: FloatArray
    patches: tuple[FloatArray, ...] = ()
    cops: FloatArray | None = None

    @property
    def has_gravity(self) -> bool:
        """Whether the stance has a gravity direction (else no support polygon and no margin)."""
        return has_gravity(self.gravity)

    @property
    def up(self) -> FloatArray:
        """(d,) unit normal of the support plane, out of the ground [-]: against gravity, else :func:`ground_normal`."""
        return -geo.unit(self.gravity) if self.has_gravity else ground_normal(self.normals)

    @property
    def dim(self) -> int:
        return int(self.positions.shape[1])

    @property
    def size(self) -> float:
        pts = np.vstack((self.positions, self.com))
        s = float(np.linalg.norm(pts.max(axis=0) - pts.min(axis=0)))
        return s if s > 0 else 1.0

    def ground(self, x: FloatArray) -> FloatArray:
        """Coordinates (…, d−1) of points in the ground basis."""
        return np.asarray(x, dtype=float) @ self.basis.T

    def com_projection(self) -> FloatArray:
        """The centre of mass moved along gravity (without gravity: along :attr:`up`) onto the feet's mean height (d,) [m]."""
        g = self.up
        p0 = self.positions.mean(axis=0)
        return self.com - ((self.com - p0) @ g) * g

    def margin(self) -> float | None:
        """Static stability margin [m] (> 0 inside), as a legged report computes it, for reports without one.

        ``None`` without gravity: undefined, as the report has it (``stability_margin: null``).
        """
        if not self.has_gravity:
            return None
        return support_polygon(self.positions, self.com, self.gravity).margin


def ground_normal(normals: FloatArray) -> FloatArray:
    """(d,) the ground's normal of a stance without gravity: the mean of its feet's unit normals [-].

    Feet on one ground share that normal, and the contract has foot normals point up out of
    the ground. Normals that cancel (feet braced against opposite walls) give the world's up
    (+z, or +y for planar stances), the direction a legged spec's gravity is written against.
    """
    N = np.asarray(normals, dtype=float)
    m = N.mean(axis=0)
    if float(np.linalg.norm(m)) > ZERO_NORMAL:
        return geo.unit(m)
    up = np.zeros(N.shape[1])
    up[-1] = 1.0
    return up


def _vec(x, d: int) -> FloatArray:
    v = np.asarray(x, dtype=float).reshape(-1)
    if v.size != d:
        raise ValueError(f"expected a {d}-vector, got {v.tolist()}")
    return v


def stance(ctx: ReportContext) -> Stance:
    """The stance of a legged report, completed from its spec where the report is silent.

    Raises
    ------
    ValueError
        No feet in the report or spec, or vectors of the wrong dimension.
    """
    r = ctx.report
    d, feet, defaults, names = members(ctx, "feet")
    P = np.array([_vec(f["position"], d) for f in feet])
    up = [0.0, 1.0] if d == 2 else [0.0, 0.0, 1.0]
    N = np.array([geo.unit(_vec(f.get("normal", up), d)) for f in feet])
    mu = np.array([float(f.get("mu", defaults.get("mu", 0.5))) for f in feet])
    body = spec_section(ctx, "body") or {}
    com = _vec(r.get("center_of_mass", body.get("center_of_mass")), d)
    task = spec_section(ctx, "task") or {}
    g = r.get("gravity", task.get("gravity"))
    gravity = _vec(g, d) if g is not None else np.array([0.0, -9.81] if d == 2 else [0.0, 0.0, -9.81])
    mass = r.get("mass", body.get("mass"))
    f = r.get("forces") or {}
    forces = None
    if f.get("status") == "optimal":
        ff = f.get("foot_forces", f.get("contact_forces"))
        forces = np.array([_vec(v, d) for v in ff]) if ff is not None else None
    if has_gravity(gravity):
        basis = ground_basis(gravity).T
        given = r.get("support_polygon")
        if isinstance(given, list) and given and all(n in names for n in given):
            hull = np.array([names.index(n) for n in given], dtype=int)
        else:
            hull = np.array(support_polygon(P, com, gravity).vertices, dtype=int)
    else:  # no gravity: no support polygon (the report has none); the plane faces the ground's normal
        basis = ground_basis(-ground_normal(N)).T
        hull = np.zeros(0, dtype=int)
    patches, cops = _patch_outlines(f.get("patches") or [])
    return Stance(names, P, N, mu, forces, com, gravity, None if mass is None else float(mass), hull, basis,
                  patches, cops)


def _patch_outlines(entries: list[dict]) -> tuple[tuple[FloatArray, ...], FloatArray | None]:
    """The rectangles (corners at ±a/2, ±b/2 along the frame's t1, t2) and CoPs of a report's ``forces.patches``."""
    signs = np.array([[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]])
    rects, cops = [], []
    for e in entries:
        R, c, half = np.asarray(e["frame"], dtype=float), np.asarray(e["position"], dtype=float), 0.5 * np.asarray(e["size"])
        rects.append(c + (signs * half) @ R[:, :2].T)
        if e.get("cop") is not None:
            cops.append(c + np.asarray(e["cop"], dtype=float) @ R[:, :2].T)
    return tuple(rects), (np.array(cops) if cops else None)


def _scale(st: Stance) -> tuple[float, float]:
    mags = [] if st.forces is None else list(np.linalg.norm(st.forces, axis=1))
    if st.mass is not None:
        mags.append(st.mass * float(np.linalg.norm(st.gravity)))
    return geo.force_scale(mags, FORCE_LENGTH * st.size)


def _draw_side(ax, st: Stance, per_newton: float) -> None:
    """The stance in its own space (3-D isometric, or the plane for planar stances)."""
    h = CONE_HEIGHT * st.size
    proj = st.com_projection()
    weight = None if st.mass is None else st.mass * st.gravity
    pts = [st.positions, st.com[None, :], proj[None, :]]
    if st.dim == 3:
        cones = [geo.cone_polygons(p, n, mu, h) for p, n, mu in zip(st.positions, st.normals, st.mu)]
        polys = [tri for cone in cones for tri in cone]
        faces = [geo.shade(geo.polygon_normals(c), draw.COLORS["cone"], 0.3) for c in cones]
        for rect in st.patches:
            ring = np.vstack((rect, rect[:1]))
            ax.plot(ring[:, 0], ring[:, 1], ring[:, 2], color=draw.COLORS["contact"], lw=1.0, zorder=4)
        ground = st.positions[st.hull]
        if len(ground) >= 3:
            polys.append(ground)
            faces.append(np.array([[*draw.COLORS["support"], 0.25]]))
        draw.polygons3d(ax, polys, np.concatenate(faces))
        pts += [c.reshape(-1, 3) for c in cones]
    else:
        from matplotlib.patches import Polygon

        for p, n, mu in zip(st.positions, st.normals, st.mu):
            wedge = geo.planar_wedge(p, n, mu, h)
            ax.add_patch(Polygon(wedge, facecolor=(*draw.COLORS["cone"], 0.3), edgecolor="none"))
            pts.append(wedge)
        if len(st.hull):  # no gravity: no support interval
            lo, hi = st.positions[st.hull[0]], st.positions[st.hull[-1]]  # one foot: a point
            ax.plot([lo[0], hi[0]], [lo[1], hi[1]], color=draw.COLORS["support"], lw=5, alpha=0.5,
                    solid_capstyle="butt")
    if st.forces is not None:
        draw.arrows(ax, st.positions, per_newton * st.forces, draw.COLORS["force"], size=st.size, width=2.2)
    if weight is not None:
        draw.arrows(ax, st.com[None, :], per_newton * weight[None, :], draw.COLORS["external"], size=st.size, width=2.0)
    if st.has_gravity:  # the COM's projection along gravity (none without gravity)
        line = np.vstack((st.com, proj))
        if st.dim == 3:
            ax.plot(line[:, 0], line[:, 1], line[:, 2], color=draw.COLORS["com"], lw=1.0, ls=":", zorder=3)
        else:
            ax.plot(line[:, 0], line[:, 1], color=draw.COLORS["com"], lw=1.0, ls=":", zorder=3)
    draw.points(ax, st.positions, draw.COLORS["contact"], s=20)
    draw.points(ax, st.com[None, :], draw.COLORS["com"], marker="*", s=120)
    if st.has_gravity:
        draw.points(ax, proj[None, :], draw.COLORS["com"], marker="x", s=50)
    draw.label_points(ax, st.positions, st.names, offset=np.tile(0.04 * st.size * st.up, (len(st.names), 1)))
    if st.forces is not None:
        pts.append(st.positions + per_newton * st.forces)
    if weight is not None:
        pts.append(st.com[None, :] + per_newton * weight[None, :])
    allp = np.vstack(pts)
    draw.cube_limits(ax, np.array([allp.min(axis=0) - 0.02 * st.size, allp.max(axis=0) + 0.02 * st.size]))
    if st.dim == 2:
        ax.grid(True, lw=0.3, alpha=0.5)


def _draw_support(ax, st: Stance, per_newton: float, margin: float | None) -> None:
    """The support plane seen along gravity (3-D stances); without gravity, the feet seen along the ground's normal."""
    from matplotlib.patches import Circle, Polygon

    feet = st.ground(st.positions)
    q = st.ground(st.com_projection())
    poly = feet[st.hull]
    if len(poly) >= 3:
        ax.add_patch(Polygon(poly, closed=True, facecolor=(*draw.COLORS["support"], 0.18),
                             edgecolor=draw.COLORS["support"], lw=1.5))
    elif len(poly):
        ax.plot(poly[:, 0], poly[:, 1], color=draw.COLORS["support"], lw=1.5)
    if margin is not None and margin > 0:
        ax.add_patch(Circle(tuple(q), margin, facecolor="none", edgecolor=draw.COLORS["com"], lw=1.0, ls="--"))
    if st.forces is not None:
        tangential = st.ground(st.forces)
        draw.arrows(ax, feet, per_newton * tangential, draw.COLORS["force"], size=st.size, width=2.0)
        up = st.up
        for p, f, name in zip(feet, st.forces, st.names):
            ax.annotate(f"{name}: f_n {float(f @ up):.3g} N", tuple(p), textcoords="offset points", xytext=(4, -11),
                        fontsize=7)
    for rect in st.patches:  # patch feet: their soles, and the centres of pressure the report gives
        ring = st.ground(np.vstack((rect, rect[:1])))
        ax.plot(ring[:, 0], ring[:, 1], color=draw.COLORS["contact"], lw=1.0)
    if st.cops is not None:
        c = st.ground(st.cops)
        ax.scatter(c[:, 0], c[:, 1], color=draw.COLORS["force"], marker="+", s=60, zorder=6)
    ax.scatter(feet[:, 0], feet[:, 1], color=draw.COLORS["contact"], s=20, zorder=5)
    ax.scatter([q[0]], [q[1]], color=draw.COLORS["com"], marker="x" if st.has_gravity else "*",
               s=60 if st.has_gravity else 120, zorder=6)
    r = 0.0 if margin is None else abs(margin)
    allp = np.vstack((feet, q[None, :], q[None, :] + r, q[None, :] - r))
    pad = 0.2 * float(np.max(allp.max(axis=0) - allp.min(axis=0)) or 1.0)  # room for the labels
    draw.cube_limits(ax, np.array([allp.min(axis=0) - pad, allp.max(axis=0) + pad]), pad=0.0)
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.set_xlabel(_axis_label("u", st.basis[0]))
    ax.set_ylabel(_axis_label("v", st.basis[1]))


def _axis_label(symbol: str, axis: FloatArray) -> str:
    """``ground axis u = −y [m]`` when the ground axis is a world axis, else ``ground axis u [m]``."""
    k = int(np.argmax(np.abs(axis)))
    if abs(float(axis[k])) <= 1.0 - WORLD_AXIS_TOL:
        return f"ground axis {symbol} [m]"
    sign = "" if axis[k] > 0 else "−"
    return f"ground axis {symbol} = {sign}{'xyz'[k]} [m]"


def legged_caption(report: dict, st: Stance, margin: float | None, per_newton: float, bar: float) -> list[str]:

    lines = [f"{report.get('name', '')} · legged stance, {len(st.names)} feet · {report.get('command', '')}".rstrip(" ·")]
    if margin is None:
        stable = (f"no gravity: no support polygon, stability margin undefined · seen along the ground normal "
                  f"[{', '.join(draw.fmt(float(x)) for x in st.up)}]")
        lines.append(f"{stable} · {forces_text(report.get('forces') or {})}")
    else:
        stable = "statically stable" if margin > 0 else "not statically stable (COM projection outside the support)"
        lines.append(f"{stable}: stability margin {draw.fmt(margin)} m · {forces_text(report.get('forces') or {})}")
    closure = report.get("closure") or {}
    extra = []
    if closure.get("force_closure") is not None:
        extra.append("stance force closure: " + ("yes" if closure["force_closure"] else "no"))
    fu = (report.get("forces") or {}).get("friction_use")
    if fu:
        extra.append(f"largest friction use {draw.fmt(max(fu))}")
    if extra:
        lines.append(" · ".join(extra))
    lines.append(f"force arrows to scale: {FORCE_LENGTH * st.size:.3g} m = {draw.fmt(bar)} N · "
                 "cones: exact friction cones at the feet, height not to scale"
                 + (" · x: COM projected along gravity" if st.has_gravity else "")
                 + (" · patch soles outlined, +: CoP" if st.patches else ""))
    return lines


def legged_picture(ctx: ReportContext) -> bytes:
    """The PNG of a legged report."""

    st = stance(ctx)
    given = ctx.report.get("stability_margin")
    margin = float(given) if isinstance(given, (int, float)) and not isinstance(given, bool) else st.margin()
    if not st.has_gravity:
        margin = None  # undefined without gravity, whatever an edited report says
    per_newton, bar = _scale(st)
    with figure(WIDTH, HEIGHT) as fig:
        caption_h = 0.15
        gs = fig.add_gridspec(1, 2, left=0.04, right=0.98, bottom=caption_h + 0.05, top=0.90, width_ratios=(1.15, 1.0),
                              wspace=0.12)
        if st.dim == 3:
            ax = draw.add_axes3d(fig, gs[0, 0], elev=22.0, azim=-60.0, title="stance (isometric, world frame)")
            _draw_side(ax, st, per_newton)
            ax2 = fig.add_subplot(gs[0, 1])
            ax2.set_title("support polygon, seen along gravity" if st.has_gravity
                          else "feet, seen along the ground normal (no gravity: no support polygon)", pad=3)
            _draw_support(ax2, st, per_newton, margin)
        else:
            ax = fig.add_subplot(gs[0, :])
            ax.set_title("stance (plane)", pad=3)
            _draw_side(ax, st, per_newton)
        entries = [("o", "foot", draw.COLORS["contact"]), ("patch", "friction cone", draw.COLORS["cone"]),
                   ("line", "foot force", draw.COLORS["force"]), ("line", "weight", draw.COLORS["external"]),
                   ("*", "centre of mass", draw.COLORS["com"]), ("x", "COM projection", draw.COLORS["com"]),
                   ("patch", "support polygon", draw.COLORS["support"])]
        if not st.has_gravity:  # nothing to project along, no polygon
            entries = [e for e in entries if e[1] not in ("weight", "COM projection", "support polygon")]
        draw.legend(fig, entries, loc="upper center", ncol=len(entries), anchor=(0.5, 0.995))
        draw.caption(fig, legged_caption(ctx.report, st, margin, per_newton, bar), height=caption_h)
        return png_bytes(fig)


def pictures(ctx: ReportContext) -> dict[str, bytes]:
    """``legged``: the stance picture (nothing when the report failed)."""
    return {"legged": legged_picture(ctx)}
