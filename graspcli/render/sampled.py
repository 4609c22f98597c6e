"""Pictures of reports with several grasps (sampled specs): metric distributions, small multiples.

``NAME.quality.png``: one histogram per quality metric over the report's
grasps, the result marked (the best, first, grasp; the synthesized grasp of a
synthesis report), and where the report has sampling
counts, the candidate funnel (tried → collision-free → (with a gripper) approach-free → force closure → kept).
``NAME.grasps.png``: the kept grasps, best first (or a synthesis's start and result), as small multiples in the
isometric view (planar grasps in the plane), at most ``max_grasps`` of them.

Sizes: 1200 px wide; 330 px per row of three histograms (quality) or of four
grasps (small multiples), plus a title band.
"""
from __future__ import annotations

import math

import numpy as np

from graspcli.render import draw
from graspcli.render.figure import figure, png_bytes
from graspcli.render.grasp import FORCE_LENGTH, MAX_FACES_SMALL, common_scale, draw_grasp, grasp_geometry
from graspcli.render.scene import ObjectGeometry, ReportContext, finger_radii, is_synthesis, result_index

WIDTH = 1200  # [px]
ROW_QUALITY, ROW_GRASPS, HEAD = 330, 300, 70  # [px]
QUALITY_COLS, GRASP_COLS = 3, 4

#: The funnel's stages in a sampling report's ``counts``, in order, with labels.
FUNNEL = (("tried", "tried"), ("force_closure", "force closure"), ("kept", "kept"))


def metric_names(report: dict) -> list[str]:
    """The report's quality metrics: ``quality_metrics`` first, then any other key seen, in order."""
    names = [m for m in report.get("quality_metrics") or [] if isinstance(m, str)]
    for g in report.get("grasps") or []:
        for k in (g.get("quality") or {}):
            if k not in names:
                names.append(k)
    return names


def metric_values(report: dict, name: str) -> np.ndarray:
    """The metric's value over the grasps that have it (k,)."""
    vals = [(g.get("quality") or {}).get(name) for g in report.get("grasps") or []]
    return np.array([float(v) for v in vals if isinstance(v, (int, float)) and not isinstance(v, bool)])


def funnel(report: dict) -> list[tuple[str, int]]:
    """(label, count) of the sampling funnel, from ``sampling.counts`` (empty when absent)."""
    counts = (report.get("sampling") or {}).get("counts") or {}
    out = [(label, int(counts[key])) for key, label in FUNNEL if isinstance(counts.get(key), (int, float))]
    if isinstance(counts.get("tried"), (int, float)) and isinstance(counts.get("rejected_collision"), (int, float)):
        free = int(counts["tried"] - counts["rejected_collision"])
        out.insert(1, ("collision-free", free))
        gripper = [counts.get(k) for k in ("rejected_reach", "rejected_approach")]
        if all(isinstance(v, (int, float)) for v in gripper):  # sampled with a gripper: reached, free approach
            out.insert(2, ("approach-free", free - int(sum(gripper))))
    return out


def _title(report: dict) -> str:
    grasps = report.get("grasps") or []
    s = report.get("sampling") or {}
    if is_synthesis(report):
        roles = " and ".join(str(g.get("role")) for g in grasps if g.get("role"))
        return f"{report.get('name', '')}: {len(grasps)} grasps ({roles}), synthesized by minimising psi"
    head = f"{report.get('name', '')}: {len(grasps)} grasps"
    if s.get("candidates") is not None:
        head += f" kept of {s['candidates']} candidates"
    if s.get("rank_metric"):
        head += f", ranked by {s['rank_metric']} ({s.get('rank_order', 'descending')})"
    return head


def quality_picture(ctx: ReportContext) -> bytes:
    """The distribution of each quality metric over the report's grasps (PNG)."""

    report = ctx.report
    names = metric_names(report)
    stages = funnel(report)
    panels = len(names) + (1 if stages else 0)
    rows = max(1, math.ceil(panels / QUALITY_COLS))
    height = HEAD + ROW_QUALITY * rows
    grasps = report.get("grasps") or [{}]
    best = grasps[result_index(report)].get("quality") or {}
    best_label = "synthesized grasp" if is_synthesis(report) else "best grasp"
    rank_metric = (report.get("sampling") or {}).get("rank_metric")
    with figure(WIDTH, height) as fig:
        fig.suptitle(_title(report), x=0.012, ha="left", y=1 - 18 / height, fontsize=11, fontweight="bold")
        gs = fig.add_gridspec(rows, QUALITY_COLS, left=0.06, right=0.98, bottom=40 / height, top=1 - HEAD / height,
                              hspace=0.55, wspace=0.28)
        for i, name in enumerate(names):
            ax = fig.add_subplot(gs[i // QUALITY_COLS, i % QUALITY_COLS])
            vals = metric_values(report, name)
            title = name + ("  (ranking)" if name == rank_metric else "")
            ax.set_title(title, pad=3)
            if vals.size == 0:
                ax.text(0.5, 0.5, "not computed", ha="center", va="center", transform=ax.transAxes)
                continue
            ax.hist(vals, bins=min(20, max(5, vals.size // 3)), color=draw.COLORS["object"], edgecolor="0.3", lw=0.5)
            if name in best:
                ax.axvline(float(best[name]), color=draw.COLORS["force"], lw=1.4, label=best_label)
            ax.axvline(float(np.median(vals)), color="0.2", lw=1.0, ls="--", label="median")
            ax.set_xlabel(f"n = {vals.size} · min {draw.fmt(vals.min())} · median {draw.fmt(np.median(vals))} · "
                          f"max {draw.fmt(vals.max())}")
            ax.set_ylabel("grasps")
            ax.legend(loc="upper right", fontsize=7, frameon=False)
        if stages:
            i = len(names)
            ax = fig.add_subplot(gs[i // QUALITY_COLS, i % QUALITY_COLS])
            labels, counts = zip(*stages)
            y = np.arange(len(stages))[::-1]
            ax.barh(y, counts, color=draw.COLORS["support"], height=0.6)
            ax.set_yticks(y, labels)
            for yy, c in zip(y, counts):
                ax.text(c, yy, f" {c}", va="center", fontsize=7)
            ax.set_xlim(0, max(counts) * 1.18 if max(counts) > 0 else 1)
            ax.set_title("candidates", pad=3)
        return png_bytes(fig)


def grasp_title(report: dict, grasp: dict, rank: int) -> str:
    """'#1 · id 17 · epsilon_l1 0.12 · FC' for a small-multiple panel."""
    metric = (report.get("sampling") or {}).get("rank_metric") or (metric_names(report) or [None])[0]
    role = grasp.get("role")
    parts = [f"{role} id {grasp.get('id', rank)}" if role else f"#{rank + 1} id {grasp.get('id', rank)}"]
    q = grasp.get("quality") or {}
    if metric in q:
        parts.append(f"{metric} {draw.fmt(q[metric])}")
    fc = grasp.get("force_closure")
    if fc is not None:
        parts.append("FC" if fc else "not FC")
    status = (grasp.get("forces") or {}).get("status")
    if status and status != "optimal":
        parts.append(status)
    return " · ".join(parts)


def small_multiples(ctx: ReportContext, obj: ObjectGeometry) -> bytes:
    """The first ``ctx.max_grasps`` grasps of the report, best first, one small view each (PNG).

    Every panel has the same limits and force scale, so grasps compare by eye.
    """

    report = ctx.report
    grasps = (report.get("grasps") or [])[: ctx.max_grasps]
    ggs = common_scale([grasp_geometry(report, g, obj, finger_radii(ctx, g)) for g in grasps])
    corners = np.concatenate([gg.bounds(obj) for gg in ggs])
    obj = obj.coarsened(MAX_FACES_SMALL)
    bounds = np.array([corners.min(axis=0), corners.max(axis=0)])
    rows = max(1, math.ceil(len(grasps) / GRASP_COLS))
    height = HEAD + ROW_GRASPS * rows
    with figure(WIDTH, height) as fig:
        shown = "" if is_synthesis(report) else f"; the best {len(grasps)} shown"
        fig.suptitle(_title(report) + shown, x=0.012, ha="left", y=1 - 18 / height,
                     fontsize=11, fontweight="bold")
        fig.text(0.012, 1 - 44 / height, f"one scale for all: force arrows {FORCE_LENGTH * ggs[0].size * 1e3:.3g} mm = "
                 f"{draw.fmt(ggs[0].bar_newtons)} N · isometric views, same limits · ★ torque reference (COM)",
                 fontsize=8, ha="left")
        gs = fig.add_gridspec(rows, GRASP_COLS, left=0.01, right=0.99, bottom=10 / height, top=1 - HEAD / height,
                              hspace=0.12, wspace=0.04)
        for i, (g, gg) in enumerate(zip(grasps, ggs)):
            ax = draw_grasp(fig, gs[i // GRASP_COLS, i % GRASP_COLS], obj, gg, title=grasp_title(report, g, i),
                            detailed=False, bounds=bounds)
            ax.title.set_fontsize(8)
            draw.no_tick_labels(ax)
        return png_bytes(fig)
