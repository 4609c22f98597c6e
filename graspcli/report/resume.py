"""Resume: what makes a previous result reusable, and what a previous run left behind.

A result is reused when ``NAME.run.json`` records the same *inputs key*: the
hash of the graspcli version, the command and the options that change the
output (seed, formats), the spec file's bytes and the bytes of every file it
named (meshes, hand files). Anything else is recomputed.

Only regular files are ever opened here: a run record that names a device,
a FIFO or a folder (``/dev/zero``, a named pipe) makes its result not
reusable instead of hanging or filling memory.
"""
from __future__ import annotations

import csv
import hashlib
import json
import os
import stat
from pathlib import Path
from typing import Any

from graspcli import __version__
from graspcli.errors import SpecError
from graspcli.report.csvfmt import write_csv
from graspcli.report.tables import SUMMARY, TABLES_KEY, run_rows, table_file, tables
from graspcli.spec.yamlio import read_spec_bytes
from graspcli.tol import MAX_RECORD_BYTES

#: Suffixes (after ``NAME``) of the files a run writes for one spec, for run
#: records older than the ``outputs`` list (and a file of these names that a run
#: killed between writing a record and removing what it replaced left unlisted).
OUTPUT_SUFFIXES = (".report.json", ".report.csv", ".profile.yaml", ".workspace.csv", ".workspace.parquet",
                   ".run.json")


def inputs_key(command: str, seed: int | None, formats: tuple[str, ...], spec_sha: str,
               files: list[tuple[str, str]] | tuple[tuple[str, str], ...]) -> str:
    """The inputs key recorded in NAME.run.json."""
    doc = {
        "graspcli": __version__,
        "command": command,
        "seed": seed,
        "formats": sorted(formats),
        "spec": spec_sha,
        "files": sorted([list(f) for f in files]),
    }
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()


def is_regular(path: str | Path) -> bool:
    """True for an existing regular file (symlinks followed); never opens it."""
    try:
        return stat.S_ISREG(os.stat(path).st_mode)
    except (OSError, ValueError):
        return False


def _read_text(path: Path) -> str | None:
    """The text of a regular file, or None (missing, not regular, too large, unreadable)."""
    try:
        return read_spec_bytes(path, limit=MAX_RECORD_BYTES).decode("utf-8")
    except (SpecError, UnicodeDecodeError):
        return None


def run_record(out_dir: Path, name: str) -> dict[str, Any] | None:
    """``NAME.run.json`` of a previous run, when it is a regular file holding a run record."""
    path = os.path.join(out_dir, f"{name}.run.json")
    if not os.path.lexists(path):  # the first run into a folder: no record, and no error to build for it
        return None
    text = _read_text(Path(path))
    if text is None:
        return None
    try:
        rec = json.loads(text)
    except ValueError:
        return None
    return rec if isinstance(rec, dict) and "inputs" in rec else None


def _rows_from_csv(text: str) -> list[dict[str, Any]]:
    return list(csv.DictReader(text.splitlines()))


def reusable(path: str, name: str, out_dir: Path, command: str, seed: int | None,
             formats: tuple[str, ...]) -> list[dict[str, Any]] | None:
    """The summary rows of this spec's previous result if it can be reused, else None.

    Only a complete, successful previous result counts: its run record and
    every output it lists (the report of each asked format, a hardware
    profile, a side table such as ``NAME.workspace.csv``) exist as regular
    files, the result's status is ``ok``, it was made from this spec path,
    the inputs key matches what the spec and the files it named hash to
    now, and with ``--format both`` the CSV report holds the JSON report's
    rows (an emptied or cut CSV is not reused). The rows come
    from ``NAME.report.json`` (``--format json|both``) or, for ``--format
    csv``, from ``NAME.report.csv``, which holds exactly the summary rows,
    and the run record, which then keeps the spec's rows of the run's other
    tables (:func:`graspcli.report.tables.record_tables`).
    """
    rec = run_record(out_dir, name)
    if rec is None or rec.get("spec") != path or not is_regular(path):
        return None
    from graspcli.spec.meshes import file_sha256 as file_digest  # the mesh readers, only when resuming

    try:
        files = []
        for f in rec.get("files", []):
            if not is_regular(f["path"]):
                return None
            files.append((f["path"], file_digest(f["path"])))
        key = inputs_key(command, seed, formats, file_digest(path), files)
    except (OSError, ValueError, KeyError, TypeError):
        return None
    if rec.get("inputs") != key:
        return None
    outputs = rec.get("outputs", [])
    if not isinstance(outputs, list) or not all(
            isinstance(f, str) and os.path.basename(f) == f and is_regular(out_dir / f) for f in outputs):
        return None  # an output removed since (a profile, a side table): the spec is run again to make it
    texts = {}
    for fmt, suffix in (("json", ".report.json"), ("csv", ".report.csv")):
        if fmt in formats:
            texts[fmt] = _read_text(out_dir / f"{name}{suffix}")
            if texts[fmt] is None:
                return None
    try:
        if "json" in texts:
            report = json.loads(texts["json"])
            if not isinstance(report, dict) or report.get("status") != "ok" or report.get("spec") != path:
                return None
            rows = list(run_rows(report))
            if "csv" in texts and texts["csv"] != write_csv(rows).encode("utf-8", "backslashreplace").decode("utf-8"):
                return None  # the CSV report is no longer the JSON report's rows as written (emptied, cut, edited)
            return rows
        rows = _rows_from_csv(texts["csv"])
    except (ValueError, TypeError, AttributeError, csv.Error):
        return None
    if not rows or any(r.get("status") != "ok" or r.get("spec") != path for r in rows):
        return None
    side = rec.get(TABLES_KEY)  # without a JSON report, the run record keeps the spec's rows of the other tables
    if not (isinstance(side, dict) and all(isinstance(v, list) for v in side.values())):
        return None
    rows[0][TABLES_KEY] = side
    return rows


_recorded: dict[str, dict[str, str]] = {}  # output folder → {spec path: report name}, read once per process


def recorded_name(path: str, out_dir: Path) -> str | None:
    """The report name under which a previous run's record in ``out_dir`` names spec ``path`` (None: none does).

    For a spec that cannot be named now (its YAML no longer parses, its ``name:`` is no longer valid), whose
    earlier outputs are under the name it had then. The folder's run records are read once per run (only
    then, so a run of good specs reads none; :func:`forget_records` at its end), each as :func:`run_record`
    reads one.
    """
    key = os.path.abspath(out_dir)
    index = _recorded.get(key)
    if index is None:
        index = _recorded[key] = {}
        try:
            entries = sorted(e for e in os.listdir(out_dir) if e.endswith(".run.json"))
        except OSError:
            entries = []
        for entry in entries:
            rec = run_record(out_dir, entry[: -len(".run.json")])
            if rec is not None and isinstance(rec.get("spec"), str):
                index.setdefault(rec["spec"], entry[: -len(".run.json")])
    return index.get(path)


def earlier_names(out_dir: Path, claimed: set[str]) -> dict[str, list[tuple[str, dict[str, Any]]]]:
    """Spec path → [(name, run record)] of every run record in ``out_dir`` under a name this run does not write.

    Where a spec whose ``name:`` changed left the outputs of its old name
    (:func:`remove_stale` removes them once the spec has written under its
    new one). A name this run writes (``claimed``, every spec's of the
    batch, every shard's) is left out: its record is about to be this run's.
    A folder of this run's own names reads no record at all.
    """
    try:
        entries = sorted(e for e in os.listdir(out_dir) if e.endswith(".run.json"))
    except OSError:
        return {}
    found: dict[str, list[tuple[str, dict[str, Any]]]] = {}
    for entry in entries:
        name = entry[: -len(".run.json")]
        if name in claimed:
            continue
        rec = run_record(out_dir, name)
        if rec is not None and isinstance(rec.get("spec"), str):
            found.setdefault(rec["spec"], []).append((name, rec))
    return found


def forget_records() -> None:
    """Drop what :func:`recorded_name` read (a run's end: the next run of this process reads the folder anew)."""
    _recorded.clear()


def recorded_inputs(rec: dict[str, Any] | None) -> list[str]:
    """The files a run record says its run read for the spec: the spec path, then its ``files``."""
    if not isinstance(rec, dict):
        return []
    found = [rec["spec"]] if isinstance(rec.get("spec"), str) else []
    files = rec.get("files")
    for f in files if isinstance(files, list) else []:
        if isinstance(f, dict) and isinstance(f.get("path"), str):
            found.append(f["path"])
    return found


def _identity(path: str | Path) -> tuple[int, int] | None:
    """``(st_dev, st_ino)`` of the file at ``path``, symlinks followed (None: none there, or no inode numbers)."""
    try:
        st = os.stat(path)
    except (OSError, ValueError):
        return None
    return (st.st_dev, st.st_ino) if st.st_ino else None


def remove_stale(path: str, name: str, out_dir: Path, rec: dict[str, Any] | None = None,
                 keep: frozenset[str] = frozenset(), inputs: tuple[str, ...] | list[str] = ()) -> list[str]:
    """Remove what a previous run wrote for this spec (but ``keep``); return the file names removed.

    Used when a spec fails validation: its last report would otherwise stay
    beside the new run's results and be read (rendered, snapshot-tested) as
    current; and before a spec's outputs are written, for the files the
    previous run wrote that this one does not (the report of the other
    ``--format``, a workspace table of a spec that now fails). Only files
    graspcli wrote for this very spec go: the run record ``NAME.run.json``
    (``rec``, read now when not given) must name this spec path, and only the
    files it lists and ``NAME`` with one of :data:`OUTPUT_SUFFIXES` are
    removed, the run record last. A file that is one of the spec's inputs is
    never removed, whatever its name (a posture table ``NAME.synergies.csv``
    an earlier version overwrote, a spec file ``NAME.profile.yaml``): the
    spec file ``path``, the files the record says its run read and
    ``inputs``, compared by identity (device and inode, symlinks followed),
    worked out only once there is a file to remove.
    """
    if rec is None:
        rec = run_record(out_dir, name)
    if rec is None or rec.get("spec") != path:
        return []
    listed = rec.get("outputs")
    listed = list(listed) if isinstance(listed, list) else []
    listed += [name + s for s in OUTPUT_SUFFIXES if name + s not in listed]
    own = f"{name}.run.json"
    removed = []
    spared: set[tuple[int, int]] | None = None
    for base in [b for b in listed if b != own] + [own]:
        if not (isinstance(base, str) and base.startswith(name + ".") and os.sep not in base and "/" not in base):
            continue
        if base in keep:
            continue
        f = out_dir / base
        try:
            if f.is_symlink() or f.is_file():
                if spared is None:
                    spared = {i for i in map(_identity, [path, *recorded_inputs(rec), *inputs]) if i is not None}
                if _identity(f) in spared:
                    continue
                f.unlink()
                removed.append(base)
        except OSError:
            pass
    return removed


def run_table_ids(out_dir: Path, tag: str | None = None) -> tuple[tuple[int, int, str], ...]:
    """``(st_dev, st_ino, name)`` of each run table in ``out_dir`` now: what a run into it replaces or removes.

    ``summary.csv`` and its twin ``summary.parquet``, and each table of
    :func:`~graspcli.report.tables.tables` as CSV and Parquet (with a shard
    ``tag``, ``summary.shard-I-of-N.csv``, ...). A run reads them once, as it
    starts; a spec that reads one of them is invalid
    (:func:`graspcli.pipeline.input_clashes`).
    """
    found = []
    for table in (SUMMARY, *tables()):
        for ext in ("csv", "parquet"):
            name = table_file(table, tag, ext)
            ident = _identity(os.path.join(out_dir, name))
            if ident is not None:
                found.append((*ident, name))
    return tuple(found)
