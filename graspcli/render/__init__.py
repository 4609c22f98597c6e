"""Pictures of reports: PNGs beside each report and a static ``index.html`` per folder.

Part of the I/O layer: it reads reports (and the specs they name) and writes
files; nothing in the numerical core imports it. matplotlib is imported only
when a picture is drawn (``graspcli --help`` and ``validate`` never load it),
with the Agg canvas and fixed sizes, fonts and metadata
(:mod:`graspcli.render.figure`), so the same report gives the same picture.

Modules: ``geometry`` (closed-form shapes and true friction cones, numpy
only), ``draw`` (shared matplotlib primitives), ``scene`` (reports, specs,
object geometry), one module per picture family (``grasp``, ``sampled``,
``legged``, ``cable``), ``html`` (the index page) and ``pipeline`` (which
report gets which pictures).
"""
from graspcli.render.pipeline import PICTURES, RenderOptions, RenderOutcome, RenderResult, render_paths, render_report

__all__ = ["PICTURES", "RenderOptions", "RenderOutcome", "RenderResult", "render_paths", "render_report"]
