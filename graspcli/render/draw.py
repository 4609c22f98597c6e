"""Drawing primitives shared by every picture: 3-D and planar axes, arrows, captions.

Everything here takes a matplotlib axes or figure and arrays from
:mod:`graspcli.render.geometry`; nothing reads files or reports.
"""
from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from graspcli.typed import FloatArray

#: One colour per kind of thing, the same in every picture.
COLORS: dict[str, tuple[float, float, float]] = {
    "object": (0.58, 0.68, 0.80),
    "cone": (0.96, 0.62, 0.12),
    "normal": (0.12, 0.30, 0.78),
    "force": (0.80, 0.08, 0.10),
    "external": (0.10, 0.55, 0.20),
    "finger": (0.55, 0.55, 0.58),
    "contact": (0.05, 0.05, 0.05),
    "com": (0.10, 0.55, 0.20),
    "support": (0.20, 0.45, 0.85),
    "frame": (0.35, 0.35, 0.38),
    "platform": (0.58, 0.68, 0.80),
    "feasible": (0.15, 0.62, 0.25),
    "infeasible": (0.75, 0.75, 0.78),
}

#: Arrows drawn shorter than this fraction of the scene's size are left out:
#: at the picture sizes used they would be below one pixel, and a zero-length
#: 3-D arrow has no direction to draw.
MIN_ARROW = 1e-3

#: matplotlib leaves a wide margin around a 3-D box; this fills the subplot.
ZOOM = 1.22


def mm_ticks(ax: Any, axes: str = "xyz") -> None:
    """Tick labels in millimetres for data in metres (grasped objects are cm-sized)."""
    from matplotlib.ticker import FuncFormatter, MaxNLocator

    fmt = FuncFormatter(lambda v, _pos: f"{v * 1e3:.0f}" if abs(v) >= 1e-3 or v == 0 else f"{v * 1e3:.2g}")
    for a in axes:
        axis = getattr(ax, f"{a}axis")
        axis.set_major_formatter(fmt)
        axis.set_major_locator(MaxNLocator(4))


def cube_limits(ax: Any, bounds: FloatArray, pad: float = 0.06) -> None:
    """Equal scales on every axis: a cube (or square) around ``bounds`` (2, d) [m]."""
    lo, hi = np.asarray(bounds[0], dtype=float), np.asarray(bounds[1], dtype=float)
    centre = 0.5 * (lo + hi)
    half = 0.5 * float(np.max(hi - lo)) * (1.0 + pad)
    half = half if half > 0 else 1.0
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    if len(centre) == 3:
        ax.set_zlim(centre[2] - half, centre[2] + half)
        ax.set_box_aspect((1.0, 1.0, 1.0), zoom=ZOOM)
    else:
        ax.set_aspect("equal", adjustable="box")


def add_axes3d(fig: Any, spec: Any, *, elev: float, azim: float, title: str = "") -> Any:
    """An orthographic 3-D axes at a fixed view; draw order is ours (``computed_zorder`` off)."""
    ax = fig.add_subplot(spec, projection="3d", proj_type="ortho", computed_zorder=False)
    ax.view_init(elev=elev, azim=azim, roll=0)
    ax.set_autoscale_on(False)  # limits are set once, by cube_limits
    if title:
        ax.set_title(title, pad=2)
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.pane.set_alpha(0.25)
    return ax


def no_tick_labels(ax: Any) -> None:
    """Keep the grid, drop the numbers (small multiples share one scale, given once)."""
    from matplotlib.ticker import NullFormatter

    for name in ("xaxis", "yaxis", "zaxis"):
        axis = getattr(ax, name, None)
        if axis is not None:
            axis.set_major_formatter(NullFormatter())


def hide_depth_axis(ax: Any, elev: float, azim: float) -> None:
    """In a view along a coordinate axis, that axis' ticks are a pile of labels: hide them."""
    if abs(elev) == 90:
        ax.set_zticks([])
    elif elev == 0 and azim % 180 == 90:
        ax.set_yticks([])
    elif elev == 0 and azim % 180 == 0:
        ax.set_xticks([])


def polygons3d(ax: Any, polys: Sequence[FloatArray], colors: FloatArray, *, edges: FloatArray | None = None,
               zorder: float = 1.0) -> None:
    """One depth-sorted collection of polygons with per-face RGBA ``colors`` (k, 4)
    and optional per-face ``edges`` colours (k, 4; alpha 0 for none)."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    if len(polys) == 0:
        return
    # one (k, m, 3) array: polygons with fewer vertices repeat their last one
    # (a zero-length edge draws nothing), so matplotlib never pads with garbage
    m = max(len(p) for p in polys)
    verts = np.array([np.concatenate((p, np.repeat(p[-1:], m - len(p), axis=0))) for p in polys])
    coll = Poly3DCollection(verts, facecolors=colors, edgecolors="none" if edges is None else edges,
                            linewidths=0.0 if edges is None else 0.5, zorder=zorder)
    ax.add_collection3d(coll)  # no autoscaling: add_axes3d turned it off, cube_limits sets the limits


def arrows(ax: Any, tails: FloatArray, vectors: FloatArray, color: Any, *, size: float, width: float = 1.8,
           zorder: float = 4.0, head: float = 0.22) -> None:
    """Arrows from ``tails`` along ``vectors`` (k, d) [m], drawn to their exact length.

    Arrows shorter than :data:`MIN_ARROW` × ``size`` [m] are left out.
    """
    tails = np.atleast_2d(np.asarray(tails, dtype=float))
    vectors = np.atleast_2d(np.asarray(vectors, dtype=float))
    if tails.size == 0:
        return
    keep = np.linalg.norm(vectors, axis=1) > MIN_ARROW * size
    if not np.any(keep):
        return
    t, v = tails[keep], vectors[keep]
    if t.shape[1] == 3:
        ax.quiver(t[:, 0], t[:, 1], t[:, 2], v[:, 0], v[:, 1], v[:, 2], color=color, linewidths=width,
                  arrow_length_ratio=head, normalize=False, zorder=zorder)
    else:
        ax.quiver(t[:, 0], t[:, 1], v[:, 0], v[:, 1], color=color, angles="xy", scale_units="xy", scale=1.0,
                  width=0.004 * width / 1.8, headwidth=3.5, headlength=4.5, headaxislength=4.0, zorder=zorder)


def points(ax: Any, xyz: FloatArray, color: Any, *, marker: str = "o", s: float = 18.0, zorder: float = 5.0,
           **kw: Any) -> None:
    """Markers at (k, d) points."""
    p = np.atleast_2d(np.asarray(xyz, dtype=float))
    if p.size == 0:
        return
    if p.shape[1] == 3:
        ax.scatter(p[:, 0], p[:, 1], p[:, 2], color=color, marker=marker, s=s, zorder=zorder, depthshade=False, **kw)
    else:
        ax.scatter(p[:, 0], p[:, 1], color=color, marker=marker, s=s, zorder=zorder, **kw)


def label_points(ax: Any, xyz: FloatArray, labels: Sequence[str], offset: FloatArray | None = None, **kw: Any) -> None:
    """Small text labels beside points (offset (k, d) [m] from each)."""
    p = np.atleast_2d(np.asarray(xyz, dtype=float))
    off = np.zeros_like(p) if offset is None else np.asarray(offset, dtype=float)
    for q, d, text in zip(p, off, labels):
        q = q + d
        if len(q) == 3:
            ax.text(q[0], q[1], q[2], text, fontsize=7, zorder=6, **kw)
        else:
            ax.text(q[0], q[1], text, fontsize=7, zorder=6, **kw)


def caption(fig: Any, lines: Sequence[str], *, height: float) -> None:
    """Caption lines at the bottom of the figure (``height``: its share of the figure, 0..1)."""
    step = height / max(len(lines), 1)
    for i, line in enumerate(lines):
        fig.text(0.012, height - (i + 0.75) * step, line, fontsize=9 if i else 10.5,
                 fontweight="bold" if i == 0 else "normal", ha="left", va="center")


def fmt(x: Any, digits: int = 3) -> str:
    """A number for a caption: ``digits`` significant digits, '–' when absent."""
    if x is None:
        return "–"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    x = float(x)
    return f"{x:.{digits}g}"


def legend(fig: Any, entries: Sequence[tuple[str, str, Any]], *, loc: str = "upper right", ncol: int = 1,
           anchor: tuple[float, float] | None = None) -> None:
    """A figure legend from ``(kind, label, color)``: kind is 'patch', 'line' or a marker."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles = []
    for kind, label, color in entries:
        if kind == "patch":
            handles.append(Patch(facecolor=color, edgecolor="none", alpha=0.6, label=label))
        elif kind == "line":
            handles.append(Line2D([0], [0], color=color, lw=2.0, label=label))
        else:
            handles.append(Line2D([0], [0], color=color, lw=0, marker=kind, markersize=7, label=label))
    kw = {"bbox_to_anchor": anchor} if anchor else {}
    fig.legend(handles=handles, loc=loc, ncol=ncol, frameon=False, **kw)
