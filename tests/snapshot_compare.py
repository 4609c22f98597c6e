"""Snapshots compared number by number, to what a report's numbers mean, not to their last digits.

A report holds numbers of three kinds: exact ones (inputs, closed forms, verdicts, canonical bases),
solver results, accurate to the solver's tolerance, and the solver's own diagnostics (iteration
counts, duality gaps). Machines with other BLAS kernels or SIMD paths hand the solvers problem data
that differ in the last bits; the solvers then take other paths (one iteration more, a gap of
1.750683e-9 instead of 1.750692e-9) and stop at other points within their tolerance (clarabel's
min-norm forces differed by 8e-6 relative between two OpenBLAS kernels of one machine). A snapshot
that pins 9 digits of every number then fails on every machine but the one that wrote it.

So a stored snapshot matches when the texts are equal, or else when the two values have the same
keys, lengths, types and exact values everywhere, but for floats, which agree to
:data:`REL` relative plus :data:`ABS`; a certificate's entries (a unit separating wrench, whose
direction is any of a cone of valid ones) to :data:`CERTIFICATE_ABS`; and for the diagnostics
(:data:`DIAGNOSTICS`), whose values are not compared at all, only their presence and type.
"""
from __future__ import annotations

import math
from typing import Any

from syrupy.extensions.amber import AmberSnapshotExtension

#: Relative and absolute agreement of two floats of a report: a solver's tolerance, with room.
REL = 1e-5
ABS = 1e-7
#: Agreement of the entries of a certificate (its path names ``certificate``): unit vectors chosen from many valid ones.
CERTIFICATE_ABS = 1e-5
#: Keys of solver diagnostics: how a solver got there, not where it got.
DIAGNOSTICS = frozenset({"iterations", "ik_iterations", "initial_point_iterations", "duality_gap", "dual_residual",
                         "min_eigenvalue", "newton_decrement", "passes"})


def _read(text: str) -> Any:
    """The value an amber serialisation of plain data (dicts, lists, numbers, strings) holds."""
    return eval(text, {"__builtins__": {}}, {"dict": dict, "list": list, "True": True, "False": False, "None": None})


def _number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def close(a: Any, b: Any, path: tuple[str, ...] = ()) -> bool:
    """Whether ``a`` and ``b`` agree by the rules of this module (``path``: the keys down to them)."""
    if path and path[-1] in DIAGNOSTICS:
        return type(a) is type(b) or (_number(a) and _number(b))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(close(a[k], b[k], (*path, k)) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(close(x, y, path) for x, y in zip(a, b))
    if isinstance(a, float) and isinstance(b, float):
        if not (math.isfinite(a) and math.isfinite(b)):
            return a == b or (math.isnan(a) and math.isnan(b))
        floor = CERTIFICATE_ABS if "certificate" in path else ABS
        return abs(a - b) <= REL * max(abs(a), abs(b)) + floor
    return type(a) is type(b) and a == b


class TolerantAmberExtension(AmberSnapshotExtension):
    """Amber snapshots (the same files) that match by :func:`close` where the texts differ."""

    def matches(self, *, serialized_data: Any, snapshot_data: Any) -> bool:
        if serialized_data == snapshot_data:
            return True
        try:
            return close(_read(serialized_data), _read(snapshot_data))
        except Exception:  # not plain data: the texts decide
            return False
