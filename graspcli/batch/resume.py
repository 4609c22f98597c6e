"""Resume: what makes a previous result reusable.

A report is reused when ``NAME.run.json`` records the same *inputs key*: the
hash of the graspcli version, the command and the options that change the
output (seed, formats), the spec file's bytes and the bytes of every file it
named (meshes, hand files). Anything else is recomputed.
"""
from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

from graspcli import __version__
from graspcli.spec.meshes import file_sha256 as file_digest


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


def reusable(path: str, name: str, out_dir: Path, command: str, seed: int | None, formats: tuple[str, ...]) -> dict[str, Any] | None:
    """The previous report of this spec if it can be reused, else None.

    Only a complete, successful previous result counts: its report and run
    record exist, the report's status is ``ok``, and the inputs key matches
    what the spec and the files it named hash to now.
    """
    run_file = out_dir / f"{name}.run.json"
    report_file = out_dir / f"{name}.report.json"
    if not (run_file.exists() and report_file.exists()):
        return None
    try:
        rec = json.loads(run_file.read_text())
        report = json.loads(report_file.read_text())
        files = [(f["path"], file_digest(f["path"])) for f in rec.get("files", [])]
        key = inputs_key(command, seed, formats, file_digest(path), files)
    except (OSError, ValueError, KeyError, TypeError):
        return None
    if rec.get("inputs") != key or report.get("status") != "ok" or report.get("spec") != path:
        return None
    for fmt, suffix in (("json", ".report.json"), ("csv", ".report.csv")):
        if fmt in formats and not (out_dir / f"{name}{suffix}").exists():
            return None
    return report
