"""Shared pydantic building blocks and the translation of their errors.

Every validation error becomes one :class:`~graspcli.errors.Problem` with a
field path such as ``contacts[2].normal`` and a message that says what was
expected and what was found.
"""
from __future__ import annotations

import difflib
import math
import types
import typing
from typing import Annotated, Any

from pydantic import BaseModel, BeforeValidator, ConfigDict, ValidationError

from graspcli.errors import Problem


class Strict(BaseModel):
    """Base of every spec section: unknown keys rejected, values immutable."""

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)


# -- scalar and vector types ------------------------------------------------

def _fmt(v: Any) -> str:
    if isinstance(v, str):
        return repr(v)
    if isinstance(v, float) and v.is_integer() and abs(v) < 1e15:
        return str(int(v))
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_fmt(x) for x in v) + "]"
    return repr(v)


def _number(v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ValueError(f"expected a number, got {_fmt(v)}")
    f = float(v)
    if not math.isfinite(f):
        raise ValueError(f"expected a finite number, got {_fmt(v)}")
    return f


def _positive(v: Any) -> float:
    f = _number(v)
    if f <= 0:
        raise ValueError(f"expected a positive number, got {_fmt(v)}")
    return f


def _nonnegative(v: Any) -> float:
    f = _number(v)
    if f < 0:
        raise ValueError(f"expected a non-negative number, got {_fmt(v)}")
    return f


def _integer(v: Any) -> int:
    if isinstance(v, bool) or not isinstance(v, int):
        if isinstance(v, float) and v.is_integer():
            return int(v)
        raise ValueError(f"expected a whole number, got {_fmt(v)}")
    return int(v)


def _positive_int(v: Any) -> int:
    i = _integer(v)
    if i < 1:
        raise ValueError(f"expected a positive whole number, got {_fmt(v)}")
    return i


def _vector(v: Any) -> tuple[float, ...]:
    if not isinstance(v, (list, tuple)):
        raise ValueError(f"expected a vector (a list of numbers), got {_fmt(v)}")
    out = []
    for x in v:
        if isinstance(x, bool) or not isinstance(x, (int, float)):
            raise ValueError(f"expected a vector of numbers, got {_fmt(list(v))}")
        if not math.isfinite(float(x)):
            raise ValueError(f"expected finite numbers, got {_fmt(list(v))}")
        out.append(float(x))
    return tuple(out)


def _vector_n(*lengths: int):
    names = " or ".join(f"{n}-vector" for n in lengths)

    def check(v: Any) -> tuple[float, ...]:
        out = _vector(v)
        if len(out) not in lengths:
            raise ValueError(f"expected a {names}, got {_fmt(list(v)) if isinstance(v, (list, tuple)) else _fmt(v)}")
        return out

    return check


def _nonzero_vector(v: Any) -> tuple[float, ...]:
    out = _vector_n(2, 3)(v)
    if math.sqrt(sum(x * x for x in out)) <= 1e-12:
        raise ValueError(f"expected a non-zero {len(out)}-vector, got {_fmt(list(v))}")
    return out


def _name(v: Any) -> str:
    if not isinstance(v, str) or not v.strip():
        raise ValueError(f"expected a non-empty name, got {_fmt(v)}")
    if any(c in v for c in "/\\\0") or v in (".", ".."):
        raise ValueError(f"expected a name usable as a file name (no '/', '\\\\'), got {_fmt(v)}")
    return v


def _string(v: Any) -> str:
    if not isinstance(v, str) or not v:
        raise ValueError(f"expected a non-empty string, got {_fmt(v)}")
    return v


def _matrix(v: Any) -> tuple[tuple[float, ...], ...]:
    if not isinstance(v, (list, tuple)) or not v or not all(isinstance(r, (list, tuple)) for r in v):
        raise ValueError(f"expected a matrix (a list of rows of numbers), got {_fmt(v)}")
    rows = tuple(_vector(r) for r in v)
    if len({len(r) for r in rows}) != 1 or not rows[0]:
        raise ValueError(f"expected rows of one common, non-zero length, got lengths {[len(r) for r in rows]}")
    return rows


def _limit_pairs(v: Any) -> tuple[tuple[float, float], ...]:
    """[[lo, hi], ...]; null for an unlimited side (−inf / +inf)."""
    if not isinstance(v, (list, tuple)) or not v:
        raise ValueError(f"expected a list of [lo, hi] pairs, got {_fmt(v)}")
    out = []
    for pair in v:
        if not isinstance(pair, (list, tuple)) or len(pair) != 2:
            raise ValueError(f"expected [lo, hi] pairs (null for no limit), got {_fmt(pair)}")
        lo = -math.inf if pair[0] is None else _number(pair[0])
        hi = math.inf if pair[1] is None else _number(pair[1])
        if lo > hi:
            raise ValueError(f"expected lo <= hi, got {_fmt(list(pair))}")
        out.append((lo, hi))
    return tuple(out)


def _weight(v: Any) -> float | tuple:
    """A weight: a positive number, a diagonal (list of numbers) or a matrix (list of rows)."""
    if isinstance(v, (list, tuple)) and v and all(isinstance(r, (list, tuple)) for r in v):
        return _matrix(v)
    if isinstance(v, (list, tuple)):
        return _vector(v)
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ValueError(f"expected a positive number, a list of numbers (a diagonal) or a list of rows (a matrix), got {_fmt(v)}")
    return _positive(v)


Number = Annotated[float, BeforeValidator(_number)]
Positive = Annotated[float, BeforeValidator(_positive)]
NonNegative = Annotated[float, BeforeValidator(_nonnegative)]
Integer = Annotated[int, BeforeValidator(_integer)]
PositiveInt = Annotated[int, BeforeValidator(_positive_int)]
Vector = Annotated[tuple[float, ...], BeforeValidator(_vector)]
Vector23 = Annotated[tuple[float, ...], BeforeValidator(_vector_n(2, 3))]
Vector36 = Annotated[tuple[float, ...], BeforeValidator(_vector_n(3, 6))]
Direction = Annotated[tuple[float, ...], BeforeValidator(_nonzero_vector)]
Vector3 = Annotated[tuple[float, ...], BeforeValidator(_vector_n(3))]
Name = Annotated[str, BeforeValidator(_name)]
String = Annotated[str, BeforeValidator(_string)]
Matrix = Annotated[tuple[tuple[float, ...], ...], BeforeValidator(_matrix)]
LimitPairs = Annotated[tuple[tuple[float, float], ...], BeforeValidator(_limit_pairs)]
Weight = Annotated[Any, BeforeValidator(_weight)]


def choice(*allowed: str):
    """A string restricted to ``allowed``, with a did-you-mean on a near miss."""

    def check(v: Any) -> str:
        if isinstance(v, str) and v in allowed:
            return v
        msg = f"expected one of {', '.join(repr(a) for a in allowed)}; got {_fmt(v)}"
        if isinstance(v, str):
            near = difflib.get_close_matches(v, allowed, n=1)
            if near:
                msg += f" (did you mean {near[0]!r}?)"
        raise ValueError(msg)

    return Annotated[str, BeforeValidator(check)]


# -- errors -----------------------------------------------------------------

def field_path(loc: tuple[Any, ...]) -> str:
    """('contacts', 2, 'normal') → 'contacts[2].normal'."""
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out


def _unwrap(tp: Any) -> list[Any]:
    """The model classes an annotation can hold (through Optional, list, Annotated...)."""
    origin = typing.get_origin(tp)
    if origin is Annotated:
        return _unwrap(typing.get_args(tp)[0])
    if origin in (typing.Union, types.UnionType, list, tuple, dict, typing.Literal):
        out = []
        for a in typing.get_args(tp):
            out.extend(_unwrap(a))
        return out
    if isinstance(tp, type) and issubclass(tp, BaseModel):
        return [tp]
    return []


def _model_at(root: type[BaseModel], loc: tuple[Any, ...]) -> type[BaseModel] | None:
    model: type[BaseModel] | None = root
    for part in loc:
        if isinstance(part, int) or model is None:
            continue
        field = model.model_fields.get(part)
        if field is None:
            # pydantic puts union member names in loc; match a candidate class
            return model
        models = _unwrap(field.annotation)
        model = models[0] if models else None
    return model


def problems_from(exc: ValidationError, root: type[BaseModel], path: str, prefix: tuple[Any, ...] = ()) -> list[Problem]:
    """One Problem per pydantic error, in the order pydantic found them."""
    out: list[Problem] = []
    for err in exc.errors(include_url=False):
        loc = tuple(err.get("loc", ()))
        kind = err.get("type", "")
        if kind == "extra_forbidden" and loc:
            key = loc[-1]
            model = _model_at(root, loc[:-1])
            allowed = sorted(model.model_fields) if model is not None else []
            msg = f"unknown key {key!r}"
            near = difflib.get_close_matches(str(key), allowed, n=1)
            if near:
                msg += f"; did you mean {near[0]!r}?"
            elif allowed:
                msg += f"; expected one of {', '.join(allowed)}"
            out.append(Problem(path, field_path(prefix + loc), msg))
            continue
        if kind == "missing":
            msg = "required key is missing"
        elif kind == "value_error":
            ctx = err.get("ctx") or {}
            msg = str(ctx.get("error", err.get("msg", "")))
        elif kind in ("model_type", "model_attributes_type", "dict_type"):
            msg = f"expected a mapping, got {_fmt(err.get('input'))}"
        elif kind in ("list_type", "tuple_type"):
            msg = f"expected a list, got {_fmt(err.get('input'))}"
        elif kind == "bool_type" or kind == "bool_parsing":
            msg = f"expected true or false, got {_fmt(err.get('input'))}"
        elif kind in ("string_type",):
            msg = f"expected a string, got {_fmt(err.get('input'))}"
        else:
            msg = str(err.get("msg", kind))
        out.append(Problem(path, field_path(prefix + loc), msg))
    return out
