"""The Python API: specs in, reports out; and array-level functions for many grasps at once.

Everything here is re-exported at the package's top (``graspcli.analyze``, ...)
and imported only on first use, so ``import graspcli`` stays cheap.

Spec level — the same path as the command line, without files:

- :func:`load_spec` — a YAML file or a mapping → the validated spec record;
- :func:`analyze` / :func:`optimize` — a spec → :class:`Report`, the very
  mapping ``NAME.report.json`` holds, with typed access to its main fields.

Array level — stacks of n grasps of k contacts each, no spec needed:

- :func:`force_closure` — verdicts, margins and their certificates;
- :func:`epsilon` — the Ferrari–Canny ε (L1 or L∞);
- :func:`solve_forces` — optimal contact forces for an external wrench.

Conventions are the contract's: SI units, normals pointing into the body,
wrenches ``[fx, fy, fz, tx, ty, tz]`` about the reference point (planar
``[fx, fy, tz]``), contact frames by the tangent rule.
"""
from __future__ import annotations

import copy
import dataclasses
import difflib
import hashlib
import json
import math
import numbers
import reprlib
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from decimal import Decimal
from pathlib import Path
from typing import Any

import numpy as np

from graspcli.errors import Problem, SolverError, SpecError
from graspcli.typed import ArrayLike, FloatArray

#: The ``spec`` (and default ``name``) of a spec given as a mapping rather than a file.
MAPPING_SPEC = "<mapping>"


# -- spec level -----------------------------------------------------------------

def load_spec(spec: str | Path | Mapping[str, Any], *, base: str | Path | None = None) -> Any:
    """Read and validate one spec: a YAML file's path, or a mapping of the same keys.

    Parameters
    ----------
    spec : path or mapping
        A spec file, or its content as a mapping (``{"object": {...}, "contacts": [...]}``).
    base : path, optional
        For a mapping: the folder its relative file paths (``object.mesh``, ``hand``)
        are taken from; default the current folder. Ignored for a file (its own folder).

    Returns
    -------
    GraspSpec, LeggedSpec, CableSpec or KinematicsSpec
        The record of the spec's ``system`` (default ``grasp``); a spec record passes through.

    Raises
    ------
    SpecError
        Every problem found, each with its field path (``contacts[2].normal: expected ...``).
    """
    from graspcli.spec import SYSTEMS
    from graspcli.spec import load_spec as load_file

    if isinstance(spec, (str, Path)):
        return load_file(spec)
    if not isinstance(spec, Mapping):
        if hasattr(spec, "source") and hasattr(spec, "system"):
            return spec  # already a record
        raise TypeError(f"expected a spec file's path or a mapping, got {type(spec).__name__}")
    try:  # plain dicts, lists and scalars, as YAML gives them (numpy arrays and scalars become lists and numbers)
        raw = json.loads(json.dumps(dict(spec), default=_plain, allow_nan=True))
    except (TypeError, ValueError, RecursionError) as exc:
        raise SpecError(Problem(MAPPING_SPEC, "", f"cannot read the mapping as a spec: {exc}")) from None
    path = str(Path(base) / MAPPING_SPEC) if base is not None else MAPPING_SPEC
    sha = hashlib.sha256(json.dumps(raw, sort_keys=True).encode("utf-8")).hexdigest()
    system = raw.get("system", "grasp")
    if not isinstance(system, str) or system not in SYSTEMS:
        raise SpecError(Problem(path, "system", f"expected one of {', '.join(repr(s) for s in SYSTEMS)}; got {system!r}"))
    return SYSTEMS[system](raw, path, sha)


def _plain(value: Any) -> Any:
    """A numpy array or scalar in a spec mapping as the list or number YAML would give."""
    if hasattr(value, "tolist"):
        return value.tolist()
    raise TypeError(f"a value of type {type(value).__name__} is not a spec value (numbers, strings, lists, mappings)")


class _ReadOnly:
    """What a read-only container of a result refuses, and how it is copied: ``copy.copy`` and ``.copy()`` give a
    changeable shallow copy of the base type, ``copy.deepcopy`` a plain, changeable deep copy."""

    __slots__ = ()
    _kind = "container"
    _base: type = object  # the dict or list it is

    def _refuse(self, *args: Any, **kwargs: Any) -> Any:
        raise TypeError(f"this {self._kind} is read-only (a result of graspcli.api); copy.deepcopy() of it is a "
                        "changeable copy")

    def __copy__(self) -> Any:
        return self._base(self)

    def __deepcopy__(self, memo: dict) -> Any:
        return _thawed(self)

    def __reduce__(self) -> tuple:
        return (type(self), (self._base(self),))


class _ReadOnlyDict(_ReadOnly, dict):
    """A dict that refuses changes (a report's data as handed out): still a ``dict`` (``==`` a dict, ``json.dumps``,
    ``isinstance`` as before); only the methods that change it raise TypeError."""

    __slots__ = ()
    _kind, _base = "mapping", dict
    __setitem__ = __delitem__ = __ior__ = clear = pop = popitem = setdefault = update = _ReadOnly._refuse


class _ReadOnlyList(_ReadOnly, list):
    """A list that refuses changes, as :class:`_ReadOnlyDict`."""

    __slots__ = ()
    _kind, _base = "list", list
    __setitem__ = __delitem__ = __iadd__ = __imul__ = append = extend = insert = pop = remove = clear = sort = \
        reverse = _ReadOnly._refuse


def _read_only(value: Any) -> Any:
    """``value`` with every dict and list in it made read-only (copies), and every array a read-only view."""
    if isinstance(value, dict):
        return _ReadOnlyDict((k, _read_only(v)) for k, v in value.items())
    if isinstance(value, list):
        return _ReadOnlyList(_read_only(v) for v in value)
    if type(value) is tuple:
        return tuple(_read_only(v) for v in value)
    if isinstance(value, np.ndarray):
        view = value.view()
        view.setflags(write=False)
        return view
    return value


def _thawed(value: Any) -> Any:
    """A plain, changeable deep copy of what :func:`_read_only` made (dicts, lists, tuples, writable arrays)."""
    if isinstance(value, dict):
        return {k: _thawed(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_thawed(v) for v in value]
    if type(value) is tuple:
        return tuple(_thawed(v) for v in value)
    if isinstance(value, np.ndarray):
        return value.copy()
    return copy.deepcopy(value)


def _frozen_array(value: Any) -> Any:
    """A read-only copy of an array (None and other values as they are)."""
    if not isinstance(value, np.ndarray):
        return value
    out = value.copy()
    out.setflags(write=False)
    return out


@dataclass(frozen=True)
class Report(Mapping):
    """A report: the mapping ``NAME.report.json`` holds (``report["grasps"][0]["quality"]``), plus typed access.

    A report is read-only, all the way down: its dicts and lists refuse changes with TypeError
    (they are ``dict`` and ``list`` still, equal to the file's JSON), and :meth:`to_json` is the
    text the run wrote. ``copy.deepcopy(report.data)`` is a plain copy to change.

    Attributes
    ----------
    data : dict
        The report, exactly as its JSON file holds it (the same rounding of floats); read-only.
    tables : dict of str to list of dict
        Side tables written beside the report as ``NAME.<suffix>.csv`` (``workspace``, ``rolling``, ...):
        one dict per row, in the file's column order; read-only.
    profile : dict or None
        The hand's hardware profile, when the spec names a hand; read-only.
    """

    data: dict
    tables: dict = field(default_factory=dict)
    profile: dict | None = None
    _text: str | None = field(default=None, repr=False, compare=False)  # the report file's text, when run here

    def __post_init__(self) -> None:
        object.__setattr__(self, "data", _read_only(self.data))
        object.__setattr__(self, "tables", _read_only(self.tables))
        object.__setattr__(self, "profile", _read_only(self.profile))

    def __copy__(self) -> Report:
        return self  # immutable

    def __deepcopy__(self, memo: dict) -> Report:
        return self

    def __getitem__(self, key: str) -> Any:
        return self.data[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self.data)

    def __len__(self) -> int:
        return len(self.data)

    @property
    def name(self) -> str:
        return self.data["name"]

    @property
    def system(self) -> str:
        """``grasp``, ``legged``, ``cable`` or ``kinematics``."""
        return self.data["system"]

    @property
    def status(self) -> str:
        """``ok`` or ``failed``."""
        return self.data["status"]

    @property
    def grasps(self) -> list[dict]:
        """The grasp entries (a grasp report; empty for the other systems)."""
        return list(self.data.get("grasps", ()))

    @property
    def forces(self) -> dict | None:
        """The ``forces`` block of a legged or cable report (a grasp's are in :attr:`grasps`)."""
        return self.data.get("forces")

    @property
    def force_closure(self) -> np.ndarray:
        """(n,) bool — each grasp's verdict (``analyze`` reports of grasps)."""
        return np.array([bool(g["force_closure"]) for g in self.grasps], dtype=bool)

    def quality(self, metric: str) -> np.ndarray:
        """(n,) float — ``metric`` of each grasp, NaN where the report has none (null)."""
        values = [g.get("quality", {}).get(metric) for g in self.grasps]
        return np.array([np.nan if v is None else v for v in values], dtype=float)

    def to_json(self) -> str:
        """The report file's text, byte for byte (kept from the run: nothing can change it)."""
        if self._text is not None:
            return self._text
        from graspcli.report import dumps_json

        return dumps_json(_thawed(self.data))  # a report built here from a mapping


def _check_seed(seed: Any) -> int | None:
    """``seed`` if it is a seed ``--seed`` and a spec's ``sampling.seed`` take too: a whole number in 0 … 2**63 − 1.

    Checked before the spec is read, so a bad seed never runs: a float or a string is not rounded or
    parsed (``--seed`` takes neither), and a seed beyond the bound is not truncated.

    Raises
    ------
    TypeError
        ``seed`` is not an int (a bool, a float, a string, ...); numpy integers are ints here.
    ValueError
        ``seed`` is outside 0 … 2**63 − 1.
    """
    from graspcli.spec.schema import MAX_SEED

    if seed is None:
        return None
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)):
        raise TypeError(f"seed: expected a whole number (an int) in 0 ... {MAX_SEED}, got {type(seed).__name__} {seed!r}")
    value = int(seed)
    if not 0 <= value <= MAX_SEED:
        raise ValueError(f"seed: expected a whole number in 0 ... {MAX_SEED} (2**63 - 1, as --seed and sampling.seed), "
                         f"got {value}")
    return value


def _run(spec: Any, command: str, seed: Any, base: str | Path | None) -> Report:
    from graspcli import systems
    from graspcli.report import dumps_json
    from graspcli.report.units import with_units

    seed = _check_seed(seed)
    record = load_spec(spec, base=base)
    result = systems.run(record, command=command, seed=seed)
    text = dumps_json(with_units(result.report))  # what the file holds: the report's rounding, strict JSON
    tables = {suffix: [{c: row.get(c) for c in t.columns} for row in t.rows] for suffix, t in result.tables.items()}
    return Report(json.loads(text), tables, result.profile, text)


def analyze(spec: str | Path | Mapping[str, Any] | Any, *, seed: int | None = None,
            base: str | Path | None = None) -> Report:
    """Force closure, quality and force distribution of one spec: what ``graspcli analyze`` writes.

    Parameters
    ----------
    spec : path, mapping or spec record
        See :func:`load_spec`.
    seed : int, optional
        Overrides the spec's sampling seed (``--seed``): a whole number in 0 … 2**63 − 1.
    base : path, optional
        A mapping's folder for relative file paths.

    Returns
    -------
    Report
        ``report.data`` equals ``json.load(open("NAME.report.json"))`` of the command line's run.

    Raises
    ------
    TypeError
        ``seed`` is not an int (a bool, a float or a string is refused, not rounded or parsed).
    ValueError
        ``seed`` is outside 0 … 2**63 − 1 (the bounds of ``--seed`` and ``sampling.seed``).
    SpecError
        The spec is invalid.
    GraspcliError
        Computing failed (the command line writes a failed report instead).
    """
    return _run(spec, "analyze", seed, base)


def optimize(spec: str | Path | Mapping[str, Any] | Any, *, seed: int | None = None,
             base: str | Path | None = None) -> Report:
    """The force distribution only (contact forces, foot forces or cable tensions): what ``graspcli optimize`` writes.

    Parameters, returns and errors as :func:`analyze`.
    """
    return _run(spec, "optimize", seed, base)


# -- array level ----------------------------------------------------------------

def _what(value: Any) -> str:
    """How a message names a value of the wrong type: ``a string '0.5'``, ``None``, ``list [8]``."""
    if value is None:
        return "None"
    if isinstance(value, (str, bytes)):
        return f"a string {reprlib.repr(value)}"
    return f"{type(value).__name__} {reprlib.repr(value)}"


def _is_real(x: Any) -> bool:
    """Whether ``x`` is one real number (an int, a float, a numpy number, a Fraction or a Decimal; not a bool)."""
    return isinstance(x, (numbers.Real, Decimal)) and not isinstance(x, (bool, np.bool_))


def _floats(v: ArrayLike, name: str) -> FloatArray:
    """``v`` as a float array; TypeError for what is not real numbers.

    numpy alone would parse strings (``"0.5"``), read booleans as 0 and 1 and drop the imaginary
    part of complex numbers (with only a ComplexWarning); here each is refused, as a spec refuses it.
    """
    try:
        arr = np.asarray(v)
    except (ValueError, TypeError):  # nested lists of unequal lengths
        raise ValueError(f"{name}: expected a regular array of numbers (a number, or nested lists of equal "
                         f"lengths)") from None
    kind = arr.dtype.kind
    if kind in "fiu":
        return arr.astype(float, copy=False)
    if kind == "O":
        for i, x in enumerate(arr.flat):
            if not _is_real(x):
                if not arr.ndim:
                    raise TypeError(f"{name}: expected real numbers, got {_what(x)}")
                at = ", ".join(str(int(j)) for j in np.unravel_index(i, arr.shape))
                raise TypeError(f"{name}[{at}]: expected a real number, got {_what(x)}")
        try:
            return arr.astype(float)
        except (OverflowError, ValueError, TypeError):
            raise ValueError(f"{name}: expected finite numbers (a value is too large for a float)") from None
    if kind in "US":
        got = _what(arr.item()) if arr.ndim == 0 else "strings"
    elif kind == "b":
        got = "booleans"
    elif kind == "c":
        got = "complex numbers"
    else:
        got = f"values of dtype {arr.dtype}"
    raise TypeError(f"{name}: expected real numbers, got {got}")


def _stack(a: ArrayLike, name: str) -> FloatArray:
    arr = _floats(a, name)
    if arr.ndim == 2:
        arr = arr[None]
    if arr.ndim != 3 or arr.shape[2] not in (2, 3) or arr.shape[1] < 1:
        raise ValueError(f"{name}: expected shape (n, k, 3) or (n, k, 2) (or one grasp (k, d)), got {np.shape(a)}")
    from graspcli.tol import MAX_CONTACTS

    if arr.shape[1] > MAX_CONTACTS:  # a spec's limit: force programs grow with the square of k
        raise ValueError(f"{name}: expected at most {MAX_CONTACTS} contacts a grasp, got {arr.shape[1]}")
    finite = np.isfinite(arr)
    if not np.all(finite):
        at = tuple(int(i) for i in np.argwhere(~finite)[0])
        raise ValueError(f"{name}[{', '.join(map(str, at))}]: expected finite numbers, got {float(arr[at]):g}")
    return arr


def _directions(N: FloatArray) -> FloatArray:
    """The normals ``N`` (n, k, d), each one a contact can normalise: any finite non-zero vector.

    A normal whose plain length ``sqrt(x·x)`` overflows or underflows (or is at most ZERO_NORMAL, which a
    contact counts as zero) is divided by its largest |component| first; every other normal is passed
    as given, so that its contact normalises it bit for bit as before.

    Raises
    ------
    ValueError
        ``normals[i, j]`` is the zero vector.
    """
    from graspcli.tol import ZERO_NORMAL

    d = N.shape[2]
    amax = np.max(np.abs(N), axis=2)
    if np.any(amax == 0):
        i, j = np.argwhere(amax == 0)[0]
        raise ValueError(f"normals[{i}, {j}]: expected a non-zero {d}-vector")
    plain = (amax > 2 * ZERO_NORMAL) & (amax < 2.0**500)  # sqrt(x·x) ≥ max|x_i| > ZERO_NORMAL, x·x < 3·2**1000
    if plain.all():
        return N
    out = N.copy()
    with np.errstate(over="ignore", under="ignore"):
        for i, j in np.argwhere(~plain):
            x = N[i, j].ravel()
            length = math.sqrt(x.dot(x))  # what graspcli.contact.frames.unit computes
            if not (math.isfinite(length) and length > ZERO_NORMAL):
                out[i, j] = x / amax[i, j]  # largest component ±1: a length in [1, √d]
    return out


def _per_contact(v: ArrayLike, n: int, k: int, name: str) -> FloatArray:
    """``v`` as (n, k) values: a number, (n,) one per grasp, (k,) per contact, (n, 1), (1, k) or (n, k).

    A 1-D array of n values for n = k > 1 grasps and contacts could be either, and is refused
    unless its values are all equal (then both readings are the same).
    """
    arr = _floats(v, name)
    if arr.ndim == 1 and arr.shape[0] == n and n != k:
        arr = arr[:, None]  # one value per grasp
    elif arr.ndim == 1 and arr.shape[0] == n == k > 1 and not np.array_equal(arr, np.full(n, arr[0]), equal_nan=True):
        raise ValueError(f"{name}: a 1-D array of {n} values is ambiguous for n={n} grasps of k={k} contacts "
                         f"(one per grasp, or one per contact?); give a ({n}, 1) array for one value per grasp "
                         f"({name}=np.reshape(values, (-1, 1))), or a (1, {k}) or ({n}, {k}) array for one per contact")
    try:
        return np.broadcast_to(arr, (n, k)).astype(float)
    except ValueError:
        raise ValueError(f"{name}: expected a number, (n,), (k,), (n, 1), (1, k) or (n, k) values for n={n} grasps "
                         f"of k={k} contacts, got shape {arr.shape}") from None


def _within(arr: FloatArray, name: str, lo: float, hi: float, what: str, why: str = "") -> None:
    """ValueError naming the first element of ``arr`` outside [lo, hi] (NaN included): the spec's bounds, here too."""
    bad = ~((arr >= lo) & (arr <= hi))
    if np.any(bad):
        at = np.argwhere(bad)[0]
        where = f"{name}[{', '.join(str(int(i)) for i in at)}]" if arr.ndim else name
        raise ValueError(f"{where}: expected {what}{why}, got {float(arr[tuple(at)]):g}")


def _check_bounds(P: FloatArray, MU: FloatArray, MT: FloatArray, C: FloatArray, W: FloatArray,
                  model: str) -> None:
    """The spec's numeric bounds (:mod:`graspcli.tol`) on the array inputs, so that both paths refuse the same values."""
    from graspcli.contact.models import ContactModel
    from graspcli.tol import MAX_ABS_NUMBER, MAX_LENGTH, MAX_MU, MIN_MU, MIN_MU_TORSION

    _within(P, "positions", -MAX_LENGTH, MAX_LENGTH, f"coordinates within ±{MAX_LENGTH:g} m")
    _within(C, "center", -MAX_LENGTH, MAX_LENGTH, f"coordinates within ±{MAX_LENGTH:g} m")
    _within(W, "wrench", -MAX_ABS_NUMBER, MAX_ABS_NUMBER, f"finite components within ±{MAX_ABS_NUMBER:g}")
    kind = ContactModel(model)
    if kind.has_friction:
        _within(MU, "mu", MIN_MU, MAX_MU, f"a friction coefficient in [{MIN_MU:g}, {MAX_MU:g}]",
                " (below it the cone is numerically a ray: use model 'frictionless'; beyond it a half-space)")
    if kind.has_torsion:
        _within(MT, "mu_torsion", MIN_MU_TORSION, MAX_LENGTH,
                f"a torsional friction length in [{MIN_MU_TORSION:g}, {MAX_LENGTH:g}] m for model {kind.value!r}")


def _per_grasp(v: ArrayLike | None, n: int, size: int, name: str, default: float = 0.0) -> FloatArray:
    """``v`` as (n, size) values: (size,) for every grasp or (n, size); for size 1 a number or (n,) as well."""
    arr = np.full(size, default) if v is None else _floats(v, name)
    shape = arr.shape
    if size == 1 and arr.ndim == 1:
        arr = arr[:, None]  # (n,): one number per grasp
    try:
        return np.broadcast_to(arr, (n, size)).astype(float)
    except ValueError:
        forms = "a number or (n,) values" if size == 1 else f"({size},) or (n, {size})"
        raise ValueError(f"{name}: expected {forms} for n={n} grasps, got shape {shape}") from None


def wrench_systems(positions: ArrayLike, normals: ArrayLike, mu: ArrayLike = 0.5, *, model: str = "point",
                   mu_torsion: ArrayLike = 0.0, center: ArrayLike | None = None,
                   torque_length: ArrayLike | None = None, wrench: ArrayLike | None = None) -> list:
    """The :class:`~graspcli.wrench.WrenchSystem` of each grasp of a stack (the other functions' common input).

    Parameters
    ----------
    positions : (n, k, d) float
        Contact points in the object frame [m], d = 3 (or 2 for planar grasps); (k, d) for one grasp.
    normals : (n, k, d) float
        Normals pointing into the object [-]; normalised here, whatever their (finite, non-zero) length:
        a zero vector is an error.
    mu : float, (n,), (k,), (n, 1), (1, k) or (n, k)
        Coulomb friction coefficients [-]: one number, one per grasp (``(n,)`` or ``(n, 1)``), one per
        contact of every grasp (``(k,)`` or ``(1, k)``), or each contact's. When n = k > 1 a 1-D array of n
        values could be either and is refused (unless its values are all equal): give ``(n, 1)`` or ``(1, k)``.
    model : str
        Contact model of every contact: ``frictionless``, ``point``, ``soft``, ``soft-linear``
        (or a name of the literature: ``hard finger``, ``SFC``, ...).
    mu_torsion : float, (n,), (k,), (n, 1), (1, k) or (n, k)
        Torsional friction coefficients [m] (soft models); the forms of ``mu``.
    center : (d,) or (n, d) float, optional
        Torque reference point (the centre of mass) [m]; default the origin.
    torque_length : float or (n,), optional
        λ [m], which turns torques into forces in the quality metrics; default the largest
        distance from the reference point to a contact (a spec's default is to the surface).
    wrench : (p,) or (n, p) float, optional
        External wrench on the object about the reference point [N, N·m], p = 6 (planar 3);
        the contacts must supply −wrench. Default zero.

    Returns
    -------
    list of WrenchSystem, length n

    Raises
    ------
    TypeError
        An input that is not real numbers: a string (``"0.5"`` is not parsed), a bool, None, a complex
        number (its imaginary part is not dropped), named with its index where it is one element.
    ValueError
        A shape that does not fit (an ambiguous one included), a number that is not finite, a zero normal,
        an unknown ``model``, or a value a spec refuses too, named by its index: more than 1024 contacts,
        a coordinate beyond ±1e6 m, ``mu`` outside [1e-6, 100], a soft model's ``mu_torsion`` outside
        [1e-9, 1e6] m, a wrench component beyond ±1e12, a ``torque_length`` that is not in (0, 1e6] m
        (the bounds of :mod:`graspcli.tol`).
    """
    from graspcli.contact.models import Contact
    from graspcli.spec.schema import ModelName
    from graspcli.wrench import WrenchSystem

    P, N = _stack(positions, "positions"), _stack(normals, "normals")
    if P.shape != N.shape:
        raise ValueError(f"normals: expected the shape of positions {P.shape}, got {N.shape}")
    n, k, d = P.shape
    p = 3 if d == 2 else 6
    N = _directions(N)
    canonical = _model_name(model, ModelName)
    MU = _per_contact(mu, n, k, "mu")
    MT = _per_contact(mu_torsion, n, k, "mu_torsion")
    C = _per_grasp(center, n, d, "center")
    W = _per_grasp(wrench, n, p, "wrench")
    _check_bounds(P, MU, MT, C, W, canonical)
    if torque_length is None:
        L = np.max(np.linalg.norm(P - C[:, None, :], axis=2), axis=1)
    else:
        from graspcli.tol import MAX_LENGTH

        L = _per_grasp(torque_length, n, 1, "torque_length")[:, 0]
        _within(L, "torque_length", np.nextafter(0.0, 1.0), MAX_LENGTH, f"a positive length of at most {MAX_LENGTH:g} m")
    out = []
    for g in range(n):
        contacts = tuple(Contact(P[g, j], N[g, j], canonical, float(MU[g, j]), float(MT[g, j])) for j in range(k))
        out.append(WrenchSystem(contacts, W[g], C[g], float(L[g]) if L[g] > 0 else 1.0))
    return out


def _model_name(model: str, annotated: Any) -> str:
    """The canonical contact model of ``model`` (the spec's rule: aliases, any case), or ValueError."""
    from pydantic import TypeAdapter, ValidationError

    try:
        return TypeAdapter(annotated).validate_python(model)
    except ValidationError as exc:
        error = exc.errors()[0]
        cause = error.get("ctx", {}).get("error")  # the validator's own message, without pydantic's "Value error, "
        raise ValueError(f"model: {cause if cause is not None else error['msg']}") from None


def _whole(value: Any, name: str, low: int, high: int, what: str) -> int:
    """``value`` as an int in [low, high], by the spec's rule for whole numbers (``analysis.cone_edges``).

    An int (numpy integers too) or a float that is whole (``4.0``); not a bool, a string or anything else.

    Raises
    ------
    TypeError
        ``value`` is not a number (a bool, a string, None, ...).
    ValueError
        A float that is not whole, or a number outside [low, high].
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer, float, np.floating)):
        raise TypeError(f"{name}: expected a whole number (an int), got {_what(value)}")
    if isinstance(value, (float, np.floating)):
        f = float(value)
        if not f.is_integer():
            raise ValueError(f"{name}: expected a whole number, got {f!r}")
        value = f
    i = int(value)
    if i < low:
        raise ValueError(f"{name}: expected at least {low}, got {i}")
    if i > high:
        raise ValueError(f"{name}: expected at most {high} {what}, got {i}")
    return i


def _objective(objective: Any) -> str:
    """The force core's name of ``objective`` (an alias resolved), or ValueError naming the objectives."""
    from graspcli.forces.program import OBJECTIVES
    from graspcli.spec.objectives import OBJECTIVE_ALIASES

    if isinstance(objective, str) and OBJECTIVE_ALIASES.get(objective, objective) in OBJECTIVES:
        return OBJECTIVE_ALIASES.get(objective, objective)
    names = [*OBJECTIVES, *OBJECTIVE_ALIASES]
    near = difflib.get_close_matches(objective, names, n=1) if isinstance(objective, str) else []
    hint = f" (did you mean {near[0]!r}?)" if near else ""
    raise ValueError(f"objective: expected one of {', '.join(map(repr, OBJECTIVES))} (or an alias: "
                     f"{', '.join(map(repr, OBJECTIVE_ALIASES))}), got {reprlib.repr(objective)}{hint}")


@dataclass(frozen=True)
class ClosureBatch:
    """Force closure of a stack of n grasps, decided on the exact cones, with the evidence.

    Every array here and in ``results`` is read-only (``arr.copy()`` is a changeable one).

    Attributes
    ----------
    force_closure : (n,) bool
    margin : (n,) float
        ``closure_margin`` ∈ [0, 1], dimensionless; 0 when not force closure.
    verified : (n,) bool
        Each verdict's certificate passed its independent check.
    results : tuple of ClosureResult
        Per grasp: the internal force or separating wrench, rank, singular values.
    """

    force_closure: np.ndarray
    margin: np.ndarray
    verified: np.ndarray
    results: tuple


def force_closure(positions: ArrayLike, normals: ArrayLike, mu: ArrayLike = 0.5, *, model: str = "point",
                  mu_torsion: ArrayLike = 0.0, center: ArrayLike | None = None,
                  torque_length: ArrayLike | None = None) -> ClosureBatch:
    """Whether each of n grasps is force closure (MLS §5.3), on the exact friction cones.

    Parameters
    ----------
    positions, normals : (n, k, 3) or (n, k, 2) float
        Contact points [m] and inward normals [-] in the object frame.
    mu, model, mu_torsion, center, torque_length
        As in :func:`wrench_systems`.

    Returns
    -------
    ClosureBatch
        ``force_closure`` (n,) bool, ``margin`` (n,) float and each verdict's certificate.

    Examples
    --------
    >>> import numpy as np, graspcli
    >>> p = np.array([[[0.05, 0, 0], [-0.05, 0, 0]]])          # one grasp, two contacts
    >>> n = -p / np.linalg.norm(p, axis=2, keepdims=True)
    >>> graspcli.force_closure(p, n, 0.5, model="soft", mu_torsion=0.01).force_closure
    array([ True])
    """
    from graspcli.closure.stack import force_closure_stack

    systems = wrench_systems(positions, normals, mu, model=model, mu_torsion=mu_torsion, center=center,
                             torque_length=torque_length)
    results = tuple(dataclasses.replace(r, **{a: _frozen_array(getattr(r, a)) for a in _RESULT_ARRAYS})
                    for r in force_closure_stack(systems))
    return ClosureBatch(_frozen_array(np.array([r.force_closure for r in results], dtype=bool)),
                        _frozen_array(np.array([r.margin for r in results], dtype=float)),
                        _frozen_array(np.array([r.verified for r in results], dtype=bool)), results)


#: The arrays of a ClosureResult, handed out read-only.
_RESULT_ARRAYS = ("singular_values", "internal_force", "separating_wrench")


def epsilon(positions: ArrayLike, normals: ArrayLike, mu: ArrayLike = 0.5, *, model: str = "point",
            mu_torsion: ArrayLike = 0.0, center: ArrayLike | None = None, torque_length: ArrayLike | None = None,
            norm: str = "l1", cone_edges: int = 8) -> np.ndarray:
    """The Ferrari–Canny ε of each of n grasps [N per N]: ``epsilon_l1`` or ``epsilon_linf`` of a report.

    Torques are divided by ``torque_length`` λ; cones are linearised with ``cone_edges``
    edges whose tips lie on the true cone (soft contacts add the two pure-torsion
    primitives); 0 when the origin is not strictly inside the grasp wrench space.

    Parameters
    ----------
    positions, normals : (n, k, 3) or (n, k, 2) float
        Contact points [m] and inward normals [-] in the object frame.
    mu, model, mu_torsion, center, torque_length
        As in :func:`wrench_systems`.
    norm : ``"l1"`` or ``"linf"``
        Sum (L1) or max (L∞) of the contact forces bounded by one.
    cone_edges : int
        Edges per linearised cone: a whole number from 3 to 256, as a spec's ``analysis.cone_edges``
        (an int, a numpy integer or a whole float such as ``8.0``; not a bool or a string).

    Returns
    -------
    (n,) float

    Raises
    ------
    TypeError
        ``cone_edges`` is not a number (a string, a bool, None, ...); an input of :func:`wrench_systems`
        is not real numbers.
    ValueError
        ``norm`` is not ``"l1"`` or ``"linf"``; ``cone_edges`` is not whole or not in 3 … 256; as
        :func:`wrench_systems`.
    """
    from graspcli.quality import wrench_space

    from graspcli.tol import MAX_CONE_EDGES

    metrics = {"l1": wrench_space.epsilon_l1, "linf": wrench_space.epsilon_linf}
    metric = metrics.get(norm) if isinstance(norm, str) else None
    if metric is None:
        raise ValueError(f"norm: expected 'l1' or 'linf', got {reprlib.repr(norm)}")
    edges = _whole(cone_edges, "cone_edges", 3, MAX_CONE_EDGES, "edges per cone (as a spec's analysis.cone_edges)")
    systems = wrench_systems(positions, normals, mu, model=model, mu_torsion=mu_torsion, center=center,
                             torque_length=torque_length)
    return np.array([metric(s, edges) for s in systems], dtype=float)


@dataclass(frozen=True)
class ForceBatch:
    """Optimal contact forces of a stack of n grasps of k contacts.

    Every array is read-only (``arr.copy()`` is a changeable one), and so are the blocks' dicts and
    lists (``copy.deepcopy(block)`` is a plain copy).

    Attributes
    ----------
    status : (n,) str
        ``optimal``, ``infeasible`` or ``failed``.
    value : (n,) float
        The objective's value (NaN unless optimal); units as ``graspcli list objectives`` says.
    contact_forces : (n, k, d) float
        Each contact's force in the object frame [N] (NaN unless optimal).
    normal_forces : (n, k) float
        fn [N] (NaN unless optimal).
    residual : (n,) float
        ‖G x + w_ext‖ [N, N·m] (NaN unless optimal).
    blocks : tuple of dict
        Per grasp, the report's ``forces`` block (``x``, ``friction_use``, a Farkas certificate, ...).
    """

    status: np.ndarray
    value: np.ndarray
    contact_forces: np.ndarray
    normal_forces: np.ndarray
    residual: np.ndarray
    blocks: tuple


def solve_forces(positions: ArrayLike, normals: ArrayLike, mu: ArrayLike = 0.5, wrench: ArrayLike | None = None, *,
                 model: str = "point", mu_torsion: ArrayLike = 0.0, center: ArrayLike | None = None,
                 objective: str = "min_normal_sum", method: str | None = None,
                 max_normal_force: ArrayLike | None = None) -> ForceBatch:
    """Contact forces that balance ``wrench`` on each of n grasps at least cost (MLS Problem 3).

    Parameters
    ----------
    positions, normals : (n, k, 3) or (n, k, 2) float
        Contact points [m] and inward normals [-] in the object frame.
    mu : float, (n,), (k,), (n, 1), (1, k) or (n, k)
        Friction coefficients [-] (see :func:`wrench_systems`).
    wrench : (p,) or (n, p) float
        External wrench on the object about ``center`` [N, N·m] (gravity included: ``[0, 0, -m g, 0, 0, 0]``);
        the contacts supply −wrench.
    model, mu_torsion, center
        As in :func:`wrench_systems`.
    objective : str
        A force objective (``graspcli list objectives``; the aliases ``min_sum`` and ``min_max`` accepted).
    method : str, optional
        A force method that solves it (``graspcli list methods``); default the spec path's.
    max_normal_force : float, (n,), (k,), (n, 1), (1, k) or (n, k), optional
        Upper bound on each fn [N]; the forms of ``mu``.

    Returns
    -------
    ForceBatch

    Raises
    ------
    TypeError
        An input is not real numbers (see :func:`wrench_systems`).
    ValueError
        ``objective`` is not an objective's name (checked for an empty stack too); as :func:`wrench_systems`.
    SolverError
        ``method`` is unknown or does not solve ``objective`` (the message names the methods that do).
    """
    from graspcli.forces import build_force_program, forces_block, solve
    from graspcli.forces.methods import lookup, methods_for

    core = _objective(objective)
    systems = wrench_systems(positions, normals, mu, model=model, mu_torsion=mu_torsion, center=center, wrench=wrench)
    if method is not None:
        if not isinstance(method, str):
            raise SolverError(f"unknown force method {reprlib.repr(method)}; methods available for objective "
                              f"{core!r}: {', '.join(methods_for(core)) or 'none'}")
        lookup(method, core)
    n, k, d = _stack(positions, "positions").shape if not systems else (len(systems), systems[0].k,
                                                                         systems[0].contacts[0].position.shape[0])
    fmax = None if max_normal_force is None else _per_contact(max_normal_force, n, k, "max_normal_force")
    if fmax is not None:
        from graspcli.tol import MAX_ABS_NUMBER

        _within(fmax, "max_normal_force", np.nextafter(0.0, 1.0), MAX_ABS_NUMBER,
                f"a positive force of at most {MAX_ABS_NUMBER:g} N")
    if not systems:  # an empty stack: empty columns, as force_closure and epsilon give
        nothing = _frozen_array(np.empty(0))
        return ForceBatch(_frozen_array(np.array([], dtype=str)), nothing, _frozen_array(np.empty((0, k, d))),
                          _frozen_array(np.empty((0, k))), nothing, ())
    blocks = tuple(forces_block(s, solve(build_force_program(s, core, fn_max=None if fmax is None else fmax[g]), method))
                   for g, s in enumerate(systems))
    F = np.full((n, k, d), np.nan)
    FN = np.full((n, k), np.nan)
    for g, b in enumerate(blocks):
        if b["status"] == "optimal":
            F[g] = np.asarray(b["contact_forces"], dtype=float).reshape(k, d)
            FN[g] = b["normal_forces"]

    def column(key: str) -> np.ndarray:
        return _frozen_array(np.array([np.nan if b.get(key) is None else b[key] for b in blocks], dtype=float))

    return ForceBatch(_frozen_array(np.array([b["status"] for b in blocks])), column("value"), _frozen_array(F),
                      _frozen_array(FN), column("residual"), tuple(_read_only(b) for b in blocks))


__all__ = ["load_spec", "analyze", "optimize", "Report", "force_closure", "ClosureBatch", "epsilon",
           "solve_forces", "ForceBatch", "wrench_systems"]
