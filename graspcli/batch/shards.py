"""Shard manifests and ``graspcli merge``.

Every shard of a batch writes ``manifest.shard-I-of-N.json``: the batch's
identity (number of specs, hash of their ordered paths), the shard, and the
state and report of every unit it ran. ``merge`` reads the manifests of all
shards, checks that all N are present, agree on the batch, and together ran
every unit exactly once, then writes one ``summary.csv`` in batch order.
"""
from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path

from graspcli.batch.units import Shard

MANIFEST_FORMAT = "graspcli-shard/1"
_NAME = re.compile(r"^manifest\.shard-(\d+)-of-(\d+)\.json$")


def manifest_name(shard: Shard) -> str:
    return f"manifest.{shard.tag}.json"


def manifest(shard: Shard, command: str, count: int, digest: str, entries: list[dict]) -> dict:
    return {
        "format": MANIFEST_FORMAT,
        "command": command,
        "shard": [shard.i, shard.n],
        "batch": {"count": count, "sha256": digest},
        "units": entries,
    }


@dataclass(frozen=True)
class MergeResult:
    problems: tuple[str, ...]
    rows: tuple[dict, ...]
    counts: dict
    exit_code: int


def merge(dirs: list[Path]) -> MergeResult:
    """Combine the shard outputs found in ``dirs`` (see the module docstring)."""
    from graspcli.report import summary_rows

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
            try:
                doc = json.loads(f.read_text())
            except (OSError, ValueError) as exc:
                problems.append(f"{f}: unreadable manifest: {exc}")
                continue
            key = (int(m.group(1)), int(m.group(2)))
            if key in found:
                problems.append(f"{f}: shard {key[0]}/{key[1]} also in {found[key][0].parent}")
                continue
            found[key] = (f, doc)
    if not found:
        problems.append("no shard manifests (manifest.shard-I-of-N.json) in " + ", ".join(map(str, dirs)))
        return MergeResult(tuple(problems), (), {}, 2)
    ns = {n for _, n in found}
    batches = {(doc["batch"]["count"], doc["batch"]["sha256"]) for _, doc in found.values()}
    if len(ns) > 1 or len(batches) > 1:
        problems.append("the manifests come from different batches (shard counts or spec lists differ)")
        return MergeResult(tuple(problems), (), {}, 2)
    n = ns.pop()
    count = batches.pop()[0]
    for i in range(1, n + 1):
        if (i, n) not in found:
            problems.append(f"shard {i}/{n} is missing (no manifest.shard-{i}-of-{n}.json)")
    units: dict[int, tuple[Path, dict]] = {}
    for (i, _), (f, doc) in sorted(found.items()):
        for e in doc["units"]:
            idx = int(e["index"])
            if idx in units:
                problems.append(f"unit {idx} ({e['path']}) appears in {units[idx][0].name} and {f.name}")
            units[idx] = (f, e)
    missing = [i for i in range(count) if i not in units]
    if missing and not any("is missing" in p for p in problems):
        problems.append(f"{len(missing)} specs were run by no shard (first: index {missing[0]})")
    rows: list[dict] = []
    counts = {"ok": 0, "invalid": 0, "failed": 0}
    for idx in sorted(units):
        f, e = units[idx]
        counts[e["state"]] = counts.get(e["state"], 0) + 1
        if e.get("report"):
            rp = (f.parent / e["report"])
            try:
                rows.extend(summary_rows(json.loads(rp.read_text())))
            except (OSError, ValueError) as exc:
                problems.append(f"{rp}: unreadable report: {exc}")
    if problems:
        return MergeResult(tuple(problems), tuple(rows), counts, 2)
    code = 2 if counts.get("invalid") else (1 if counts.get("failed") else 0)
    return MergeResult((), tuple(rows), counts, code)
