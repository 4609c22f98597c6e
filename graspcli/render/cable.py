"""Cable-robot pictures: frame, platform and cables coloured by tension; the feasible workspace.

Drawn from a cable report (contract §4: ``tensions`` in cable order, at the
top level or in the ``forces`` block; ``workspace`` with ``feasible`` and
``total`` counts and the table ``NAME.workspace.csv`` beside the report) and
the geometry from the report's ``cables``/``pose`` or, when the report leaves
them out, from the spec (contract §2.3: ``cables`` with ``anchor`` in the
world frame and ``attachment`` in the platform frame, ``pose`` with
``position`` and ``rpy`` (XYZ fixed axes) or, planar, ``angle``).

``NAME.cable.png``: the frame (the anchors' bounding box), the platform (the
hull of its attachment points) and each cable from attachment to anchor,
coloured by (t − t_min)/(t_max − t_min) — 0 at the lower bound, 1 at the
upper — beside a bar chart of the tensions within their bounds.

``NAME.workspace.png``: the scanned poses, feasible ones coloured by their
smallest tension margin and infeasible ones grey, as a 3-D scatter, and the
grid slice at the height nearest the platform's (planar robots: the plane).
A scan of workspace criteria colours by the ``capacity_margin`` column
instead (the distance of the required wrench set inside the available one)
and marks as feasible the poses that meet every criterion; with scanned
orientations it draws the total orientation workspace
(``NAME.orientation_workspace.csv``: positions feasible at every orientation,
coloured by their smallest capacity margin).
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from graspcli.geometry.se3 import rpy_matrix
from graspcli.geometry.support import convex_hull_2d
from graspcli.render import draw
from graspcli.render import geometry as geo
from graspcli.render.figure import figure, png_bytes
from graspcli.render.grasp import forces_text
from graspcli.render.scene import ReportContext, members, spec_section
from graspcli.tol import FLAT_COLOUR_RANGE_RTOL
from graspcli.typed import FloatArray

WIDTH, HEIGHT = 1200, 700  # [px]
#: More scanned poses than this are thinned (with a fixed seed) in the 3-D
#: scatter only; the slice always shows every pose of its level.
SCATTER_MAX = 20000
SCATTER_SEED = 0
CMAP_TENSION, CMAP_MARGIN = "plasma", "viridis"


@dataclass(frozen=True)
class CableRig:
    """A cable robot at one pose, world frame [m] (d = 2 or 3).

    Attributes
    ----------
    names : tuple of str
    anchors : (m, d) float
    attachments : (m, d) float
        Attachment points in the world frame (the platform frame moved by the pose).
    t_min, t_max : (m,) float
        Tension bounds [N] (t_max = inf when unbounded).
    tensions : (m,) float or None
        [N]; None when the force problem had no solution.
    position : (d,) float
        The platform's pose [m].
    """

    names: tuple[str, ...]
    anchors: FloatArray
    attachments: FloatArray
    t_min: FloatArray
    t_max: FloatArray
    tensions: FloatArray | None
    position: FloatArray

    @property
    def dim(self) -> int:
        return int(self.anchors.shape[1])

    def relative_tension(self) -> FloatArray | None:
        """(t − t_min)/(t_max − t_min) per cable; unbounded cables use the largest tension as t_max."""
        if self.tensions is None:
            return None
        top = np.where(np.isfinite(self.t_max), self.t_max, max(float(np.max(self.tensions)), 1e-300))
        span = np.where(top > self.t_min, top - self.t_min, 1.0)
        return (self.tensions - self.t_min) / span


def _rotation(pose: dict, d: int) -> FloatArray:
    if pose.get("rotation") is not None:
        return np.asarray(pose["rotation"], dtype=float).reshape(d, d)
    if d == 2:
        a = float(pose.get("angle", 0.0) or 0.0)
        return np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    return rpy_matrix(pose.get("rpy") or (0.0, 0.0, 0.0))


def tensions_of(report: dict) -> list | None:
    """The report's tensions: top-level ``tensions`` or ``forces.tensions``; None unless optimal."""
    forces = report.get("forces") or {}
    t = report.get("tensions", forces.get("tensions"))
    if t is None or forces.get("status", "optimal") != "optimal":
        return None
    return t


def rig(ctx: ReportContext) -> CableRig:
    """The cable robot of a report, completed from its spec where the report is silent.

    Raises
    ------
    ValueError
        No cables, or vectors of the wrong dimension.
    """
    r = ctx.report
    d, cables, defaults, names = members(ctx, "cables")
    pose = r.get("pose") or spec_section(ctx, "pose") or {}
    position = np.asarray(pose.get("position", np.zeros(d)), dtype=float).reshape(d)
    R = _rotation(pose, d)
    anchors = np.array([np.asarray(c["anchor"], dtype=float).reshape(d) for c in cables])
    attach = np.array([position + R @ np.asarray(c["attachment"], dtype=float).reshape(d) for c in cables])

    def bound(c: dict, key: str, default: float) -> float:
        v = c.get(key, defaults.get(key, default))
        return default if v is None else float(v)

    t_min = np.array([bound(c, "min_tension", 0.0) for c in cables])
    t_max = np.array([bound(c, "max_tension", np.inf) for c in cables])
    t = tensions_of(r)
    tensions = None if t is None else np.asarray(t, dtype=float).reshape(len(cables))
    return CableRig(names, anchors, attach, t_min, t_max, tensions, position)


def frame_edges(anchors: FloatArray) -> list[FloatArray]:
    """Edges (2, d) of the anchors' axis-aligned bounding box: the robot's frame."""
    lo, hi = anchors.min(axis=0), anchors.max(axis=0)
    d = anchors.shape[1]
    corners = np.array([[(hi if (k >> i) & 1 else lo)[i] for i in range(d)] for k in range(2**d)])
    edges = []
    for a in range(2**d):
        for i in range(d):
            b = a | (1 << i)
            if b != a and not np.allclose(corners[a], corners[b]):
                edges.append(np.array([corners[a], corners[b]]))
    return edges


def platform_polygons(points: FloatArray) -> list[FloatArray]:
    """The platform as polygons: the convex hull of its attachment points (3-D), or
    their hull in their own plane when they are coplanar."""
    from scipy.spatial import ConvexHull, QhullError

    if len(points) >= 4:
        try:
            hull = ConvexHull(points)
            return [points[s] for s in hull.simplices]
        except QhullError:
            pass
    if len(points) >= 3:
        c = points.mean(axis=0)
        basis = np.linalg.svd(points - c, full_matrices=False)[2][:2]
        idx = convex_hull_2d((points - c) @ basis.T)
        if len(idx) >= 3:
            return [points[idx]]
    return []


def _colormap(name: str):
    import matplotlib

    return matplotlib.colormaps[name]


def _frame(ax, rg: CableRig) -> None:
    for e in frame_edges(rg.anchors):
        if rg.dim == 3:
            ax.plot(e[:, 0], e[:, 1], e[:, 2], color=draw.COLORS["frame"], lw=0.8, alpha=0.7, zorder=1)
        else:
            ax.plot(e[:, 0], e[:, 1], color=draw.COLORS["frame"], lw=0.8, alpha=0.7, zorder=1)
    draw.points(ax, rg.anchors, draw.COLORS["frame"], marker="s", s=22)


def _draw_rig(ax, rg: CableRig) -> None:
    from matplotlib.colors import Normalize

    _frame(ax, rg)
    rel = rg.relative_tension()
    cmap = _colormap(CMAP_TENSION)
    norm = Normalize(0.0, 1.0)
    for i in range(len(rg.names)):
        seg = np.array([rg.attachments[i], rg.anchors[i]])
        style = {"color": "0.55", "ls": "--", "lw": 1.5} if rel is None else {"color": cmap(norm(rel[i])), "lw": 2.6}
        if rg.dim == 3:
            ax.plot(seg[:, 0], seg[:, 1], seg[:, 2], zorder=3, **style)
        else:
            ax.plot(seg[:, 0], seg[:, 1], zorder=3, **style)
    if rg.dim == 3:
        polys = platform_polygons(rg.attachments)
        if polys:
            draw.polygons3d(ax, polys, geo.shade(geo.polygon_normals(np.array([p[:3] for p in polys])),
                                                 draw.COLORS["platform"], 0.7), zorder=2)
    else:
        from matplotlib.patches import Polygon

        idx = convex_hull_2d(rg.attachments)
        if len(idx) >= 3:
            ax.add_patch(Polygon(rg.attachments[idx], facecolor=(*draw.COLORS["platform"], 0.7), edgecolor="0.3", lw=0.8))
    draw.points(ax, rg.attachments, draw.COLORS["contact"], s=10)
    draw.points(ax, rg.position[None, :], draw.COLORS["com"], marker="*", s=90)
    draw.label_points(ax, 0.5 * (rg.attachments + rg.anchors), rg.names)
    allp = np.vstack((rg.anchors, rg.attachments))
    draw.cube_limits(ax, np.array([allp.min(axis=0), allp.max(axis=0)]))
    if rg.dim == 2:
        ax.grid(True, lw=0.3, alpha=0.5)


def _tension_bars(ax, rg: CableRig) -> None:
    idx = np.arange(len(rg.names))
    ax.set_title("tensions within their bounds [N]", pad=3)
    finite_max = np.where(np.isfinite(rg.t_max), rg.t_max, np.nan)
    ax.hlines(rg.t_min, idx - 0.38, idx + 0.38, color="0.2", lw=1.2, label="t_min")
    ax.hlines(finite_max, idx - 0.38, idx + 0.38, color="0.2", lw=1.2, ls="--", label="t_max")
    if rg.tensions is not None:
        cmap = _colormap(CMAP_TENSION)
        ax.bar(idx, rg.tensions, width=0.55, color=[cmap(float(np.clip(v, 0, 1))) for v in rg.relative_tension()])
    else:
        ax.text(0.5, 0.5, "no tension distribution", ha="center", va="center", transform=ax.transAxes)
    ax.set_xticks(idx, rg.names, rotation=30 if len(rg.names) > 4 else 0, ha="right" if len(rg.names) > 4 else "center")
    ax.grid(True, axis="y", lw=0.3, alpha=0.6)
    ax.legend(loc="best", fontsize=7, frameon=True, framealpha=0.9)


def cable_caption(report: dict, rg: CableRig) -> list[str]:

    lines = [f"{report.get('name', '')} · cable robot, {len(rg.names)} cables · {report.get('command', '')}".rstrip(" ·")]
    lines.append(forces_text(report.get("forces") or {}))
    if rg.tensions is not None:
        rel = rg.relative_tension()
        lines.append(f"tensions {draw.fmt(rg.tensions.min())}–{draw.fmt(rg.tensions.max())} N · "
                     f"relative to bounds {draw.fmt(rel.min())}–{draw.fmt(rel.max())}")
    ws = report.get("workspace")
    if isinstance(ws, dict) and ws.get("total") and ws.get("criteria"):
        what = " + ".join(str(c).replace("_", "-") for c in ws["criteria"])
        at_pose = []
        if report.get("capacity_margin") is not None:
            at_pose.append(f"capacity margin {draw.fmt(report['capacity_margin'])} N")
        if report.get("wrench_closure") is not None:
            at_pose.append("wrench closure" if report["wrench_closure"] else "not wrench closure")
        lines.append(f"{what} workspace: {ws.get('feasible')} of {ws.get('total')} scanned poses"
                     + (f" · at the pose: {', '.join(at_pose)}" if at_pose else ""))
    elif isinstance(ws, dict) and ws.get("total"):
        lines.append(f"wrench-feasible workspace: {ws.get('feasible')} of {ws.get('total')} scanned poses")
    lines.append("cable colour: (t − t_min)/(t_max − t_min), 0 at the lower bound, 1 at the upper · frame: the anchors' "
                 "bounding box · ★ platform pose")
    return lines


def cable_picture(ctx: ReportContext) -> bytes:
    """The PNG of a cable report at its pose."""
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize


    rg = rig(ctx)
    with figure(WIDTH, HEIGHT) as fig:
        caption_h = 0.16
        gs = fig.add_gridspec(1, 3, left=0.03, right=0.97, bottom=caption_h + 0.06, top=0.93,
                              width_ratios=(1.4, 0.035, 1.0), wspace=0.22)
        if rg.dim == 3:
            ax = draw.add_axes3d(fig, gs[0, 0], elev=20.0, azim=-60.0, title="cables at the pose (world frame)")
        else:
            ax = fig.add_subplot(gs[0, 0])
            ax.set_title("cables at the pose (plane)", pad=3)
        _draw_rig(ax, rg)
        fig.colorbar(ScalarMappable(Normalize(0.0, 1.0), _colormap(CMAP_TENSION)), cax=fig.add_subplot(gs[0, 1]),
                     label="(t − t_min)/(t_max − t_min)")
        _tension_bars(fig.add_subplot(gs[0, 2]), rg)
        draw.caption(fig, cable_caption(ctx.report, rg), height=caption_h)
        return png_bytes(fig)


@dataclass(frozen=True)
class WorkspaceScan:
    """Scanned poses of a workspace table: positions (n, d) [m], feasible (n,), margin (n,) [N] (NaN when absent)."""

    positions: FloatArray
    feasible: np.ndarray
    margin: FloatArray
    margin_column: str | None


def _truth(text: str) -> bool:
    t = text.strip().lower()
    if t in ("true", "1", "yes"):
        return True
    if t in ("false", "0", "no", ""):
        return False
    raise ValueError(f"expected true/false in column 'feasible', got {text!r}")


def read_workspace(path: Path, d: int) -> WorkspaceScan:
    """Read ``NAME.workspace.csv``: columns x, y[, z], feasible, and a margin column.

    The margin column is ``capacity_margin`` (a criteria scan), else
    ``tension_margin``, or else the first whose name contains ``margin``.

    Raises
    ------
    ValueError
        Missing columns or unreadable cells (with the row number).
    """
    with open(path, newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
        header = rows[0].keys() if rows else []
    axes = ("x", "y", "z")[:d]
    missing = [c for c in (*axes, "feasible") if c not in header]
    if missing:
        raise ValueError(f"{path}: missing column(s) {', '.join(missing)} (have {', '.join(header)})")
    mcol = next((c for c in ("capacity_margin", "tension_margin") if c in header),
                next((c for c in header if "margin" in c), None))
    pos, feas, margin = [], [], []
    for i, row in enumerate(rows, start=2):
        try:
            pos.append([float(row[a]) for a in axes])
            feas.append(_truth(row["feasible"]))
            cell = (row.get(mcol) or "").strip() if mcol else ""
            margin.append(float(cell) if cell else np.nan)
        except ValueError as exc:
            raise ValueError(f"{path}: line {i}: {exc}") from None
    return WorkspaceScan(np.array(pos, dtype=float).reshape(-1, d), np.array(feas, dtype=bool),
                         np.array(margin, dtype=float), mcol)


def workspace_table(ctx: ReportContext) -> Path | None:
    """The workspace CSV beside the report, if it exists: the total orientation workspace's
    (``workspace.total_orientation.table``) when orientations were scanned, else ``workspace.table`` or
    ``NAME.workspace.csv``."""
    ws = ctx.report.get("workspace")
    names = []
    total = ws.get("total_orientation") if isinstance(ws, dict) else None
    if isinstance(total, dict) and isinstance(total.get("table"), str):
        names.append(Path(total["table"]).name)
    if isinstance(ws, dict) and isinstance(ws.get("table"), str):
        names.append(Path(ws["table"]).name)
    names.append(f"{ctx.stem}.workspace.csv")
    for n in names:
        p = ctx.folder / n
        if p.is_file():
            return p
    return None


def _slice_level(scan: WorkspaceScan, z: float) -> float:
    levels = np.unique(scan.positions[:, 2])
    return float(levels[int(np.argmin(np.abs(levels - z)))])


def _scatter_map(ax, pts: FloatArray, scan: WorkspaceScan, mask: np.ndarray, norm, cmap) -> None:
    ok = mask & scan.feasible
    bad = mask & ~scan.feasible
    if np.any(bad):
        ax.scatter(pts[bad, 0], pts[bad, 1], color=draw.COLORS["infeasible"], marker="x", s=14, lw=0.8, zorder=2)
    if np.any(ok):
        col = np.where(np.isfinite(scan.margin[ok]), scan.margin[ok], norm.vmin)
        ax.scatter(pts[ok, 0], pts[ok, 1], c=col, cmap=cmap, norm=norm, s=26, marker="s", zorder=3)


def workspace_picture(ctx: ReportContext, table: Path) -> bytes:
    """The PNG of a cable report's workspace scan."""
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize


    rg = rig(ctx)
    scan = read_workspace(table, rg.dim)
    m = scan.margin[scan.feasible & np.isfinite(scan.margin)]
    lo, hi = (float(m.min()), float(m.max())) if m.size else (0.0, 1.0)
    if hi - lo <= FLAT_COLOUR_RANGE_RTOL * max(1.0, abs(hi)):  # one margin everywhere (or rounding noise): one colour, a readable bar
        lo, hi = lo - 0.5, hi + 0.5
    norm = Normalize(lo, hi)
    cmap = _colormap(CMAP_MARGIN)
    n, nf = len(scan.feasible), int(np.count_nonzero(scan.feasible))
    with figure(WIDTH, HEIGHT) as fig:
        caption_h = 0.11
        gs = fig.add_gridspec(1, 2, left=0.03, right=0.95, bottom=caption_h + 0.06, top=0.93, wspace=0.28)
        thinned = ""
        if rg.dim == 3:
            ax = draw.add_axes3d(fig, gs[0, 0], elev=22.0, azim=-60.0, title="scanned poses (feasible coloured by margin)")
            _frame(ax, rg)
            keep = np.arange(n)
            if n > SCATTER_MAX:
                keep = np.sort(np.random.default_rng(SCATTER_SEED).choice(n, SCATTER_MAX, replace=False))
                thinned = f" · 3-D scatter thinned to {SCATTER_MAX} poses (seed {SCATTER_SEED})"
            p, f = scan.positions[keep], scan.feasible[keep]
            mg = scan.margin[keep]
            if np.any(~f):
                ax.scatter(p[~f, 0], p[~f, 1], p[~f, 2], color=draw.COLORS["infeasible"], s=3, alpha=0.35,
                           depthshade=False, zorder=2)
            if np.any(f):
                ax.scatter(p[f, 0], p[f, 1], p[f, 2], c=np.where(np.isfinite(mg[f]), mg[f], lo), cmap=cmap, norm=norm,
                           s=9, depthshade=False, zorder=3)
            allp = np.vstack((rg.anchors, scan.positions))
            draw.cube_limits(ax, np.array([allp.min(axis=0), allp.max(axis=0)]))
            level = _slice_level(scan, float(rg.position[2]))
            mask = np.isclose(scan.positions[:, 2], level)
            ax2 = fig.add_subplot(gs[0, 1])
            ax2.set_title(f"slice z = {level:.3g} m (nearest the pose)", pad=3)
            _scatter_map(ax2, scan.positions[:, :2], scan, mask, norm, cmap)
            ax2.scatter([rg.position[0]], [rg.position[1]], color=draw.COLORS["com"], marker="*", s=110, zorder=5)
            ax2.set_xlabel("x [m]")
            ax2.set_ylabel("y [m]")
            ax2.set_aspect("equal", adjustable="datalim")
            ax2.grid(True, lw=0.3, alpha=0.5)
            cbar_ax = ax2
        else:
            ax = fig.add_subplot(gs[0, :])
            ax.set_title("scanned poses in the plane (feasible coloured by margin)", pad=3)
            _frame(ax, rg)
            _scatter_map(ax, scan.positions, scan, np.ones(n, dtype=bool), norm, cmap)
            ax.scatter([rg.position[0]], [rg.position[1]], color=draw.COLORS["com"], marker="*", s=110, zorder=5)
            allp = np.vstack((rg.anchors, scan.positions))
            draw.cube_limits(ax, np.array([allp.min(axis=0), allp.max(axis=0)]))
            ax.grid(True, lw=0.3, alpha=0.5)
            cbar_ax = ax
        ws = ctx.report.get("workspace") if isinstance(ctx.report.get("workspace"), dict) else {}
        if scan.margin_column == "capacity_margin":
            label = "capacity margin [N, torques / torque_length]"
        else:
            label = f"smallest tension margin [N] ({scan.margin_column})" if scan.margin_column else "tension margin [N]"
        fig.colorbar(ScalarMappable(norm, cmap), ax=cbar_ax, shrink=0.75, pad=0.02, label=label)
        what_rows = "positions" if isinstance(ws.get("total_orientation"), dict) and table.name == Path(
            str(ws["total_orientation"].get("table", ""))).name else "poses"
        if ws.get("criteria"):
            what = " + ".join(str(c).replace("_", "-") for c in ws["criteria"])
            where = (f"every one of {math.prod(int(v[2]) for v in ws['orientations'].values())} orientations"
                     if isinstance(ws.get("orientations"), dict) and isinstance(ws.get("total_orientation"), dict)
                     else "the spec's orientation")
            title = f"{ctx.report.get('name', '')} · {what} workspace at {where}"
        else:
            title = f"{ctx.report.get('name', '')} · wrench-feasible workspace at the spec's orientation"
        draw.caption(fig, [
            title,
            f"{nf} of {n} scanned {what_rows} feasible ({100.0 * nf / max(n, 1):.1f} %) · grey ×: infeasible · "
            f"★ the report's pose · table {table.name}{thinned}",
        ], height=caption_h)
        return png_bytes(fig)


def pictures(ctx: ReportContext) -> dict[str, bytes]:
    """``cable`` (the rig at its pose) and, with a workspace table beside the report, ``workspace``."""
    out = {"cable": cable_picture(ctx)}
    table = workspace_table(ctx)
    if table is not None:
        out["workspace"] = workspace_picture(ctx, table)
    elif ctx.report.get("workspace"):
        ctx.note(f"the report has a workspace scan but {ctx.stem}.workspace.csv is not beside it")
    return out
