"""Deterministic matplotlib figures: Agg canvas, fixed sizes, fonts and metadata.

Pictures are drawn on a bare :class:`matplotlib.figure.Figure` with an Agg
canvas: pyplot (and with it any display backend or global figure state) is
never imported. Every figure is made inside an rc context built from
matplotlib's *defaults* plus the settings below, so a user's matplotlibrc or
style cannot change a picture, and the PNG carries no software version or
date, so equal inputs give equal files on one installation.

Fonts: DejaVu Sans, which matplotlib ships; its own copy is found first
(matplotlib lists its bundled fonts before system ones and keeps the first
of equal matches).
"""
from __future__ import annotations

import io
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

#: Pixels per inch of every picture; sizes are given in pixels.
DPI = 100
FONT = "DejaVu Sans"

#: Settings on top of matplotlib's defaults.
RC: dict[str, Any] = {
    "font.family": "sans-serif",
    "font.sans-serif": [FONT],
    "font.size": 9.0,
    "axes.titlesize": 10.0,
    "axes.labelsize": 8.0,
    "xtick.labelsize": 7.0,
    "ytick.labelsize": 7.0,
    "legend.fontsize": 8.0,
    "figure.dpi": DPI,
    "savefig.dpi": DPI,
    "figure.facecolor": "white",
    "savefig.facecolor": "white",
    "savefig.bbox": "standard",  # never "tight": the size of a picture is fixed
    "svg.hashsalt": "graspcli",  # fixed ids, should a figure ever be saved as SVG
    "svg.fonttype": "path",
}

#: matplotlib settings that select or configure a display backend: never touched.
_SKIP = ("backend", "backend_fallback", "interactive", "webagg.", "tk.", "macosx.", "toolbar", "timezone")


def _rc() -> dict[str, Any]:
    import matplotlib

    rc = {k: v for k, v in matplotlib.rcParamsDefault.items() if not k.startswith(_SKIP)}
    rc.update(RC)
    return rc


@contextmanager
def figure(width_px: int, height_px: int) -> Iterator[Any]:
    """A new figure of exactly ``width_px`` × ``height_px`` pixels, under the fixed settings.

    Draw and save (:func:`png_bytes`) inside the ``with`` block: text and
    colours pick up the settings when they are made and drawn.
    """
    import matplotlib
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    with matplotlib.rc_context(rc=_rc()):
        fig = Figure(figsize=(width_px / DPI, height_px / DPI), dpi=DPI)
        FigureCanvasAgg(fig)
        yield fig


def png_bytes(fig: Any) -> bytes:
    """The figure as PNG bytes, with no ``Software`` (version) or date metadata."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI, metadata={"Software": None})
    return buf.getvalue()


def require_matplotlib() -> None:
    """Raise a :class:`~graspcli.errors.GraspcliError` naming the extra when matplotlib is missing."""
    try:
        import matplotlib  # noqa: F401
        import mpl_toolkits.mplot3d  # noqa: F401
    except ImportError as exc:
        from graspcli.errors import GraspcliError

        raise GraspcliError(
            "pictures need matplotlib >= 3.7: pip install 'graspcli[render]'"
        ) from exc
