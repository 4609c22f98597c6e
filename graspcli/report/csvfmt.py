"""CSV out: one row per grasp (or per system), fixed columns.

Columns are fixed up front (every known quality metric has its column, empty
when not computed) so that rows can be streamed and files from different
runs line up.
"""
from __future__ import annotations

import csv
import io
from collections.abc import Iterable
from math import isfinite as _isfinite

from graspcli.report.jsonfmt import canonical, float_text

_int_repr = int.__repr__

BASE_COLUMNS = ("spec", "name", "system", "status", "grasp", "force_closure", "closure_margin")
FORCE_COLUMNS = ("objective", "forces_status", "value", "residual", "message")


def metric_columns() -> tuple[str, ...]:
    from graspcli.quality import METRICS

    return tuple(METRICS)


def columns() -> tuple[str, ...]:
    return BASE_COLUMNS + metric_columns() + FORCE_COLUMNS


def cell(v) -> str:
    """A CSV cell: canonical numbers (as in the JSON report), ``true``/``false``, empty for None."""
    t = type(v)  # the common types first, each written as the general path below writes it
    if t is float:
        if v != 0.0 and _isfinite(v):
            return float_text(v)
        if v == 0.0:
            return "0.0"
    elif t is str:
        return v
    elif v is None:
        return ""
    elif t is bool:
        return "true" if v else "false"
    elif t is int:
        return _int_repr(v)
    v = canonical(v)
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    return str(v)


def summary_rows(report: dict) -> list[dict]:
    """The summary rows of one report (one per grasp; one for a system)."""
    base = {"spec": report.get("spec"), "name": report.get("name"), "system": report.get("system"), "status": report.get("status")}
    rows = []
    grasps = report.get("grasps")
    if grasps is None:  # legged / cable: one row per system
        f = report.get("forces") or {}
        rows.append({**base, "objective": f.get("objective"), "forces_status": f.get("status"),
                     "value": f.get("value"), "residual": f.get("residual"), "message": f.get("message") or report.get("error")})
        return rows
    if not grasps:
        rows.append({**base, "message": report.get("error")})
    for g in grasps:
        f = g.get("forces") or {}
        row = {**base, "grasp": g.get("id"), "force_closure": g.get("force_closure"), "closure_margin": g.get("closure_margin"),
               "objective": f.get("objective"), "forces_status": f.get("status"), "value": f.get("value"),
               "residual": f.get("residual"), "message": f.get("message")}
        row.update(g.get("quality") or {})
        rows.append(row)
    return rows


_HEADERS: dict[tuple[str, ...], str] = {}


def _header(cols: tuple[str, ...]) -> str:
    """The header line of ``cols`` (every spec's summary rows start with the same one: written once)."""
    text = _HEADERS.get(cols)
    if text is None:
        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerow(cols)
        text = _HEADERS[cols] = buf.getvalue()
    return text


def write_csv(rows: Iterable[dict], cols: tuple[str, ...] | None = None) -> str:
    """CSV text (header + rows) with the given columns; unknown keys dropped."""
    cols = tuple(cols or columns())
    buf = io.StringIO()
    buf.write(_header(cols))
    w = csv.writer(buf, lineterminator="\n")
    for r in rows:
        w.writerow([cell(v) if (v := r.get(c)) is not None else "" for c in cols])
    return buf.getvalue()
