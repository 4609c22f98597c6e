"""Shared pydantic building blocks and the translation of their errors.

Every validation error becomes one :class:`~graspcli.errors.Problem` with a
field path such as ``contacts[2].normal`` and a message that says what was
expected and what was found.
"""
from __future__ import annotations

import dataclasses
import difflib
import math
import operator
import re
import threading
import types
import unicodedata
import typing
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Optional

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, ValidationError, WithJsonSchema

from graspcli.errors import Problem, SpecError
from graspcli.tol import (MAX_ABS_NUMBER, MAX_LENGTH, MAX_MASS, MAX_MU, MAX_NAME_BYTES, MAX_SHOWN_CHARS,
                          MAX_STRING_CHARS, MAX_YAML_DEPTH, MIN_MU, ZERO_NORMAL)


#: Serialises the first build of a spec model's validator (see :class:`Strict`).
_BUILD_LOCK = threading.Lock()


def built(model: type[BaseModel]) -> type[BaseModel]:
    """``model`` with its validator built (once per process, one thread at a time).

    The spec models are built on first use, not on import (``defer_build``):
    a run builds the schemas of the sections its specs have, which is most of
    ``graspcli validate``'s own start-up. pydantic's build on first use is not
    thread-safe (two threads may build at once, and some pydantic versions
    validate with a half-built model's parent meanwhile), so every top-level
    use goes through here first: :meth:`Strict.model_validate` does, and a
    section made from its defaults is made as ``built(Model)()``. A nested
    section is validated by its parent's validator and needs no build of its
    own (which is why ``Strict`` has no ``__init__`` of its own: pydantic
    validates a model that has one through it, section by section, each then
    needing its own validator).
    """
    if not model.__pydantic_complete__:
        with _BUILD_LOCK:
            if not model.__pydantic_complete__:
                model.model_rebuild()
    return model


class Strict(BaseModel):
    """Base of every spec section: unknown keys rejected, values immutable, the validator built on first use (:func:`built`)."""

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True, defer_build=True)

    @classmethod
    def model_validate(cls, obj: Any, **kwargs: Any):
        """pydantic's ``model_validate``, after the model's validator is built (:func:`built`)."""
        return super(Strict, built(cls)).model_validate(obj, **kwargs)


# -- ranges: what a number or a vector may be, for its check and its JSON Schema alike ---------------------

@dataclass(frozen=True)
class NumberRange:
    """The interval a number of a spec must lie in, as its check enforces it and the JSON Schema states it.

    One record per rule, read by both: the check compares with :meth:`too_low` and :meth:`too_high` (and
    writes the bounds in its message from here), and ``graspcli schema`` states ``minimum`` or
    ``exclusiveMinimum``, ``maximum`` or ``exclusiveMaximum`` and ``integer`` or ``number`` from
    :meth:`json_schema`, so the two cannot drift. Put in a field's ``Annotated`` metadata, it is read by
    pydantic's JSON Schema only (:meth:`__get_pydantic_json_schema__`): validation and its messages stay
    the check's (a pydantic ``ge=``/``gt=`` would word them its own way).

    Attributes
    ----------
    low, high : float or None
        The bounds (None: unbounded on that side).
    low_open, high_open : bool
        The bound itself is outside (``exclusiveMinimum``/``exclusiveMaximum``).
    integer : bool
        A whole number (JSON Schema ``integer``, which takes 3.0 as the check does).
    nullable : bool
        null is accepted too (an unlimited side of a ``[lo, hi]`` limit).
    """

    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    integer: bool = False
    nullable: bool = False

    def too_low(self, x: float) -> bool:
        """Whether ``x`` lies below the range (at an open ``low`` included)."""
        return self.low is not None and (x <= self.low if self.low_open else x < self.low)

    def too_high(self, x: float) -> bool:
        """Whether ``x`` lies above the range (at an open ``high`` included)."""
        return self.high is not None and (x >= self.high if self.high_open else x > self.high)

    def __contains__(self, x: float) -> bool:
        return not (self.too_low(x) or self.too_high(x))

    @property
    def interval(self) -> str:
        """The range as messages write it: ``(0, 180]``."""
        lo = "-inf" if self.low is None else f"{self.low:g}"
        hi = "inf" if self.high is None else f"{self.high:g}"
        return f"{'(' if self.low_open or self.low is None else '['}{lo}, {hi}{')' if self.high_open or self.high is None else ']'}"

    def json_schema(self) -> dict[str, Any]:
        """This range as a JSON Schema (Draft 2020-12)."""
        kind = "integer" if self.integer else "number"
        out: dict[str, Any] = {"type": [kind, "null"] if self.nullable else kind}
        if self.low is not None:
            out["exclusiveMinimum" if self.low_open else "minimum"] = self.low
        if self.high is not None:
            out["exclusiveMaximum" if self.high_open else "maximum"] = self.high
        return out

    def __get_pydantic_json_schema__(self, core_schema: Any, handler: Any) -> dict[str, Any]:
        return self.json_schema()


@dataclass(frozen=True)
class VectorRange:
    """The lengths a list of numbers may have and the range of its entries (read as :class:`NumberRange` is).

    Attributes
    ----------
    entries : NumberRange, VectorRange or tuple of NumberRange
        Every entry's range (a VectorRange: the rows of a matrix), or one range per position (a fixed
        ``[lo, hi, count]``-like tuple, whose length is the tuple's).
    lengths : tuple of int or None
        The lengths it may have (``(2, 3)``: a point in the plane or in space); None: any from ``min_length``.
    min_length : int
        The shortest it may be when ``lengths`` is None.
    """

    entries: NumberRange | VectorRange | tuple[NumberRange, ...]
    lengths: tuple[int, ...] | None = None
    min_length: int = 0

    def json_schema(self) -> dict[str, Any]:
        """This vector as a JSON Schema (Draft 2020-12)."""
        out: dict[str, Any] = {"type": "array"}
        lengths = self.lengths
        if isinstance(self.entries, tuple):
            out["prefixItems"] = [e.json_schema() for e in self.entries]
            out["items"] = False
            lengths = (len(self.entries),)
        else:
            out["items"] = self.entries.json_schema()
        if lengths is None:
            if self.min_length:
                out["minItems"] = self.min_length
        elif list(lengths) == list(range(min(lengths), max(lengths) + 1)):
            out["minItems"], out["maxItems"] = min(lengths), max(lengths)
        else:  # (3, 6): a planar or a spatial wrench
            out["anyOf"] = [{"minItems": n, "maxItems": n} for n in lengths]
        return out

    def __get_pydantic_json_schema__(self, core_schema: Any, handler: Any) -> dict[str, Any]:
        return self.json_schema()


#: any number of a spec: finite and at most MAX_ABS_NUMBER in magnitude
NUMBER = NumberRange(-MAX_ABS_NUMBER, MAX_ABS_NUMBER)
POSITIVE = NumberRange(0, MAX_ABS_NUMBER, low_open=True)
NONNEGATIVE = NumberRange(0, MAX_ABS_NUMBER)
INTEGER = NumberRange(integer=True)
POSITIVE_INT = NumberRange(1, integer=True)
#: a mass [kg]: positive (the check of :data:`POSITIVE`), at most MAX_MASS
MASS = dataclasses.replace(POSITIVE, high=MAX_MASS)
#: a Coulomb friction coefficient [-]
MU = NumberRange(MIN_MU, MAX_MU)
#: a length [m]: positive (the check of :data:`POSITIVE`), at most MAX_LENGTH
LENGTH = dataclasses.replace(POSITIVE, high=MAX_LENGTH)
#: a coordinate of a position [m]
COORDINATE = NumberRange(-MAX_LENGTH, MAX_LENGTH)
#: one side of a ``[lo, hi]`` limit: a number, or null for no limit
LIMIT = dataclasses.replace(NUMBER, nullable=True)

VECTOR = VectorRange(NUMBER)
VECTOR2 = VectorRange(NUMBER, (2,))
VECTOR3 = VectorRange(NUMBER, (3,))
VECTOR23 = VectorRange(NUMBER, (2, 3))
#: a wrench: planar [fx, fy, tz] or spatial
VECTOR36 = VectorRange(NUMBER, (3, 6))
#: a position [m] in the plane or in space
POINT23 = VectorRange(COORDINATE, (2, 3))
#: rows of numbers (their common length is the check's)
MATRIX = VectorRange(VectorRange(NUMBER, min_length=1), min_length=1)
LIMIT_PAIR = VectorRange(LIMIT, (2,))
LIMIT_PAIRS = VectorRange(LIMIT_PAIR, min_length=1)


# -- scalar and vector types ------------------------------------------------

def shorten(text: str, limit: int = MAX_SHOWN_CHARS) -> str:
    """``text`` cut to ``limit`` characters (with how much was left out)."""
    if len(text) <= limit:
        return text
    return f"{text[:limit]}... ({len(text) - limit} more characters)"


def _fmt(v: Any, limit: int = MAX_SHOWN_CHARS) -> str:
    """A value as an error message shows it: at most ``limit`` characters, whatever its size.

    Lists are written element by element until the budget is spent, so an
    aliased list that expands to 10⁹ entries costs no more than a short one.
    """
    parts: list[str] = []
    budget = [limit + 1]

    def emit(text: str) -> bool:
        parts.append(text[: budget[0]])
        budget[0] -= len(text)
        return budget[0] > 0

    def walk(x: Any, depth: int) -> bool:
        if isinstance(x, (list, tuple)):
            if depth > MAX_YAML_DEPTH:
                return emit("[...]")
            if not emit("["):
                return False
            for i, y in enumerate(x):
                if (i and not emit(", ")) or not walk(y, depth + 1):
                    return False
            return emit("]")
        if isinstance(x, dict):
            return emit("{...}" if x else "{}")
        if isinstance(x, str):
            return emit(repr(x[: limit + 1]))
        if isinstance(x, bool) or x is None:
            return emit(repr(x))
        if isinstance(x, int):
            if abs(x) >= 10 ** 30:
                return emit(f"<an integer of {len(str(abs(x))) if x.bit_length() < 14000 else 'over 4000'} digits>")
            return emit(repr(x))
        if isinstance(x, float):
            return emit(str(int(x)) if x.is_integer() and abs(x) < 1e15 else repr(x))
        return emit(f"<{type(x).__name__}>")

    if not walk(v, 0):
        return "".join(parts)[:limit] + "..."
    return "".join(parts)


_NUMERIC = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


def _bounded(f: float, v: Any, bound: float) -> float:
    if abs(f) > bound:
        raise ValueError(f"expected a number of magnitude at most {bound:g}, got {_fmt(v)}")
    return f


_EXPONENT_FORM = re.compile(r"^([-+]?)(\d*)(\.\d*)?[eE]([-+]?)(\d+)$")


def _text_number_fix(x: Any) -> str | None:
    """How to write a string that reads as a number so that YAML reads a number, or None for another string.

    YAML 1.1 (PyYAML) reads a float only with a point in the mantissa and a
    signed exponent, so ``1e3`` and ``5e-3`` stay text: the fix writes the
    same number as ``1.0e+3`` and ``5.0e-3``.
    """
    text = x.strip() if isinstance(x, str) else ""
    if _NUMERIC.match(text) is None:
        return None
    m = _EXPONENT_FORM.match(text)
    fixed = None
    if m is not None:
        sign, whole, frac, esign, exp = m.groups()
        fixed = f"{sign}{whole or '0'}{frac if frac and frac != '.' else '.0'}e{esign or '+'}{exp}"
    if fixed is None or _yaml_reads_a_number(text):  # only quotes make this form text
        return "a quoted number is text; write it without quotes"
    return f"YAML reads {text} as text; write {fixed}"


def _yaml_reads_a_number(text: str) -> bool:
    """Whether PyYAML's resolver reads the plain (unquoted) scalar ``text`` as an int or a float."""
    import yaml

    tag = yaml.resolver.Resolver().resolve(yaml.ScalarNode, text, (True, False))
    return tag in ("tag:yaml.org,2002:int", "tag:yaml.org,2002:float")


def _number(v: Any, bound: float = NUMBER.high) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        fix = _text_number_fix(v)
        raise ValueError(f"expected a number, got {_fmt(v)}" + (f" (a string: {fix})" if fix else ""))
    try:
        f = float(v)
    except OverflowError:
        limit = f" of magnitude at most {bound:g}" if math.isfinite(bound) else ""
        raise ValueError(f"expected a finite number{limit}, got {_fmt(v)} (too large for a float)") from None
    if not math.isfinite(f):
        raise ValueError(f"expected a finite number, got {_fmt(v)}")
    return _bounded(f, v, bound)


def _positive(v: Any, bound: float = POSITIVE.high) -> float:
    f = _number(v, bound)
    if POSITIVE.too_low(f):
        raise ValueError(f"expected a positive number, got {_fmt(v)}")
    return f


def _nonnegative(v: Any) -> float:
    f = _number(v, NONNEGATIVE.high)
    if NONNEGATIVE.too_low(f):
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
    if POSITIVE_INT.too_low(i):
        raise ValueError(f"expected a positive whole number, got {_fmt(v)}")
    return i


_FLOAT_TYPE = frozenset((float,))
_NUMBER_TYPES = frozenset((float, int))


def _vector(v: Any, bound: float = VECTOR.entries.high, max_length: int | None = None) -> tuple[float, ...]:
    if not isinstance(v, (list, tuple)):
        raise ValueError(f"expected a vector (a list of numbers), got {_fmt(v)}")
    if max_length is not None and len(v) > max_length:
        raise ValueError(f"expected at most {max_length} numbers, got {len(v)}")
    types = set(map(type, v))
    if types and types <= _NUMBER_TYPES:  # what YAML gives nearly always: floats, or ints (a normal [-1, 0, 0])
        try:
            out = tuple(v) if types == _FLOAT_TYPE else tuple(map(float, v))  # what the loop below converts
        except OverflowError:  # an int beyond floats: the loop below says so
            out = None
        hi = float(bound)
        # float comparisons (false for nan and inf), element by element in C: the loop below says which failed
        if out is not None and all(map(hi.__ge__, out)) and all(map((-hi).__le__, out)):
            return out
    out = []
    for x in v:
        if isinstance(x, bool) or not isinstance(x, (int, float)):
            fix = _text_number_fix(x)
            raise ValueError(f"expected a vector of numbers, got {_fmt(v)}" + (f" ({_fmt(x)} is a string: {fix})" if fix else ""))
        try:
            f = float(x)
        except OverflowError:
            raise ValueError(f"expected numbers of magnitude at most {bound:g}, got {_fmt(v)}") from None
        if not math.isfinite(f):
            raise ValueError(f"expected finite numbers, got {_fmt(v)}")
        if abs(f) > bound:
            raise ValueError(f"expected numbers of magnitude at most {bound:g}, got {_fmt(v)}")
        out.append(f)
    return tuple(out)


def _vector_n(*lengths: int, bound: float = NUMBER.high):
    names = " or ".join(f"{n}-vector" for n in lengths)

    def check(v: Any) -> tuple[float, ...]:
        if isinstance(v, (list, tuple)) and len(v) > max(lengths):
            raise ValueError(f"expected a {names}, got {len(v)} entries")
        out = _vector(v, bound)
        if len(out) not in lengths:
            raise ValueError(f"expected a {names}, got {_fmt(v)}")
        return out

    return check


def vector_check(shape: VectorRange):
    """The check of a vector of ``shape``'s lengths whose entries lie within ±``shape.entries.high``."""
    entries = shape.entries
    if not isinstance(entries, NumberRange) or entries.low != -entries.high:
        raise TypeError(f"a vector check bounds the entries' magnitude; got {shape}")
    if shape.lengths is None:
        return _vector if entries.high == VECTOR.entries.high else (lambda v: _vector(v, entries.high))
    return _vector_n(*shape.lengths, bound=entries.high)


_vector23 = vector_check(VECTOR23)  # one check for every direction (not a closure built per value)


def _nonzero_vector(v: Any) -> tuple[float, ...]:
    out = _vector23(v)
    if math.sqrt(sum(map(operator.mul, out, out))) <= ZERO_NORMAL:  # the squares summed left to right
        if any(out):  # not zero, only too short to be a direction anyone meant: say where the line is
            raise ValueError(f"expected a direction longer than {ZERO_NORMAL:g} (a vector that short counts as "
                             f"zero), got {_fmt(v)}")
        raise ValueError(f"expected a non-zero {len(out)}-vector, got {_fmt(v)}")
    return out


def _name(v: Any) -> str:
    if not isinstance(v, str) or not v.strip():
        raise ValueError(f"expected a non-empty name, got {_fmt(v)}")
    if v in (".", ".."):  # the output files would be hidden ones (..report.json), named for no grasp
        raise ValueError(f"expected a name usable as a file name (not '.' or '..', which name folders), got {_fmt(v)}")
    if any(c in v for c in "/\\"):  # NUL, a control character, is refused below as one
        raise ValueError(f"expected a name usable as a file name (no '/', '\\\\'), got {_fmt(v)}")
    check_name_length(v)
    if any(unicodedata.category(c) in ("Cc", "Cf", "Zl", "Zp") for c in v):
        raise ValueError(f"expected a name without control characters (line breaks, tabs...), got {_fmt(v)}")
    return v


def check_report_name(v: Any) -> str:
    """``v`` if it may name a report (and so the output files): the checks of every ``name:``, or ValueError."""
    return _name(v)


def stem_problem(path: str) -> Problem | None:
    """Why the stem of the spec file ``path`` cannot be its report name (a spec without ``name:``), or None.

    The stem names the output files as a ``name:`` would, so it passes the same checks
    (:func:`check_report_name`): a file ``a<newline>b.yaml`` or ``..yaml`` would otherwise write
    ``a<newline>b.report.json`` or a hidden ``..report.json``.
    """
    stem = Path(path).stem
    try:
        check_name_length(stem)
    except ValueError as exc:
        why = f"its stem is too long ({exc})"
    else:
        try:
            check_report_name(stem)
        except ValueError as exc:
            why = str(exc)
        else:
            return None
    return Problem(path, "name", f"the file name cannot be a report name: {why}; give 'name:' in the spec")


def check_name_length(v: str) -> str:
    """A report name fits a file name with its suffixes: at most MAX_NAME_BYTES UTF-8 bytes."""
    n = len(v.encode("utf-8", "surrogatepass"))
    if n > MAX_NAME_BYTES:
        raise ValueError(f"expected a name of at most {MAX_NAME_BYTES} bytes (it names the output files), got {n} bytes: {_fmt(v, 60)}")
    return v


def _string(v: Any) -> str:
    if not isinstance(v, str) or not v:
        raise ValueError(f"expected a non-empty string, got {_fmt(v)}")
    if len(v) > MAX_STRING_CHARS:
        raise ValueError(f"expected a string of at most {MAX_STRING_CHARS} characters, got {len(v)}: {_fmt(v, 60)}")
    return v


def _matrix(v: Any) -> tuple[tuple[float, ...], ...]:
    if not isinstance(v, (list, tuple)) or len(v) < MATRIX.min_length or not all(isinstance(r, (list, tuple)) for r in v):
        raise ValueError(f"expected a matrix (a list of rows of numbers), got {_fmt(v)}")
    rows = tuple(_vector(r, MATRIX.entries.entries.high) for r in v)
    if len({len(r) for r in rows}) != 1 or len(rows[0]) < MATRIX.entries.min_length:
        raise ValueError(f"expected rows of one common, non-zero length, got lengths {[len(r) for r in rows]}")
    return rows


def _limit_pairs(v: Any) -> tuple[tuple[float, float], ...]:
    """[[lo, hi], ...]; null for an unlimited side (−inf / +inf)."""
    if not isinstance(v, (list, tuple)) or len(v) < LIMIT_PAIRS.min_length:
        raise ValueError(f"expected a list of [lo, hi] pairs, got {_fmt(v)}")
    out = []
    for pair in v:
        if not isinstance(pair, (list, tuple)) or len(pair) not in LIMIT_PAIR.lengths:
            raise ValueError(f"expected [lo, hi] pairs (null for an unlimited side), got {_fmt(pair)}")
        lo = -math.inf if pair[0] is None else _number(pair[0], LIMIT.high)
        hi = math.inf if pair[1] is None else _number(pair[1], LIMIT.high)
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
        fix = _text_number_fix(v)
        raise ValueError("expected a positive number, a list of numbers (a diagonal) or a list of rows (a matrix), "
                         f"got {_fmt(v)}" + (f" (a string: {fix})" if fix else ""))
    return _positive(v)


def _mass(v: Any) -> float:
    f = _positive(v, math.inf)  # (MASS is POSITIVE's below)
    if MASS.too_high(f):
        raise ValueError(f"expected a mass of at most {MASS.high:g} kg, got {_fmt(v)}")
    return f


def _mu(v: Any) -> float:
    f = _positive(v, math.inf)
    if MU.too_low(f):
        raise ValueError(f"expected a friction coefficient of at least {MU.low:g} (below it the cone is numerically "
                         f"a ray: use model 'frictionless'), got {_fmt(v)}")
    if MU.too_high(f):
        raise ValueError(f"expected a friction coefficient of at most {MU.high:g} (beyond it the cone is "
                         f"numerically a half-space), got {_fmt(v)}")
    return f


def _length(v: Any) -> float:
    f = _positive(v, math.inf)  # (LENGTH is POSITIVE's below)
    if LENGTH.too_high(f):
        raise ValueError(f"expected a length of at most {LENGTH.high:g} m, got {_fmt(v)}")
    return f


#: The largest seed of numpy's generators a spec (``sampling.seed``, ``analysis.robust.seed``), ``--seed``
#: and the API's ``seed=`` take: seeds are non-negative and fit a signed 64-bit integer.
MAX_SEED: int = 2**63 - 1


def bounded_int(low: int, high: int, what: str = "", *, stated: NumberRange | None = None):
    """A whole number in [low, high]; the message names the limit (and ``what`` it protects).

    The JSON Schema states [low, high], or ``stated`` when a later check of the spec narrows it (and reads
    its bound from ``stated``).
    """
    rng = NumberRange(low, high, integer=True)

    def check(v: Any) -> int:
        i = _integer(v)
        if rng.too_low(i):
            what_low = "a positive whole number" if low == 1 else f"a whole number >= {low}"
            raise ValueError(f"expected {what_low}, got {_fmt(v)}")
        if rng.too_high(i):
            raise ValueError(f"expected at most {high}{(' ' + what) if what else ''}, got {_fmt(v)}")
        return i

    return Annotated[int, BeforeValidator(check), stated or rng]


def vector_type(shape: VectorRange, check=None):
    """The annotated type of a vector field of ``shape``: checked by ``check`` (default :func:`vector_check`)."""
    return Annotated[tuple[float, ...], BeforeValidator(check or vector_check(shape)), shape]


# Each type carries the range its check reads (NumberRange, VectorRange): the JSON Schema states it.
Number = Annotated[float, BeforeValidator(_number), NUMBER]
Positive = Annotated[float, BeforeValidator(_positive), POSITIVE]
NonNegative = Annotated[float, BeforeValidator(_nonnegative), NONNEGATIVE]
Integer = Annotated[int, BeforeValidator(_integer), INTEGER]
PositiveInt = Annotated[int, BeforeValidator(_positive_int), POSITIVE_INT]
Vector = vector_type(VECTOR)
Vector23 = vector_type(VECTOR23)
#: positions, anchors, centres of mass [m]: each coordinate within ±MAX_LENGTH
Point23 = vector_type(POINT23)
Mass = Annotated[float, BeforeValidator(_mass), MASS]
Mu = Annotated[float, BeforeValidator(_mu), MU]
Length = Annotated[float, BeforeValidator(_length), LENGTH]
Vector36 = vector_type(VECTOR36)
#: a non-zero direction (the schema states its lengths and entries; not being zero is the check's)
Direction = vector_type(VECTOR23, _nonzero_vector)
Vector3 = vector_type(VECTOR3)
Name = Annotated[str, BeforeValidator(_name)]
String = Annotated[str, BeforeValidator(_string)]
Matrix = Annotated[tuple[tuple[float, ...], ...], BeforeValidator(_matrix), MATRIX]
LimitPairs = Annotated[tuple[tuple[float, float], ...], BeforeValidator(_limit_pairs), LIMIT_PAIRS]
#: a positive number, a diagonal (a vector) or a matrix (rows)
Weight = Annotated[Any, BeforeValidator(_weight), WithJsonSchema(
    {"anyOf": [POSITIVE.json_schema(), VECTOR.json_schema(), MATRIX.json_schema()]})]
#: A document's ``$schema``: the JSON Schema an editor checks the file against (``graspcli schema``);
#: validation ignores its value. Field of every top-level model (specs and hand files).
SchemaRef = Annotated[Optional[str], Field(alias="$schema", description="The JSON Schema of this file "
                                           "(for editors; `graspcli schema spec` prints it). Ignored by graspcli.")]


def choice(*allowed: str, aliases: dict[str, str] | None = None, normalize=None):
    """A string restricted to ``allowed``, with a did-you-mean on a near miss.

    ``aliases`` maps other accepted names (after ``normalize``, e.g. case
    folding) to their canonical one, which is what the record holds.
    """
    aliases = aliases or {}
    norm = normalize or (lambda x: x)

    def check(v: Any) -> str:
        if isinstance(v, str) and v in allowed:
            return v
        if isinstance(v, str) and aliases:
            key = norm(v)
            if key in aliases:
                return aliases[key]
        msg = f"expected one of {', '.join(repr(a) for a in allowed)}; got {_fmt(v)}"
        if isinstance(v, str):
            names = list(allowed) + list(aliases)
            near = difflib.get_close_matches((norm(v) if aliases else v)[:100], names, n=1)
            if near:
                msg += f" (did you mean {aliases.get(near[0], near[0])!r}?)"
        raise ValueError(msg)

    if aliases:  # aliases are matched after ``normalize``: an enum would refuse spellings the loader takes
        shown = {"type": "string", "examples": list(allowed),
                 "description": f"one of {', '.join(allowed)}, or another name of one (any case; spaces, hyphens "
                                f"and underscores alike): {', '.join(sorted(set(aliases) - set(allowed)))}"}
    else:
        shown = {"type": "string", "enum": list(allowed)}
    return Annotated[str, BeforeValidator(check), WithJsonSchema(shown)]


def _model_key(name: str) -> str:
    return re.sub(r"[\s_\-]+", "_", name.strip().lower())


def _model_aliases() -> dict[str, str]:
    from graspcli.contact.models import MODEL_ALIASES, ContactModel

    out = {_model_key(m.value): m.value for m in ContactModel}
    out.update({_model_key(a): c for a, c in MODEL_ALIASES.items()})
    return out


def _model_names() -> tuple[str, ...]:
    from graspcli.contact.models import ContactModel

    return tuple(m.value for m in ContactModel)


#: A contact model: the canonical names, or the literature's (hard finger,
#: PCWF, soft finger, SFC, frictionless point, FPC; any case, spaces,
#: hyphens or underscores), always held as the canonical name.
ModelName = choice(*_model_names(), aliases=_model_aliases(), normalize=_model_key)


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
        field = model.model_fields.get(part) or next(
            (f for f in model.model_fields.values() if f.alias == part), None)
        if field is None:
            # pydantic puts union member names in loc; match a candidate class
            return model
        models = _unwrap(field.annotation)
        model = models[0] if models else None
    return model


#: The location segments pydantic adds for the branch of a union that failed ('function-before[_positive(),
#: float]', 'dict[...]'): they are its internals, not keys of the spec.
_BRANCH_TAG = re.compile(r"(function-(before|after|wrap|plain)|dict|list|tuple|set|frozenset|nullable|default|"
                         r"json-or-python|lax-or-strict|chain|constrained-[a-z]+|is-instance|model|dataclass|"
                         r"typed-dict|tagged-union|union|literal|definition-ref)\[.*\]", re.S)
#: What a union branch built on one of our checks accepts, said in the plural (for "a mapping of A to B").
_PLURALS = {"_string": "names", "_name": "names", "_positive": "positive numbers", "_number": "numbers",
            "_nonnegative": "non-negative numbers", "_integer": "integers", "_positive_int": "positive integers"}


def _branch_split(loc: tuple[Any, ...]) -> tuple[int, str] | None:
    """The index and tag of the first union-branch segment of ``loc``, or None."""
    for i, part in enumerate(loc):
        if isinstance(part, str) and _BRANCH_TAG.fullmatch(part):
            return i, part
    return None


def _mapping_words(tag: str) -> str:
    """'dict[function-before[_string(), str],function-before[_positive(), float]]' → 'a mapping of names to
    positive numbers' (just 'a mapping' where a side is not one of our checks)."""
    inner = tag[len("dict["):-1]
    depth, cut = 0, -1
    for i, c in enumerate(inner):
        depth += (c == "[") - (c == "]")
        if c == "," and depth == 0:
            cut = i
            break
    if cut < 0:
        return "a mapping"
    sides = []
    for side in (inner[:cut], inner[cut + 1:]):
        m = re.match(r"function-\w+\[(\w+)\(\)", side.strip())
        sides.append(_PLURALS.get(m.group(1)) if m else None)
    return f"a mapping of {sides[0]} to {sides[1]}" if all(sides) else "a mapping"


def _merge_unions(problems: list[tuple[tuple[Any, ...], str, str, Any, str, tuple[Any, ...] | None]]) -> list[tuple[tuple[Any, ...], str]]:
    """Union errors said once, at the key: ``(loc, kind, msg, input, tag, site)`` → ``(loc, msg)``.

    Where some branch of a union failed inside the value (a key of the mapping it is), only those
    errors are kept: the value has that branch's shape. Where every branch failed on the value itself,
    one line names what each accepts: "expected a positive number or a mapping of names to positive
    numbers, got -3".
    """
    sites: dict[tuple[Any, ...], list[int]] = {}
    for i, (loc, _k, _m, _v, _t, site) in enumerate(problems):
        if site is not None:
            sites.setdefault(site, []).append(i)
    drop: set[int] = set()
    merged: dict[int, str] = {}
    for site, idx in sites.items():
        deep = [i for i in idx if len(problems[i][0]) > len(site)]
        if deep:
            deep_tags = {problems[i][4] for i in deep}
            drop.update(i for i in idx if problems[i][4] not in deep_tags)
            continue
        wants, got = [], None
        for i in idx:
            _loc, kind, msg, value, tag, _s = problems[i]
            if kind == "dict_type" and tag.startswith("dict["):
                want = _mapping_words(tag)
            else:
                head, sep, tail = msg.partition(", got ")
                want = head[len("expected "):] if head.startswith("expected ") else head
                if sep and got is None:
                    got = tail
            if want not in wants:
                wants.append(want)
        merged[idx[0]] = f"expected {' or '.join(wants)}, got {got if got is not None else _fmt(problems[idx[0]][3])}"
        drop.update(idx[1:])
    return [(loc, merged.get(i, msg)) for i, (loc, _k, msg, _v, _t, _s) in enumerate(problems) if i not in drop]


def problems_from(exc: ValidationError, root: type[BaseModel], path: str, prefix: tuple[Any, ...] = ()) -> list[Problem]:
    """One Problem per pydantic error, in the order pydantic found them.

    The segments pydantic adds for the branches of a union are left out of the field path, and a
    value refused by every branch gets one line naming the forms accepted (:func:`_merge_unions`).
    """
    raw: list[tuple[tuple[Any, ...], str, str, Any, str, tuple[Any, ...] | None]] = []
    for err in exc.errors(include_url=False):
        loc = tuple(err.get("loc", ()))
        split = _branch_split(loc)
        site, tag = (loc[:split[0]], split[1]) if split else (None, "")
        loc = tuple(p for p in loc if not (isinstance(p, str) and _BRANCH_TAG.fullmatch(p)))
        kind = err.get("type", "")
        if kind == "extra_forbidden" and loc:
            key = loc[-1]
            model = _model_at(root, loc[:-1])
            allowed = sorted(k for k in (f.alias or n for n, f in model.model_fields.items())
                             if not k.startswith("$")) if model is not None else []  # ($schema: for editors)
            msg = f"unknown key {_fmt(key, 60)}"
            near = difflib.get_close_matches(str(key)[:100], allowed, n=1)
            if near:
                msg += f"; did you mean {near[0]!r}?"
            elif allowed:
                msg += f"; expected one of {', '.join(allowed)}"
            raw.append((loc, kind, msg, err.get("input"), tag, site))
            continue
        if kind == "missing":
            msg = "required key is missing"
        elif kind == "too_long":
            ctx = err.get("ctx") or {}
            msg = f"expected at most {ctx.get('max_length')} entries, got {ctx.get('actual_length')}"
        elif kind == "value_error":
            ctx = err.get("ctx") or {}
            msg = shorten(str(ctx.get("error", err.get("msg", ""))))
        elif kind in ("model_type", "model_attributes_type", "dict_type"):
            msg = f"expected a mapping, got {_fmt(err.get('input'))}"
        elif kind in ("list_type", "tuple_type"):
            msg = f"expected a list, got {_fmt(err.get('input'))}"
        elif kind == "bool_type" or kind == "bool_parsing":
            msg = f"expected true or false, got {_fmt(err.get('input'))}"
        elif kind in ("string_type",):
            msg = f"expected a string, got {_fmt(err.get('input'))}"
        else:
            msg = shorten(str(err.get("msg", kind)))
        raw.append((loc, kind, msg, err.get("input"), tag, site))
    return [Problem(path, field_path(prefix + loc), msg) for loc, msg in _merge_unions(raw)]
