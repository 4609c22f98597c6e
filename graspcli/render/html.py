"""The static page of an output folder: ``index.html``, one table row per report.

The page is one self-contained HTML file: inline CSS, no script, no font or
image from the network, every link relative to the folder and pointing at a
file that exists when the page is written (reports, run records, tables and
the pictures beside them). It opens offline, from a copied folder too.

Rows are sorted by report file name; a report that cannot be read is still
listed, with the reason. The page carries no date, so the same folder gives
the same page.
"""
from __future__ import annotations

import html
from pathlib import Path
from urllib.parse import quote

from graspcli.errors import SpecError
from graspcli.render.legged import stance
from graspcli.render.scene import REPORT_SUFFIX, ReportContext, is_synthesis, read_report, report_stem, result_index

#: Picture suffixes, in the order a row shows them (NAME.<suffix>.png).
PICTURE_SUFFIXES = ("grasp", "grasps", "quality", "legged", "cable", "workspace")
#: Other per-spec files linked when present (NAME.<suffix>).
FILE_SUFFIXES = ("report.json", "report.csv", "run.json", "workspace.csv", "profile.yaml")

CSS = """
body { font-family: "DejaVu Sans", Verdana, Arial, sans-serif; font-size: 14px; margin: 1.5em; color: #222; }
h1 { font-size: 1.4em; margin-bottom: 0.2em; }
p.meta { color: #555; margin-top: 0; }
table { border-collapse: collapse; width: 100%; }
th, td { border: 1px solid #ccc; padding: 0.35em 0.5em; vertical-align: top; text-align: left; }
th { background: #eef1f5; position: sticky; top: 0; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
tr:nth-child(even) td { background: #fafbfc; }
.ok { color: #1a7f37; font-weight: bold; }
.bad { color: #b42318; font-weight: bold; }
.muted { color: #777; }
img { max-width: 420px; height: auto; border: 1px solid #ddd; margin: 2px; display: block; }
td.files a { display: block; white-space: nowrap; }
"""


def _e(text: object) -> str:
    return html.escape(str(text), quote=True)


def _href(name: str) -> str:
    return quote(name)


def _num(x: object) -> str:
    if isinstance(x, bool) or x is None:
        return "" if x is None else ("yes" if x else "no")
    if isinstance(x, (int, float)):
        return f"{x:.4g}"
    return _e(x)


def _first_grasp(report: dict) -> dict:
    """The grasp that is the report's result: the first (best), or a synthesis's synthesized grasp."""
    grasps = report.get("grasps") or []
    return grasps[result_index(report)] if grasps else {}


def verdict_cell(report: dict) -> str:
    """The verdicts of a report as HTML: closure, stability, feasibility."""
    status = report.get("status")
    if status != "ok":
        return f'<span class="bad">{_e(status)}</span>: {_e(report.get("error", ""))}'
    parts = []
    system = report.get("system")
    if system == "grasp":
        grasps = report.get("grasps") or []
        g = _first_grasp(report)
        fc = g.get("force_closure")
        if fc is True:
            parts.append(f'<span class="ok">force closure</span> (margin {_num(g.get("closure_margin"))})')
        elif fc is False:
            parts.append('<span class="bad">not force closure</span>')
        if is_synthesis(report):
            start = next((s for s in grasps if s.get("role") == "start"), {})
            fc0 = start.get("force_closure")
            parts.append("synthesized from a start grasp" + ("" if fc0 is None else
                         (" that is force closure" if fc0 else " that is not force closure")))
        elif len(grasps) > 1:
            parts.append(f"best of {len(grasps)} grasps")
        elif not grasps:
            parts.append('<span class="muted">no grasp</span>')
        counts = (report.get("sampling") or {}).get("counts") or {}
        if "tried" in counts:
            parts.append(f"{_num(counts['tried'])} candidates tried")
    closure = report.get("closure")
    if isinstance(closure, dict) and closure.get("force_closure") is not None:
        ok = closure["force_closure"]
        parts.append(f'<span class="{"ok" if ok else "bad"}">{"force closure" if ok else "not force closure"}</span>')
    if system == "legged":
        m = report.get("stability_margin", _stability_margin(report))
        if isinstance(m, (int, float)):
            cls, word = ("ok", "stable") if m > 0 else ("bad", "not stable")
            parts.append(f'<span class="{cls}">{word}</span> (margin {_num(m)} m)')
    ws = report.get("workspace")
    if isinstance(ws, dict) and ws.get("total") is not None:
        parts.append(f"workspace {_num(ws.get('feasible'))} / {_num(ws.get('total'))} feasible")
    return "<br>".join(parts) if parts else '<span class="muted">–</span>'


def _stability_margin(report: dict) -> float | None:
    """The stance's margin from the report's feet when the report does not give it (as the picture does)."""
    try:
        return stance(ReportContext(Path(""), report)).margin()
    except (ValueError, KeyError, TypeError):
        return None


def forces_cell(report: dict) -> str:
    """The force problem's outcome as HTML (the first grasp's, or the system's)."""
    f = report.get("forces") if report.get("grasps") is None else _first_grasp(report).get("forces")
    if not isinstance(f, dict):
        return '<span class="muted">–</span>'
    status = f.get("status")
    cls = "ok" if status == "optimal" else "bad"
    out = f'<span class="{cls}">{_e(status)}</span> {_e(f.get("objective", ""))}'
    if f.get("value") is not None:
        out += f"<br>value {_num(f.get('value'))}"
    if f.get("residual") is not None:
        out += f"<br>residual {_num(f.get('residual'))}"
    if f.get("message"):
        out += f"<br>{_e(f['message'])}"
    return out


def _metrics(reports: list[dict]) -> list[str]:
    from graspcli.quality import METRICS

    seen: list[str] = []
    for r in reports:
        for k in (_first_grasp(r).get("quality") or {}):
            if k not in seen:
                seen.append(k)
    known = [m for m in METRICS if m in seen]
    return known + sorted(m for m in seen if m not in known)


def _row(folder: Path, path: Path, report: dict | None, problem: str | None, metrics: list[str]) -> str:
    stem = report_stem(path)
    cells = [f'<td><a href="{_href(path.name)}">{_e(report.get("name", stem) if report else stem)}</a></td>']
    if report is None:
        cells.append(f'<td colspan="{3 + len(metrics)}"><span class="bad">unreadable</span>: {_e(problem)}</td>')
    else:
        cells += [f"<td>{_e(report.get('system', ''))}</td>", f"<td>{verdict_cell(report)}</td>",
                  f"<td>{forces_cell(report)}</td>"]
        q = _first_grasp(report).get("quality") or {}
        cells += [f'<td class="num">{_num(q.get(m))}</td>' for m in metrics]
    pics = []
    for s in PICTURE_SUFFIXES:
        name = f"{stem}.{s}.png"
        if (folder / name).is_file():
            pics.append(f'<a href="{_href(name)}"><img src="{_href(name)}" alt="{_e(stem)}: {_e(s)} picture" '
                        f'loading="lazy"></a>')
    none = '<span class="muted">no picture</span>'
    cells.append(f"<td>{''.join(pics) or none}</td>")
    files = [f'<a href="{_href(f"{stem}.{s}")}">{_e(s)}</a>' for s in FILE_SUFFIXES if (folder / f"{stem}.{s}").is_file()]
    cells.append(f'<td class="files">{"".join(files)}</td>')
    return "<tr>" + "".join(cells) + "</tr>"


def report_paths(folder: Path) -> list[Path]:
    """Every ``*.report.json`` of a folder, sorted by name."""
    return sorted((p for p in Path(folder).glob(f"*{REPORT_SUFFIX}") if p.is_file()), key=lambda p: p.name)


def index_html(folder: Path) -> str:
    """The page of ``folder``: every report in it, its verdicts, metrics, pictures and files."""
    folder = Path(folder)
    entries: list[tuple[Path, dict | None, str | None]] = []
    for p in report_paths(folder):
        try:
            entries.append((p, read_report(p), None))
        except SpecError as exc:
            entries.append((p, None, "; ".join(pr.message for pr in exc.problems)))
    reports = [r for _, r, _ in entries if r is not None]
    metrics = _metrics(reports)
    head = ["report", "system", "verdict", "forces", *metrics, "pictures", "files"]
    rows = [_row(folder, p, r, prob, metrics) for p, r, prob in entries]
    n_ok = sum(1 for r in reports if r.get("status") == "ok")
    summaries = sorted(p.name for p in folder.glob("summary*.csv") if p.is_file())
    links = " · ".join(f'<a href="{_href(n)}">{_e(n)}</a>' for n in summaries)
    title = f"graspcli reports: {folder.resolve().name}"
    return "\n".join([
        "<!DOCTYPE html>",
        '<html lang="en">',
        "<head>",
        '<meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{_e(title)}</title>",
        f"<style>{CSS}</style>",
        "</head>",
        "<body>",
        f"<h1>{_e(title)}</h1>",
        f'<p class="meta">{len(entries)} report{"s" if len(entries) != 1 else ""}, {n_ok} ok'
        + (f" · {links}" if links else "") + "</p>",
        "<table>",
        "<thead><tr>" + "".join(f"<th>{_e(h)}</th>" for h in head) + "</tr></thead>",
        "<tbody>",
        *rows,
        "</tbody>",
        "</table>",
        "</body>",
        "</html>",
        "",
    ])
