"""The solver kernels: ahead-of-time machine code when it is built, else numba's ``njit`` with a disk cache.

A kernel module decorates its functions with :func:`njit` from here; each
becomes a :class:`Kernel`, which numba is not imported for. Called from
Python, a kernel runs

- the ahead-of-time module's export for its argument types, when ``graspcli
  warmup`` has built that module for this tree, this Python, numpy and numba,
  and this CPU (:mod:`graspcli.batch.aot`: numba's own compiler, the kernel's
  own options, the host CPU, so the machine code is numba's JIT's). Loading it
  costs a millisecond and imports neither numba nor LLVM, which is most of a
  small run's start-up otherwise;
- else numba's dispatcher, made for a module's kernels on the first such call.
  numba resolves a kernel's callees through its function's globals when it
  compiles it, and wants dispatchers there, so the dispatchers compile a copy
  of the function over a copy of its module's globals in which kernels are
  dispatchers; the module's own names stay kernels, so that Python callers
  keep the ahead-of-time exports (:func:`_make_dispatchers`).

numba stamps a cached kernel with a hash of the one file that defines it.
A kernel also bakes in, at compile time, the global constants it reads (the
tolerances of :mod:`graspcli.tol`, the status codes) and the machine code of
the kernels it calls or inlines from other modules. Editing any of those, or
upgrading graspcli over an install whose ``__pycache__`` survives (pip
leaves numba's cache files in place: they are in no wheel's record), would
then load the old machine code: old tolerances, old arithmetic, silently.
So the cache locators registered here (numba's own three, in numba's order)
stamp a file of this package with the pair (numba's own stamp,
:func:`family_stamp`), a hash of every file in :data:`KERNEL_SOURCES`. A
change to any of them recompiles every kernel once, and names another
ahead-of-time module (:func:`aot_key`), which ``graspcli warmup`` builds;
functions outside this package are left to numba's locators.
:data:`KERNEL_SOURCES` is held closed by a test: every module that compiles
kernels, and every graspcli module one of them imports from, is in it.
"""
from __future__ import annotations

import hashlib
import importlib.machinery
import importlib.util
import json
import os
import platform
import sys
import threading
from pathlib import Path

import numpy as np

_PACKAGE = Path(__file__).resolve().parent

#: Environment variable: ``0`` runs every kernel through numba, even where an ahead-of-time module is built.
AOT_ENV = "GRASPCLI_AOT"

#: The builder of the ahead-of-time modules, relative to the package: its text is part of :func:`aot_key`.
AOT_BUILDER = "batch/aot.py"

#: Every module whose text can change a kernel's machine code, relative to the package: the modules that
#: compile kernels and the graspcli modules they import from (tolerances, status codes, constants).
KERNEL_SOURCES = (
    "forces/lmi/__init__.py",
    "forces/lmi/barrier.py",
    "forces/lmi/lane_barrier.py",
    "forces/lmi/lane_newton.py",
    "forces/lmi/lane_qr.py",
    "forces/lmi/linalg.py",
    "forces/lmi/newton.py",
    "forces/lmi/status.py",
    "forces/program.py",
    "forces/solvers/__init__.py",
    "forces/solvers/batched.py",
    "forces/solvers/dikin.py",
    "forces/solvers/gradient_flow.py",
    "forces/solvers/newton.py",
    "kernel_cache.py",
    "quality/hull_kernel.py",
    "tol.py",
)

_stamp: str | None = None


def family_stamp(paths=None) -> str:
    """The sha256 (hex) of the files ``paths`` (default: :data:`KERNEL_SOURCES`), names and bytes, in order.

    A missing file hashes as its name alone, so that a stamp is always defined (a trimmed tree, a test's copy).
    """
    global _stamp
    if paths is None and _stamp is not None:
        return _stamp
    digest = hashlib.sha256()
    for rel in KERNEL_SOURCES if paths is None else paths:
        path = _PACKAGE / rel
        digest.update(str(rel).encode() + b"\0")
        try:
            digest.update(path.read_bytes())
        except OSError:
            digest.update(b"<missing>")
        digest.update(b"\0")
    if paths is None:
        _stamp = digest.hexdigest()
    return digest.hexdigest()


def _ours(py_file: str) -> bool:
    try:
        return Path(py_file).resolve().is_relative_to(_PACKAGE)
    except (OSError, ValueError):
        return False


def _stamped_locators():
    """numba's three source-file locators, each with this package's files also stamped by the family."""
    from numba.core import caching

    class _FamilyStamp:
        def get_source_stamp(self):
            return (super().get_source_stamp(), family_stamp())

        @classmethod
        def from_function(cls, py_func, py_file):
            if not _ours(py_file):
                return None
            return super().from_function(py_func, py_file)

    impl = getattr(caching, "CacheImpl", None) or getattr(caching, "_CacheImpl")
    if any(getattr(cls, "graspcli_family", False) for cls in impl._locator_classes):
        return
    ours = []
    # numba >= 0.61 names them without the leading underscore
    for name in ("UserProvidedCacheLocator", "InTreeCacheLocator", "UserWideCacheLocator"):
        base = getattr(caching, name, None) or getattr(caching, "_" + name)
        ours.append(type(f"Graspcli{base.__name__.lstrip('_')}", (_FamilyStamp, base), {"graspcli_family": True}))
    impl._locator_classes[:0] = ours


# ---------------------------------------------------------------------------------------------------- kernels

_KERNELS: list[Kernel] = []
_lock = threading.RLock()  # a Dask worker's threads may call their first kernels at once
_jit_globals: dict[str, dict] = {}  # kernel module -> the globals its kernels compile with (kernels as dispatchers)
_recorded: dict[str, dict[str, tuple]] | None = None  # qualname -> {type key: numba argument types}, while recording


def njit(*args, **options):
    """numba's ``njit`` (same options), for a kernel that may run from the ahead-of-time module instead."""
    if args and callable(args[0]) and len(args) == 1 and not options:
        return Kernel(args[0], {})
    if args:
        raise TypeError("njit here takes the function, or keyword options only")
    return lambda py_func: Kernel(py_func, options)


class Kernel:
    """A numba kernel before numba: the Python function, numba's options, and where its machine code comes from.

    Attributes other than these (``signatures``, ``stats``, ``overloads``,
    ...) are the numba dispatcher's, made on first use.
    """

    def __init__(self, py_func, options: dict) -> None:
        self.py_func = py_func
        self.options = dict(options)
        self.qualname = f"{py_func.__module__}.{py_func.__qualname__}"
        self.__name__, self.__qualname__ = py_func.__name__, py_func.__qualname__
        self.__module__, self.__doc__, self.__wrapped__ = py_func.__module__, py_func.__doc__, py_func
        self._dispatcher = None
        self._exports: dict | None = None
        _KERNELS.append(self)

    def __repr__(self) -> str:
        return f"<graspcli kernel {self.qualname}>"

    def __call__(self, *args):
        exports = self._exports
        if exports is None:
            exports = self._exports = aot_exports(self.qualname)
        if exports:
            fn = exports.get(type_key(args))
            if fn is not None:
                return fn(*args)
        dispatcher = self._dispatcher
        if dispatcher is None:
            dispatcher = self.dispatcher
        if _recorded is not None:
            _record(self, dispatcher, args)
        return dispatcher(*args)

    @property
    def dispatcher(self):
        """numba's dispatcher of this kernel (imports numba)."""
        if self._dispatcher is None:
            with _lock:
                _make_dispatchers(self.py_func.__module__)
        return self._dispatcher

    def __getattr__(self, name: str):
        if name.startswith("__") or name in ("_dispatcher", "_exports", "py_func"):
            raise AttributeError(name)
        return getattr(self.dispatcher, name)


def _make_dispatchers(module_name: str) -> None:
    """numba dispatchers for the kernels of one module, compiling against a copy of its globals.

    numba resolves a kernel's callees through the globals of its function when
    it compiles it, and wants dispatchers there; the module's own names stay
    :class:`Kernel` objects, so that Python callers keep the ahead-of-time
    exports. The copy is registered before its kernels are replaced, so that
    kernels of two modules that call each other end.
    """
    import types

    import numba

    if module_name in _jit_globals:
        return
    _stamped_locators()
    module = sys.modules[module_name]
    names = _jit_globals[module_name] = dict(vars(module))
    for k in _KERNELS:
        if k.py_func.__module__ == module_name and k._dispatcher is None:
            f = k.py_func
            twin = types.FunctionType(f.__code__, names, f.__name__, f.__defaults__, f.__closure__)
            twin.__qualname__, twin.__doc__, twin.__kwdefaults__ = f.__qualname__, f.__doc__, f.__kwdefaults__
            k._dispatcher = numba.njit(**k.options)(twin)
    for attr, value in list(names.items()):
        if isinstance(value, Kernel):
            names[attr] = value.dispatcher


def kernels() -> tuple[Kernel, ...]:
    """Every kernel defined so far, in the order their modules defined them."""
    return tuple(_KERNELS)


# ------------------------------------------------------------------------------------ argument types

_INT64 = (-(2 ** 63), 2 ** 63)


def _arg_key(v) -> str | None:
    t = type(v)
    if t is np.ndarray:
        d = v.dtype
        if d.fields is not None or d.kind not in "biufc":
            return None
        f = v.flags
        layout = "C" if f.c_contiguous else "F" if f.f_contiguous else "A"
        return f"{d.str}{v.ndim}{layout}{'w' if f.writeable else 'r'}{'a' if f.aligned else 'u'}"
    if t is float:
        return "f"
    if t is bool:
        return "b"
    if t is int:
        return "i" if _INT64[0] <= v < _INT64[1] else None
    if t is tuple:
        parts = [_arg_key(x) for x in v]
        return None if None in parts else "(" + ",".join(parts) + ")"
    if isinstance(v, np.generic) and v.dtype.kind in "biufc":
        return "s" + v.dtype.str
    return None


def type_key(args: tuple) -> str | None:
    """A string that tells apart every two argument tuples numba would type differently; None: not keyed.

    Arrays by dtype, rank, layout, writability and alignment (every field of
    numba's array type), scalars by type, tuples element by element. It may
    tell apart what numba types alike (a Python float and a numpy float64):
    that only misses an export.
    """
    parts = [_arg_key(a) for a in args]
    return None if None in parts else ";".join(parts)


def _record(kernel: Kernel, dispatcher, args) -> None:
    key = type_key(args)
    if key is None:
        return
    slot = _recorded.setdefault(kernel.qualname, {})
    if key not in slot:
        slot[key] = tuple(dispatcher.typeof_pyval(a) for a in args)


class recording:
    """A context in which numba calls note each kernel's argument types (the ahead-of-time module's exports)."""

    def __enter__(self) -> dict[str, dict[str, tuple]]:
        global _recorded
        self._previous = _recorded
        _recorded = {} if _recorded is None else _recorded
        return _recorded

    def __exit__(self, *exc) -> None:
        global _recorded
        _recorded = self._previous


# ------------------------------------------------------------------------------- ahead-of-time module

_aot: dict[str, dict[str, object]] | None = None  # qualname -> {type key: export}, loaded once


def _cpu() -> str:
    """This CPU's model and features, as the OS tells them (the module is built for the host CPU)."""
    try:
        lines = Path("/proc/cpuinfo").read_text(errors="replace").splitlines()
    except OSError:
        return f"{platform.machine()}|{platform.processor()}"
    keep = {}
    for line in lines:
        name, _, value = line.partition(":")
        name = name.strip()
        if name in ("model name", "flags", "Features", "CPU part", "CPU implementer") and name not in keep:
            keep[name] = value.strip()
    return f"{platform.machine()}|" + "|".join(f"{k}={keep[k]}" for k in sorted(keep))


def cpu_tag() -> str:
    """A short hash of :func:`_cpu`: which machine kind built a module (a build keeps other kinds' modules)."""
    return hashlib.sha256(_cpu().encode()).hexdigest()[:12]


def _numba_release() -> bytes:
    """numba's version file, read without importing numba (a numba upgrade builds another module)."""
    try:
        spec = importlib.util.find_spec("numba")
        folders = list(spec.submodule_search_locations or ()) if spec is not None else []
        return Path(folders[0], "_version.py").read_bytes() if folders else b"<no numba>"
    except (OSError, ImportError, ValueError):
        return b"<no numba version>"


def aot_key() -> str:
    """The ahead-of-time module this process may load: kernel sources, builder, Python, numpy, numba, CPU (hex)."""
    digest = hashlib.sha256()
    digest.update(family_stamp().encode())
    try:
        digest.update((_PACKAGE / AOT_BUILDER).read_bytes())
    except OSError:
        digest.update(b"<no builder>")
    digest.update(_numba_release())
    digest.update(f"|{sys.version}|{sys.implementation.cache_tag}|{np.__version__}|{_cpu()}".encode())
    return digest.hexdigest()[:20]


def aot_dir() -> Path:
    """Where the ahead-of-time modules are: numba's cache folder when NUMBA_CACHE_DIR is set, else the package's."""
    override = os.environ.get("NUMBA_CACHE_DIR")
    return Path(override) if override else _PACKAGE / "__pycache__"


def aot_name(key: str | None = None) -> str:
    """The module name (and file stem) of the ahead-of-time module for ``key`` (default: this process's)."""
    return f"graspcli_kernels_{key or aot_key()}"


def aot_manifest(key: str | None = None) -> Path:
    """The manifest of the ahead-of-time module: its exports by kernel and type key. Written last by a build."""
    return aot_dir() / f"{aot_name(key)}.json"


def aot_module_path(key: str | None = None) -> Path:
    """The extension module file of the ahead-of-time module for ``key`` (default: this process's)."""
    return aot_dir() / (aot_name(key) + importlib.machinery.EXTENSION_SUFFIXES[0])


def aot_exports(qualname: str) -> dict:
    """The ahead-of-time exports of one kernel by type key ({} when none is built or GRASPCLI_AOT=0)."""
    global _aot
    if _aot is None:
        with _lock:
            if _aot is None:
                _aot = _load_aot()
    return _aot.get(qualname, {})


def _load_aot() -> dict[str, dict[str, object]]:
    if os.environ.get(AOT_ENV) == "0":
        return {}
    key = aot_key()
    try:
        manifest = json.loads(aot_manifest(key).read_text())
        if manifest.get("key") != key:
            return {}
        path = aot_module_path(key)
        loader = importlib.machinery.ExtensionFileLoader(aot_name(key), str(path))
        spec = importlib.util.spec_from_file_location(aot_name(key), path, loader=loader)
        module = importlib.util.module_from_spec(spec)
        blas = sys.modules.get("graspcli.blas_alone")
        if blas is not None and blas.installed():  # the command line: BLAS without scipy.linalg, as for numba
            blas.load()
        loader.exec_module(module)
        sys.modules[aot_name(key)] = module  # seen where the modules a run loaded are listed
        return {qualname: {k: getattr(module, export) for k, export in by_key.items()}
                for qualname, by_key in manifest["exports"].items()}
    except Exception:  # noqa: BLE001 - no module, a torn one, a foreign one: numba compiles or loads its cache
        return {}


class jit_only:
    """A context in which every kernel runs through numba, ahead-of-time module or not (the warm-up's workload)."""

    def __enter__(self) -> jit_only:
        global _aot
        self._previous = _aot
        _aot = {}
        for k in _KERNELS:
            k._exports = None
        return self

    def __exit__(self, *exc) -> None:
        global _aot
        _aot = self._previous
        for k in _KERNELS:
            k._exports = None


def reset_aot() -> None:
    """Forget the loaded ahead-of-time exports (a build just wrote a module, or a test changed the setting)."""
    global _aot
    _aot = None
    for k in _KERNELS:
        k._exports = None


__all__ = ["AOT_ENV", "KERNEL_SOURCES", "Kernel", "aot_dir", "aot_exports", "aot_key", "aot_manifest",
           "aot_module_path", "aot_name", "cpu_tag", "family_stamp", "jit_only", "kernels", "njit", "recording", "reset_aot", "type_key"]
