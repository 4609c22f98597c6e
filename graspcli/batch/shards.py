"""Shard manifests and ``graspcli merge``.

Every shard of a batch writes ``manifest.shard-I-of-N.json``: the batch's
identity (number of specs, hash of their ordered paths), the command and
``--seed`` it ran with, the shard, and the state and report of every unit it
ran. ``merge`` reads the manifests of all shards, checks that all N are
present, agree on the batch, the command and the seed, and together ran every
unit exactly once, then writes one ``summary.csv`` in batch order.

A unit's rows come from its ``NAME.report.json``; a shard run with ``--format
csv`` has no JSON report for a spec that ran (its manifest says ``report:
null``), and its rows come from ``NAME.report.csv`` (exactly the spec's summary
rows) and ``NAME.run.json`` (which then keeps the spec's rows of the run's
other tables), as ``--resume`` reads them back: the merged files are the bytes
of one unsharded run.
"""
from __future__ import annotations

import csv
import json
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from graspcli.batch.units import Shard
from graspcli.report.tables import TABLES_KEY, run_rows

MANIFEST_FORMAT = "graspcli-shard/1"
_NAME = re.compile(r"^manifest\.shard-(\d+)-of-(\d+)\.json$")

#: ``seed`` of :func:`manifest` when the caller does not give one: the manifest then has no ``seed`` key,
#: which :func:`merge` reads as "unknown" (as in manifests written before the seed was recorded), never as
#: "no --seed" (``null``), which would be a claim about the run.
UNRECORDED: Any = object()

#: The largest --seed a run takes: graspcli.spec.schema.MAX_SEED, which the batch layer does not import
#: (it never opens a spec; tests/pipeline/test_pipeline.py).
MAX_SEED = 2**63 - 1


def manifest_name(shard: Shard) -> str:
    return f"manifest.{shard.tag}.json"


def manifest(shard: Shard, command: str, count: int, digest: str, entries: list[dict],
             seed: int | None = UNRECORDED) -> dict:
    """A shard's manifest: the batch, the command, the ``--seed`` (None: none given) and its units.

    ``seed`` left out writes no ``seed`` key (unknown to :func:`merge`, as in
    older manifests).
    """
    doc = {
        "format": MANIFEST_FORMAT,
        "command": command,
        "shard": [shard.i, shard.n],
        "batch": {"count": count, "sha256": digest},
        "units": entries,
    }
    if seed is not UNRECORDED:
        doc["seed"] = seed
    return doc


@dataclass(frozen=True)
class MergeResult:
    problems: tuple[str, ...]
    rows: tuple[dict, ...]
    counts: dict
    exit_code: int


STATES = ("ok", "invalid", "failed")
_SHA256 = re.compile(r"^[0-9a-f]{64}$")


def _is_int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _kind(v) -> str:
    return "null" if v is None else {dict: "a mapping", list: "a list", str: "a string", bool: "a boolean"}.get(type(v), type(v).__name__)


def _csv_outputs(folder: Path, name: str) -> tuple[Path, Path] | None:
    """``NAME.report.csv`` and ``NAME.run.json`` beside a manifest, when both are regular files there (not links).

    What a ``--format csv`` shard leaves of a spec that ran instead of a JSON
    report. ``name`` is a unit's name as the manifest gives it: one made of
    a folder part or ``..`` finds nothing.
    """
    if not isinstance(name, str) or not name or Path(name).name != name or name in (".", "..") or "\\" in name:
        return None
    found = (folder / f"{name}.report.csv", folder / f"{name}.run.json")
    if all(p.is_file() and not p.is_symlink() for p in found):
        return found
    return None


def validate_manifest(path: Path, doc, key: tuple[int, int]) -> list[str]:
    """Every problem of one manifest, one ``PATH: field.path: message`` line each (empty when sound).

    Checked: the format, ``shard`` against the file name, ``batch`` (count,
    sha256), ``command`` and ``seed`` when given, and per unit its index (an
    integer in [0, count)), path, name, state and report. A unit that ran
    (state ok or failed) must name its own report: a plain file name
    ``NAME.report.json`` in the manifest's folder (no folder part, no ``..``,
    not a link out of the folder), a regular file, named after the unit and
    not claimed by another unit. The one exception is a spec that ran
    without a JSON report (``--format csv``): ``report: null`` with
    ``NAME.report.csv`` and ``NAME.run.json`` beside the manifest.
    """
    out: list[str] = []

    def bad(field: str, msg: str) -> None:
        out.append(f"{path}: {field}: {msg}")

    if not isinstance(doc, dict):
        return [f"{path}: expected a manifest (a JSON object), got {_kind(doc)}"]
    if doc.get("format") != MANIFEST_FORMAT:
        bad("format", f"expected {MANIFEST_FORMAT!r}, got {doc.get('format')!r}")
    shard = doc.get("shard")
    if not (isinstance(shard, list) and len(shard) == 2 and all(_is_int(v) for v in shard)):
        bad("shard", f"expected [I, N] (two integers), got {shard!r}"[:200])
    elif tuple(shard) != key:
        bad("shard", f"{shard} disagrees with the file name (shard {key[0]}-of-{key[1]})")
    batch = doc.get("batch")
    count = None
    if not isinstance(batch, dict):
        bad("batch", f"expected a mapping with count and sha256, got {_kind(batch)}")
    else:
        if not (_is_int(batch.get("count")) and batch["count"] >= 0):
            bad("batch.count", f"expected a non-negative integer, got {_kind(batch.get('count'))}")
        else:
            count = batch["count"]
        if not (isinstance(batch.get("sha256"), str) and _SHA256.match(batch["sha256"])):
            bad("batch.sha256", "expected 64 lowercase hexadecimal digits")
    # command and seed are compared across the shards; a manifest without them is read as "unknown"
    if "command" in doc and not (isinstance(doc["command"], str) and doc["command"]):
        bad("command", f"expected a command name (a non-empty string), got {_kind(doc['command'])}")
    if "seed" in doc and not (doc["seed"] is None or (_is_int(doc["seed"]) and 0 <= doc["seed"] <= MAX_SEED)):
        bad("seed", f"expected null (no --seed) or an integer in 0 ... 2**63-1, got {doc['seed']!r}"[:200])
    units = doc.get("units")
    if not isinstance(units, list):
        bad("units", f"expected a list of units, got {_kind(units)}")
        return out
    folder = path.parent.resolve()
    claimed: dict[str, int] = {}
    for j, e in enumerate(units):
        f = f"units[{j}]"
        if not isinstance(e, dict):
            bad(f, f"expected a mapping, got {_kind(e)}")
            continue
        idx = e.get("index")
        if not _is_int(idx):
            bad(f + ".index", f"expected an integer, got {_kind(idx)}")
        elif count is not None and not 0 <= idx < count:
            bad(f + ".index", f"{idx} is outside the batch's 0..{count - 1}")
        state = e.get("state")
        for name in ("path", "name"):
            if name == "name" and e.get(name) is None and state == "invalid":
                continue  # a spec invalid before its name was known (unparsable YAML, a bad name:): it has no outputs
            if not (isinstance(e.get(name), str) and e[name]):
                bad(f"{f}.{name}", f"expected a non-empty string, got {_kind(e.get(name))}")
        if state not in STATES:
            bad(f + ".state", f"expected one of {', '.join(STATES)}, got {state!r}"[:200])
        report = e.get("report")
        if report is None:
            if state == "ok" and _csv_outputs(path.parent, e.get("name")) is not None:
                continue  # a --format csv shard: the rows are read from NAME.report.csv and NAME.run.json
            if state in ("ok", "failed"):
                bad(f + ".report", f"null for a spec that ran (state {state}), and no NAME.report.json, nor "
                                   "NAME.report.csv with NAME.run.json (--format csv), beside the manifest: its "
                                   "summary row would be lost")
            continue
        if not isinstance(report, str):
            bad(f + ".report", f"expected a file name or null, got {_kind(report)}")
            continue
        if state == "invalid":
            bad(f + ".report", "an invalid spec has no report")
            continue
        if Path(report).name != report or report in (".", "..") or "\\" in report:
            bad(f + ".report", f"{report!r}: expected a file name in the manifest's folder, not a path")
            continue
        if isinstance(e.get("name"), str) and report != f"{e['name']}.report.json":
            bad(f + ".report", f"{report!r} is not this unit's report (expected {e['name'] + '.report.json'!r})")
            continue
        if report in claimed:
            bad(f + ".report", f"{report!r} is also the report of units[{claimed[report]}]")
            continue
        claimed[report] = j
        rp = path.parent / report
        if rp.is_symlink():
            bad(f + ".report", f"{report!r} is a symbolic link (a report is a regular file beside its manifest)")
        elif rp.resolve().parent != folder:
            bad(f + ".report", f"{report!r} leads out of the manifest's folder")
        elif not rp.is_file():
            bad(f + ".report", f"{report!r}: no such regular file beside the manifest")
    return out


def _shown_seed(seed: int | None) -> str:
    return "no --seed" if seed is None else f"--seed {seed}"


def run_conflicts(found: dict[tuple[int, int], tuple[Path, dict]]) -> list[str]:
    """One line per manifest whose command or ``--seed`` differs from the first shard's that records it.

    Shards of one batch must be run alike, or the merged summary mixes two
    runs (an ``optimize`` row beside an ``analyze`` row; candidates sampled
    from two seeds). A manifest without ``seed`` (or ``command``) was written
    before it was recorded: its value is unknown, so it is compared with
    nothing rather than refused, which keeps such shards mergeable.
    """
    lines: list[str] = []
    ordered = sorted(found.items())
    for field, shown in (("command", repr), ("seed", _shown_seed)):
        # a key that is absent is unknown (a manifest older than the seed's record), not a value: refusing it
        # would make every shard written before the upgrade unmergeable with one written after
        known = [(key, f, doc[field]) for key, (f, doc) in ordered if field in doc]
        if not known:
            continue
        (ri, rn), rf, ref = known[0]
        for _, f, value in known[1:]:
            if value != ref:
                what = f"ran {shown(value)}" if field == "command" else f"ran with {shown(value)}"
                them = f"ran {shown(ref)}" if field == "command" else f"with {shown(ref)}"
                lines.append(f"{f}: {field}: this shard {what}, shard {ri}/{rn} ({rf}) {them}; "
                             f"merge takes the shards of one run (one command, one --seed)")
    return lines


def _csv_unit_rows(f: Path, e: dict, j: int, problems: list[str]) -> list[dict]:
    """The rows of a unit of a ``--format csv`` shard: ``NAME.report.csv``, with ``NAME.run.json``'s other tables.

    ``NAME.report.csv`` holds exactly the spec's summary rows, written as
    summary.csv writes them, so its cells are copied as text; the run record
    keeps the spec's rows of the run's other tables
    (:func:`graspcli.report.tables.record_tables`), as ``--resume`` reads them.
    A problem appends one located line and gives no rows.
    """
    where = f"{f}: units[{j}].report"
    found = _csv_outputs(f.parent, e["name"])
    if found is None:  # validated, then removed
        problems.append(f"{where}: null, and {e['name']}.report.csv or {e['name']}.run.json is gone")
        return []
    table, record = found
    try:
        rows = list(csv.DictReader(table.read_text(encoding="utf-8").splitlines()))
        rec = json.loads(record.read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError, csv.Error) as exc:
        problems.append(f"{where}: {table.name} or {record.name} is unreadable: {str(exc)[:200]}")
        return []
    if not rows or any(r.get("name") != e["name"] for r in rows):
        got = sorted({r.get("name") for r in rows}, key=str)[:3]
        problems.append(f"{where}: {table} is not the summary of {e['name']!r} (its rows name {got!r})")
        return []
    if not isinstance(rec, dict) or rec.get("spec") != e["path"] or table.name not in (rec.get("outputs") or ()):
        problems.append(f"{where}: {record} is not the run record of {e['path']!r} that wrote {table.name}")
        return []
    side = rec.get(TABLES_KEY, {})  # absent: the spec has no rows in the other tables
    if not (isinstance(side, dict) and all(isinstance(v, list) and all(isinstance(r, dict) for r in v)
                                           for v in side.values())):
        problems.append(f"{where}: {record}: {TABLES_KEY}: expected a mapping of table names to lists of rows")
        return []
    if side:
        rows[0][TABLES_KEY] = side
    return rows


def merge(dirs: list[Path]) -> MergeResult:
    """Combine the shard outputs found in ``dirs`` (see the module docstring).

    Every manifest is validated first (:func:`validate_manifest`); any problem
    ends the merge with exit 2 and one located line per problem. So do shards
    of different batches, and shards run by different commands or with
    different ``--seed`` values (:func:`run_conflicts`).
    """
    problems: list[str] = []
    found: dict[tuple[int, int], tuple[Path, dict]] = {}
    for d in dirs:
        if not d.is_dir():
            problems.append(f"{d}: not a folder")
            continue
        for f in sorted(d.iterdir()):
            m = _NAME.match(f.name)
            if not m:
                continue
            key = (int(m.group(1)), int(m.group(2)))
            if not f.is_file():
                problems.append(f"{f}: not a regular file")
                continue
            try:
                doc = json.loads(f.read_text())
            except (OSError, ValueError, RecursionError) as exc:
                problems.append(f"{f}: unreadable manifest: {str(exc)[:200]}")
                continue
            bad = validate_manifest(f, doc, key)
            if bad:
                problems.extend(bad)
                continue
            if key in found:
                problems.append(f"{f}: shard {key[0]}/{key[1]} also in {found[key][0].parent}")
                continue
            found[key] = (f, doc)
    if not found:
        if not problems:
            problems.append("no shard manifests (manifest.shard-I-of-N.json) in " + ", ".join(map(str, dirs)))
        return MergeResult(tuple(problems), (), {}, 2)
    if problems:
        return MergeResult(tuple(problems), (), {}, 2)
    ns = {n for _, n in found}
    batches = {(doc["batch"]["count"], doc["batch"]["sha256"]) for _, doc in found.values()}
    if len(ns) > 1 or len(batches) > 1:
        problems.append("the manifests come from different batches (shard counts or spec lists differ)")
        return MergeResult(tuple(problems), (), {}, 2)
    problems.extend(run_conflicts(found))
    if problems:
        return MergeResult(tuple(problems), (), {}, 2)
    n = ns.pop()
    count = batches.pop()[0]
    for i in range(1, n + 1):
        if (i, n) not in found:
            problems.append(f"shard {i}/{n} is missing (no manifest.shard-{i}-of-{n}.json)")
    units: dict[int, tuple[Path, dict, int]] = {}
    for (i, _), (f, doc) in sorted(found.items()):
        for j, e in enumerate(doc["units"]):
            idx = e["index"]
            if idx in units:
                problems.append(f"{f}: units[{j}].index: unit {idx} ({e['path']}) also appears in {units[idx][0].name}")
            units[idx] = (f, e, j)
    missing = [i for i in range(count) if i not in units]
    if missing and not any("is missing" in p for p in problems):
        problems.append(f"{len(missing)} specs were run by no shard (first: index {missing[0]})")
    rows: list[dict] = []
    counts = {"ok": 0, "invalid": 0, "failed": 0}
    for idx in sorted(units):
        f, e, j = units[idx]
        counts[e["state"]] += 1
        if e["report"] is None:
            if e["state"] == "ok":  # validated: a --format csv shard's unit
                rows.extend(_csv_unit_rows(f, e, j, problems))
            continue
        rp = f.parent / e["report"]
        try:
            report = json.loads(rp.read_text())
        except (OSError, ValueError, RecursionError) as exc:
            problems.append(f"{f}: units[{j}].report: {rp} is unreadable: {str(exc)[:200]}")
            continue
        if not isinstance(report, dict) or report.get("name") != e["name"]:
            got = report.get("name") if isinstance(report, dict) else _kind(report)
            problems.append(f"{f}: units[{j}].report: {rp} is not the report of {e['name']!r} (it names {got!r})")
            continue
        rows.extend(run_rows(report))  # summary.csv rows, carrying the other tables' rows
    if problems:
        return MergeResult(tuple(problems), tuple(rows), counts, 2)
    code = 2 if counts.get("invalid") else (1 if counts.get("failed") else 0)
    return MergeResult((), tuple(rows), counts, code)
