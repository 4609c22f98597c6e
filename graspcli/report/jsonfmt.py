"""Canonical JSON: sorted keys, 12 significant digits, no NaN or Infinity.

Floats are rounded to 12 significant digits (far below any tolerance that
matters, far above double-precision noise that differs between BLAS builds)
and ``-0.0`` is written as ``0.0``, so equal inputs give byte-identical files.

A report is written in one pass over its values (:func:`dumps_json`), the
same text as ``json.dumps(canonical(obj), sort_keys=True, indent=2,
ensure_ascii=False)``; the field path of a value that cannot be written (a
non-finite number, an unknown type) is only built when there is one, by
running the located version (:func:`canonical`) over the object again.
"""
from __future__ import annotations

import json
import math
from typing import Any

import numpy as np

SIGNIFICANT_DIGITS = 12

_FMT = f".{SIGNIFICANT_DIGITS}g"
_isfinite = math.isfinite
_esc = json.encoder.encode_basestring  # the C version where there is one: json.dumps(ensure_ascii=False)'s
_float_repr = float.__repr__
_int_repr = int.__repr__


class _Unwritable(Exception):
    """A value the fast path does not write: the located path says why (or writes it)."""


def _float(x: float, where: str) -> float:
    if not math.isfinite(x):
        raise ValueError(f"non-finite number {x!r} at {where or 'top level'} (reports are strict JSON)")
    if x == 0.0:
        return 0.0
    return float(f"{x:.{SIGNIFICANT_DIGITS}g}")


def _located(obj: Any, where: str = "") -> Any:
    """:func:`canonical`, carrying every value's field path for the error message."""
    if isinstance(obj, dict):
        return {str(k): _located(v, f"{where}.{k}" if where else str(k)) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_located(v, f"{where}[{i}]") for i, v in enumerate(obj)]
    if isinstance(obj, np.ndarray):
        return _located(obj.tolist(), where)
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return _float(float(obj), where)
    if obj is None or isinstance(obj, str):
        return obj
    raise TypeError(f"cannot write {type(obj).__name__} at {where}")


def _round(x: float) -> float:
    if not _isfinite(x):
        raise _Unwritable
    return float(format(x, _FMT)) if x != 0.0 else 0.0


def _canon(obj: Any) -> Any:
    """:func:`canonical` without paths; raises _Unwritable where the located version raises."""
    t = type(obj)
    if t is float:
        return _round(obj)
    if t is dict:
        return {(k if type(k) is str else str(k)): _canon(v) for k, v in obj.items()}
    if t is list or t is tuple:
        return [_canon(v) for v in obj]
    if t is str or t is int or t is bool or obj is None:
        return obj
    # numpy scalars and arrays, subclasses of the builtins: the located version's rules, in its order
    if isinstance(obj, dict):
        return {str(k): _canon(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_canon(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _canon(obj.tolist())
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return _round(float(obj))
    if isinstance(obj, str):
        return obj
    raise _Unwritable


def canonical(obj: Any, where: str = "") -> Any:
    """A copy of ``obj`` with numpy types unwrapped and every float canonical.

    Raises ValueError (a non-finite number) or TypeError (a type JSON has
    not), naming the value's field path.
    """
    try:
        return _canon(obj)
    except _Unwritable:
        return _located(obj, where)


def float_text(x: float) -> str:
    """``repr(_round(x))`` for a finite non-zero float, from its ``.12g`` text without parsing it back.

    A float's repr is its shortest round-trip digits, and those of a number
    read from 12 significant digits are the 12 digits less trailing zeros
    (doubles hold ~15.9 digits, so no shorter string reads back to the same
    double), which is what ``.12g`` writes. The two texts differ only in
    form: repr writes ``.0`` on a whole number, and keeps positional
    notation up to 1e16 where ``.12g`` goes to exponents from 1e12; below
    the normal range (|x| < 2.2e-308) fewer digits are held. Those cases
    take the round trip.
    """
    s = format(x, _FMT)
    e = s.find("e")
    if e < 0:
        return s if "." in s else s + ".0"
    exp = int(s[e + 2:])
    if (exp < 16) if s[e + 1] == "+" else (exp >= 308):
        return _float_repr(float(s))
    return s


class _NotFloats(Exception):
    """A list holds something other than floats: its elements take the general path."""


def _not_float() -> bool:
    raise _NotFloats


#: The text of a float that is zero (either sign) or not finite, for the float-vector path: zeros are
#: written ``0.0`` (as :func:`_round` makes them); a non-finite number is refused as the general path does.
class _ZeroOrRefuse(dict):
    def __missing__(self, key: float) -> str:
        raise _Unwritable


_ZERO = _ZeroOrRefuse({0.0: "0.0"})  # -0.0 == 0.0: the same key


def _text(obj: Any, indent: str) -> str:
    """The JSON text of canonical(obj) at ``indent`` (the json module's indent=2, sorted keys)."""
    t = type(obj)
    if t is float:
        return float_text(obj) if obj != 0.0 and _isfinite(obj) else _ZERO[obj]
    if t is dict:
        if not obj:
            return "{}"
        inner = indent + "  "
        for k in obj:
            if type(k) is not str:  # str(k) might collide with another key: the json module's rules
                raise _Unwritable
        sep = ",\n" + inner
        return "{\n" + inner + sep.join([_esc(k) + ": " + _text(obj[k], inner) for k in sorted(obj)]) \
            + "\n" + indent + "}"
    if t is list or t is tuple:
        if not obj:
            return "[]"
        inner = indent + "  "
        sep = ",\n" + inner
        try:  # most lists of a report are float vectors: each float inline, no call per element
            items = [float_text(v) if v != 0.0 and _isfinite(v) else _ZERO[v]
                     for v in obj if type(v) is float or _not_float()]
        except _NotFloats:
            items = [_text(v, inner) for v in obj]
        return "[\n" + inner + sep.join(items) + "\n" + indent + "]"
    if t is str:
        return _esc(obj)
    if t is int:
        return _int_repr(obj)
    if t is bool:
        return "true" if obj else "false"
    if obj is None:
        return "null"
    if t is np.ndarray:
        return _text(obj.tolist(), indent)
    raise _Unwritable  # numpy scalars, subclasses: the general path


def dumps_json(obj: Any) -> str:
    """Canonical, strict JSON text with a trailing newline.

    Raises ValueError (a non-finite number) or TypeError (a type JSON has
    not), naming the value's field path; then nothing has been written.
    """
    try:
        return _text(obj, "") + "\n"
    except _Unwritable:
        return json.dumps(canonical(obj), sort_keys=True, indent=2, allow_nan=False, ensure_ascii=False) + "\n"
