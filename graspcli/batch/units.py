"""Work units and the plan of a batch: names, duplicates, shards.

A unit is one spec at a fixed position of the whole batch. The plan is the
same on every shard (it depends only on the list of spec paths), so shards of
one batch never disagree about which unit is whose.
"""
from __future__ import annotations

import hashlib
import os
import re
from collections.abc import Callable
from dataclasses import dataclass

from graspcli.errors import Problem
from graspcli.pipeline import peek_unit


@dataclass(frozen=True)
class WorkUnit:
    """One spec of the batch. ``index`` is its position in the whole batch.

    ``candidates`` is the number of sampling candidates the spec asks for
    (0 for specs that do not sample): large sampled specs are split into
    candidate chunks when the run has workers to share them.
    """

    index: int
    path: str
    name: str | None
    candidates: int = 0


@dataclass(frozen=True)
class Shard:
    """Shard ``i`` of ``n`` (1-based): the units whose index ≡ i − 1 (mod n)."""

    i: int
    n: int

    def __str__(self) -> str:
        return f"{self.i}/{self.n}"

    @property
    def tag(self) -> str:
        return f"shard-{self.i}-of-{self.n}"

    def owns(self, index: int) -> bool:
        return index % self.n == self.i - 1


_SHARD = re.compile(r"^\s*(\d+)\s*/\s*(\d+)\s*$")


def parse_shard(text: str) -> Shard:
    """'2/8' → Shard(2, 8); raises ValueError with the expected form."""
    m = _SHARD.match(text or "")
    if not m:
        raise ValueError(f"expected I/N with 1 <= I <= N (e.g. 2/8), got {text!r}")
    i, n = int(m.group(1)), int(m.group(2))
    if not (1 <= i <= n):
        raise ValueError(f"expected I/N with 1 <= I <= N (e.g. 2/8), got {text!r}")
    return Shard(i, n)


def chunk_ranges(candidates: int, size: int) -> list[tuple[int, int]]:
    """Split candidates [0, n) into consecutive ranges of ``size`` (the last may be shorter)."""
    return [(lo, min(lo + size, candidates)) for lo in range(0, candidates, size)]


def batch_digest(paths: list[str]) -> str:
    """Identity of a batch: the hash of its ordered list of spec paths."""
    h = hashlib.sha256()
    for p in paths:
        h.update(p.encode("utf-8", "surrogateescape") + b"\0")  # a file name's own bytes, UTF-8 or not
    return h.hexdigest()


def _same_file(a: str, b: str) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def plan(paths: list[str], *, check_names: bool = True,
         keep: Callable[[int], bool] | None = None) -> tuple[list[WorkUnit], dict[int, tuple[str, ...]]]:
    """All units of the batch, and the specs invalid before any work: ``{index: their stderr lines}``.

    Those are the specs that would write the same report name as an earlier
    spec of the batch. A name belongs to the first spec of the batch that
    names it and loads: when two specs name one report, the earlier one is
    loaded here, and if it is invalid (it would write nothing) the later one
    takes the name and the earlier one is invalid with its own problems, with
    no clean-up of its earlier outputs (they are under the name the later one
    now writes). Names are peeked (:func:`graspcli.pipeline.peek_unit`); only
    the specs of a clash are loaded. ``keep(i)``: whether spec ``i`` will be
    loaded in this process, which may then take the document the peek read.
    """
    seen: dict[str, int] = {}
    units, rejected = [], {}
    for i, p in enumerate(paths):
        name, cand = peek_unit(p, keep is not None and keep(i)) if check_names else (None, 0)
        if name is not None and name in seen and (j := seen[name]) not in rejected:
            problems = _load_problems(paths[j])
            if problems:  # the claimant writes nothing: this spec takes the name
                rejected[j] = problems
                seen[name] = i
            else:
                twice = " (the same file, given twice)" if _same_file(p, paths[j]) else ""
                rejected[i] = (Problem(p, "name", f"report name {name!r} is already used by {paths[j]} in this run"
                                                  f"{twice}").line(),)
        elif name is not None and name not in seen:
            seen[name] = i
        units.append(WorkUnit(i, p, name, cand))
    return units, rejected


def _load_problems(path: str) -> tuple[str, ...]:
    """The stderr lines of a spec that does not load (validate), or () when it does: a clash's claimant."""
    from graspcli.pipeline import load

    spec, problems = load(path)
    return () if spec is not None else problems
