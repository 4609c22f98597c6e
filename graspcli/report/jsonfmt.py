"""Canonical JSON: sorted keys, 12 significant digits, no NaN or Infinity.

Floats are rounded to 12 significant digits (far below any tolerance that
matters, far above double-precision noise that differs between BLAS builds)
and ``-0.0`` is written as ``0.0``, so equal inputs give byte-identical files.

A report is written in one pass over its values (:func:`dumps_json`), the
same text as ``json.dumps(canonical(obj), sort_keys=True, indent=2,
ensure_ascii=False)``; the same pass can give the canonical copy too
(:func:`dumps_canonical`: a report and the run's tables from one walk). Float
vectors, most of a report, are formatted in one call each, and each dict
layout (its keys, its depth) is laid out once. The field path of a value
that cannot be written (a non-finite number, an unknown type) is only built
when there is one, by running the located version (:func:`canonical`) over
the object again.
"""
from __future__ import annotations

import json
import math
import operator
from collections.abc import Callable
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


def _float_item(x: float) -> tuple[str, float]:
    """(text, canonical value) of a builtin float; raises _Unwritable when it is not finite."""
    if x == 0.0:
        return "0.0", 0.0
    if not _isfinite(x):
        raise _Unwritable
    s = float_text(x)
    return s, float(s)  # the text is the canonical value's repr, or its .12g digits: either reads back to it


_FLOATS = {float}
_TOKEN_FORMATS: dict[int, str] = {}
_VECTOR_FORMATS: dict[tuple[int, str], str] = {}
#: Formats and layouts are remembered up to these sizes and counts (a report's vectors and dicts are
#: small and few in kind; a long table or a dict keyed by data is laid out afresh, at the same cost
#: per element, rather than kept for the life of the process).
_MAX_REMEMBERED_LENGTH = 64
_MAX_REMEMBERED = 4096


def _remember(cache: dict, key: Any, n: int, value: str) -> str:
    if n <= _MAX_REMEMBERED_LENGTH and len(cache) < _MAX_REMEMBERED:
        cache[key] = value
    return value


def _token_format(n: int) -> str:
    return _remember(_TOKEN_FORMATS, n, n, f"%.{SIGNIFICANT_DIGITS}g " * n)


def _vector_format(n: int, indent: str) -> str:
    inner = indent + "  "
    return _remember(_VECTOR_FORMATS, (n, indent), n, "[\n" + inner
                     + (",\n" + inner).join([f"%.{SIGNIFICANT_DIGITS}g"] * n) + "\n" + indent + "]")


def _float_vector(obj: list | tuple, inner: str, indent: str) -> tuple[str, list[float]]:
    """(text, canonical copy) of a non-empty sequence of builtin floats, formatted in one call.

    The ``%.12g`` text of every element at once (the formatter ``format(x,
    ".12g")`` uses), laid out as the report writes the vector, and each
    element read back at C speed (``float`` skips the layout's whitespace).
    An element's ``%.12g`` text is the one :func:`float_text` gives but for
    a whole number (``.0`` added; ``-0`` is ``0.0``) and the rarer forms
    that take a round trip (exponents from ``e+``, subnormals): those take
    the token path or :func:`_float_item`. ``inf`` and ``nan`` hold an
    ``n``, no finite number's text does.
    """
    n = len(obj)
    values = tuple(obj)
    s = (_VECTOR_FORMATS.get((n, indent)) or _vector_format(n, indent)) % values
    if "n" in s:
        raise _Unwritable
    if "e+" in s or "e-3" in s:
        pairs = [_float_item(v) for v in obj]
        texts, canon = [p[0] for p in pairs], [p[1] for p in pairs]
    elif s.count(".") == n:  # every element has its point: the text is the report's
        return s, list(map(float, s[1:-1].split(",")))
    else:  # whole numbers (0, -0, 1, ...)
        t = (_TOKEN_FORMATS.get(n) or _token_format(n)) % values
        texts = t.split()
        canon = list(map(float, texts))
        if "-0 " in t:
            canon = [v + 0.0 for v in canon]  # -0.0 + 0.0 is 0.0: every zero is written 0.0
        texts = [x if "." in x or "e" in x else ("0.0" if x == "-0" else x + ".0") for x in texts]
    return "[\n" + inner + (",\n" + inner).join(texts) + "\n" + indent + "]", canon


#: The text of a scalar that a canonical copy keeps as it is, by its exact type (C functions: no Python call).
_KEPT_TEXT = {str: _esc, int: _int_repr, bool: {True: "true", False: "false"}.__getitem__,
              type(None): {None: "null"}.__getitem__}


#: Per dict layout (its keys in their order, the indent): the text with a ``%s`` per value, keys sorted,
#: and the pick of the values' texts in that order. A batch's reports hold the same few dozen layouts.
_LAYOUTS: dict[tuple[tuple[Any, ...], str], tuple[str, Callable[[list[str]], tuple[str, ...]]]] = {}


def _layout(keys: tuple[Any, ...], indent: str) -> tuple[str, Callable[[list[str]], tuple[str, ...]]]:
    """The layout of a dict with ``keys`` (insertion order) at ``indent``; raises _Unwritable for a non-``str`` key."""
    if any(type(k) is not str for k in keys):
        raise _Unwritable
    inner = indent + "  "
    order = sorted(range(len(keys)), key=keys.__getitem__)  # keys are unique: no ties
    body = (",\n" + inner).join([_esc(keys[i]).replace("%", "%%") + ": %s" for i in order])
    pick = operator.itemgetter(*order) if len(order) > 1 else (lambda texts: (texts[0],))
    layout = ("{\n" + inner + body + "\n" + indent + "}", pick)
    if len(keys) <= _MAX_REMEMBERED_LENGTH and len(_LAYOUTS) < _MAX_REMEMBERED:
        _LAYOUTS[keys, indent] = layout
    return layout


def _emit(obj: Any, indent: str) -> tuple[str, Any]:
    """(JSON text at ``indent``, canonical copy) of ``obj`` in one pass; raises _Unwritable where the located path raises.

    The text is json.dumps' (indent=2, sorted keys, ensure_ascii=False) of
    the copy; the copy keeps each dict's own key order (as :func:`canonical`
    does). A key that is not a ``str`` also raises _Unwritable: the located
    path decides what ``str(k)`` makes of it.
    """
    t = type(obj)
    if t is dict:
        if not obj:
            return "{}", {}
        layout = _LAYOUTS.get((keys := tuple(obj), indent)) or _layout(keys, indent)
        inner = indent + "  "
        kept = _KEPT_TEXT.get
        canon: dict[str, Any] = {}
        texts: list[str] = []
        for k, v in obj.items():
            tv = type(v)
            f = kept(tv)
            if f is not None:
                canon[k] = v
                texts.append(f(v))
            elif tv is float and v == 0.0:  # either sign: written 0.0
                canon[k] = 0.0
                texts.append("0.0")
            else:
                text, canon[k] = _float_item(v) if tv is float else _emit(v, inner)
                texts.append(text)
        return layout[0] % layout[1](texts), canon
    if t is list or t is tuple:
        if not obj:
            return "[]", []
        inner = indent + "  "
        if set(map(type, obj)) == _FLOATS:  # most lists of a report are float vectors
            return _float_vector(obj, inner, indent)
        texts, items = [], []
        for v in obj:
            text, c = _emit(v, inner)
            texts.append(text)
            items.append(c)
        return "[\n" + inner + (",\n" + inner).join(texts) + "\n" + indent + "]", items
    if t is float:
        return _float_item(obj)
    f = _KEPT_TEXT.get(t)
    if f is not None:
        return f(obj), obj
    # numpy scalars and arrays, subclasses of the builtins: the located version's rules, in its order
    if isinstance(obj, dict):
        raise _Unwritable
    if isinstance(obj, (list, tuple)):
        return _emit(list(obj), indent)
    if isinstance(obj, np.ndarray):
        return _emit(obj.tolist(), indent)
    if isinstance(obj, (bool, np.bool_)):
        return _emit(bool(obj), indent)
    if isinstance(obj, (int, np.integer)):
        return _emit(int(obj), indent)
    if isinstance(obj, (float, np.floating)):
        return _float_item(float(obj))
    if isinstance(obj, str):  # canonical() keeps a str subclass; the json module writes its characters
        return _esc(obj), obj
    raise _Unwritable


def dumps_canonical(obj: Any) -> tuple[str, Any] | None:
    """(:func:`dumps_json` text, :func:`canonical` copy) of ``obj`` from one pass over it, or None.

    For a writer that needs both (a report and the run's tables, which read
    the report's rounded numbers). None where :func:`dumps_json` takes its
    located path (a non-finite number, a type JSON has not, a key that is
    not a ``str``): it then says what is wrong, and where.
    """
    try:
        text, canon = _emit(obj, "")
    except _Unwritable:
        return None
    return text + "\n", canon


def dumps_json(obj: Any) -> str:
    """Canonical, strict JSON text with a trailing newline.

    Raises ValueError (a non-finite number) or TypeError (a type JSON has
    not), naming the value's field path; then nothing has been written.
    """
    try:
        return _emit(obj, "")[0] + "\n"
    except _Unwritable:
        return json.dumps(canonical(obj), sort_keys=True, indent=2, allow_nan=False, ensure_ascii=False) + "\n"
