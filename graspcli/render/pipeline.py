"""Render reports: pictures beside each report, ``index.html`` per folder.

``render_paths([...])`` takes output folders (every ``*.report.json`` in
them) and report files, draws each report's pictures with the picture
function of its ``system`` (the ``PICTURES`` registry), writes them beside
the report as ``NAME.<kind>.png`` (atomically), removes pictures of that
report that no longer apply, and writes ``index.html`` in every folder
where it drew a report (:func:`page_folders`). One bad report never stops the
others: its outcome says why.
"""
from __future__ import annotations

import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from graspcli.errors import Problem, SpecError
from graspcli.render import cable, grasp, legged, sampled
from graspcli.render.figure import require_matplotlib
from graspcli.render.html import PICTURE_SUFFIXES, index_html, report_paths
from graspcli.render.scene import REPORT_SUFFIX, ReportContext, object_geometry, open_context, result_index
from graspcli.report import write_atomic



def grasp_pictures(ctx: ReportContext) -> dict[str, bytes]:
    """Every picture of a grasp report: ``grasp`` (the result: the first, best, grasp,
    or the synthesized one of a synthesis report), and for reports with several
    grasps ``quality`` (metric distributions) and ``grasps`` (the kept grasps, or
    the start and the synthesized grasp, as small multiples)."""
    grasps = ctx.report.get("grasps") or []
    if not grasps:
        ctx.note("the report has no grasp to draw")
        return {}
    obj = object_geometry(ctx)
    out = {"grasp": grasp.grasp_picture(ctx, obj, result_index(ctx.report))}
    if len(grasps) > 1:
        out["quality"] = sampled.quality_picture(ctx)
        out["grasps"] = sampled.small_multiples(ctx, obj)
    return out


#: system → the function taking a ReportContext and returning {kind: PNG bytes}
PICTURES: dict[str, Callable[[ReportContext], dict[str, bytes]]] = {
    "grasp": grasp_pictures,
    "legged": legged.pictures,
    "cable": cable.pictures,
}

STATES = {"ok": 0, "failed": 1, "invalid": 2}


@dataclass(frozen=True)
class RenderOptions:
    """Options of a render run.

    Attributes
    ----------
    max_grasps : int
        Small multiples show at most this many grasps (the best first).
    index : bool
        Write ``index.html`` in each folder where a report was drawn (:func:`page_folders`).
    debug : bool
        Tracebacks in error lines.
    jobs : int
        Worker processes (pictures are the same for every value).
    """

    max_grasps: int = 12
    index: bool = True
    debug: bool = False
    jobs: int = 1


@dataclass(frozen=True)
class RenderOutcome:
    """What became of one report: ``ok``, ``invalid`` (not a readable report) or ``failed`` (drawing failed)."""

    path: str
    state: str
    files: tuple[str, ...] = ()
    lines: tuple[str, ...] = ()

    @property
    def exit_code(self) -> int:
        return STATES[self.state]


@dataclass(frozen=True)
class RenderResult:
    outcomes: tuple[RenderOutcome, ...]
    indexes: tuple[str, ...] = ()

    @property
    def exit_code(self) -> int:
        return max((o.exit_code for o in self.outcomes), default=0)


def render_report(path: str | Path, options: RenderOptions = RenderOptions()) -> RenderOutcome:
    """Draw one report's pictures and write them beside it."""
    p = Path(path)
    try:
        ctx = open_context(p, max_grasps=options.max_grasps)
    except SpecError as exc:
        return RenderOutcome(str(p), "invalid", lines=tuple(pr.line() for pr in exc.problems))
    report = ctx.report
    system = report.get("system")
    made: dict[str, bytes] = {}
    if report.get("status") != "ok":
        ctx.note(f"report status is {report.get('status')!r}: no picture")
    elif system not in PICTURES:
        ctx.note(f"no picture for system {system!r} (drawn: {', '.join(PICTURES)})")
    else:
        try:
            made = PICTURES[system](ctx)
        except Exception as exc:  # a report the drawing code cannot place: this one fails, the others go on
            detail = ("\n" + traceback.format_exc().rstrip()) if options.debug else ""
            msg = f"cannot draw: {type(exc).__name__}: {exc}{detail}"
            return RenderOutcome(str(p), "failed", lines=(*ctx.notes, Problem(str(p), "", msg).line()))
    files = []
    for kind, png in made.items():
        f = ctx.folder / f"{ctx.stem}.{kind}.png"
        write_atomic(f, png)
        files.append(str(f))
    for kind in PICTURE_SUFFIXES:  # a picture the report no longer has (e.g. now one grasp) would mislead
        stale = ctx.folder / f"{ctx.stem}.{kind}.png"
        if kind not in made and stale.is_file():
            stale.unlink()
    return RenderOutcome(str(p), "ok", tuple(files), tuple(ctx.notes))


def _render_one(args: tuple[str, RenderOptions]) -> RenderOutcome:
    return render_report(*args)


def collect(paths: Sequence[str | Path]) -> tuple[list[Path], list[Path], list[RenderOutcome]]:
    """(report files, their folders, outcomes for arguments that are neither), in argument order.

    A folder contributes every ``*.report.json`` in it (not recursively).
    """
    reports: list[Path] = []
    folders: list[Path] = []
    bad: list[RenderOutcome] = []

    def add_folder(f: Path) -> None:
        if f.resolve() not in [x.resolve() for x in folders]:
            folders.append(f)

    for raw in paths:
        p = Path(raw)
        if p.is_dir():
            found = report_paths(p)
            if not found:
                bad.append(RenderOutcome(str(p), "invalid", lines=(Problem(str(p), "", f"no *{REPORT_SUFFIX} in this folder").line(),)))
                continue
            reports.extend(f for f in found if f.resolve() not in [r.resolve() for r in reports])
            add_folder(p)
        elif p.is_file():
            if p.resolve() not in [r.resolve() for r in reports]:
                reports.append(p)
            add_folder(p.parent)
        else:
            bad.append(RenderOutcome(str(p), "invalid", lines=(Problem(str(p), "", "no such file or folder").line(),)))
    return reports, folders, bad


def page_folders(folders: Sequence[Path], outcomes: Sequence[RenderOutcome]) -> list[Path]:
    """The folders, of ``folders`` and in their order, that get an ``index.html``: those holding a drawn report.

    A report is drawn when its outcome is ``ok`` (a report whose status is not
    ``ok`` has no picture but is read, and gets its row), and it counts only if
    it is named ``NAME.report.json``, the files the page lists. A folder reached
    only through arguments that are not reports (a spec or a notes file given
    by mistake, reports that cannot be read) gets no page: the page would list
    nothing of this run, and the folder's ``index.html`` may be the user's own.
    """
    drawn = {Path(o.path).parent.resolve() for o in outcomes
             if o.state == "ok" and o.path.endswith(REPORT_SUFFIX)}
    return [f for f in folders if f.resolve() in drawn]


def render_paths(paths: Sequence[str | Path], options: RenderOptions = RenderOptions(),
                 on_outcome: Callable[[RenderOutcome], None] | None = None) -> RenderResult:
    """Render every report named by ``paths`` (folders or report files); write the folders' ``index.html``.

    A folder gets its page only if a report in it was drawn (:func:`page_folders`).

    Outcomes reach ``on_outcome`` in input order.

    Raises
    ------
    GraspcliError
        matplotlib is not installed.
    """
    require_matplotlib()
    reports, folders, bad = collect(paths)
    outcomes: list[RenderOutcome] = []
    for o in bad:
        outcomes.append(o)
        if on_outcome:
            on_outcome(o)
    work = [(str(r), options) for r in reports]
    if options.jobs > 1 and len(work) > 1:
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(max_workers=options.jobs) as pool:
            results = pool.map(_render_one, work, chunksize=1)
            for o in results:
                outcomes.append(o)
                if on_outcome:
                    on_outcome(o)
    else:
        for w in work:
            o = _render_one(w)
            outcomes.append(o)
            if on_outcome:
                on_outcome(o)
    indexes = []
    if options.index:
        for f in page_folders(folders, outcomes):
            target = f / "index.html"
            write_atomic(target, index_html(f))
            indexes.append(str(target))
    return RenderResult(tuple(outcomes), tuple(indexes))
