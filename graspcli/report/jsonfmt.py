"""Canonical JSON: sorted keys, 12 significant digits, no NaN or Infinity.

Floats are rounded to 12 significant digits (far below any tolerance that
matters, far above double-precision noise that differs between BLAS builds)
and ``-0.0`` is written as ``0.0``, so equal inputs give byte-identical files.
"""
from __future__ import annotations

import json
import math
from typing import Any

import numpy as np

SIGNIFICANT_DIGITS = 12


def _float(x: float, where: str) -> float:
    if not math.isfinite(x):
        raise ValueError(f"non-finite number {x!r} at {where or 'top level'} (reports are strict JSON)")
    if x == 0.0:
        return 0.0
    return float(f"{x:.{SIGNIFICANT_DIGITS}g}")


def canonical(obj: Any, where: str = "") -> Any:
    """A copy of ``obj`` with numpy types unwrapped and every float canonical."""
    if isinstance(obj, dict):
        return {str(k): canonical(v, f"{where}.{k}" if where else str(k)) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [canonical(v, f"{where}[{i}]") for i, v in enumerate(obj)]
    if isinstance(obj, np.ndarray):
        return canonical(obj.tolist(), where)
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return _float(float(obj), where)
    if obj is None or isinstance(obj, str):
        return obj
    raise TypeError(f"cannot write {type(obj).__name__} at {where}")


def dumps_json(obj: Any) -> str:
    """Canonical, strict JSON text with a trailing newline."""
    return json.dumps(canonical(obj), sort_keys=True, indent=2, allow_nan=False, ensure_ascii=False) + "\n"
