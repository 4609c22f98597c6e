"""numba's ``njit`` with a disk cache that goes stale when any kernel source does.

numba stamps a cached kernel with a hash of the one file that defines it.
A kernel also bakes in, at compile time, the global constants it reads (the
tolerances of :mod:`graspcli.tol`, the status codes) and the machine code of
the kernels it calls or inlines from other modules. Editing any of those, or
upgrading graspcli over an install whose ``__pycache__`` survives (pip
leaves numba's cache files in place: they are in no wheel's record), would
then load the old machine code: old tolerances, old arithmetic, silently.

Importing ``njit`` from here instead of from numba registers cache locators
(numba's own three, in numba's order) whose stamp for a file of this package
is the pair (numba's own stamp, :func:`family_stamp`), a hash of every file in
:data:`KERNEL_SOURCES`. A change to any of them recompiles every kernel once;
functions outside this package are left to numba's locators.
:data:`KERNEL_SOURCES` is held closed by a test: every module that compiles
kernels, and every graspcli module one of them imports from, is in it.
"""
from __future__ import annotations

import hashlib
from pathlib import Path

from numba import njit
from numba.core import caching

_PACKAGE = Path(__file__).resolve().parent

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


class _FamilyStamp:
    """Mixed in before one of numba's source-file locators: this package's files also carry the family stamp."""

    def get_source_stamp(self):
        return (super().get_source_stamp(), family_stamp())

    @classmethod
    def from_function(cls, py_func, py_file):
        if not _ours(py_file):
            return None
        return super().from_function(py_func, py_file)


def _locator_names():
    # numba >= 0.61 names them without the leading underscore
    for name in ("UserProvidedCacheLocator", "InTreeCacheLocator", "UserWideCacheLocator"):
        yield getattr(caching, name, None) or getattr(caching, "_" + name)


def _install() -> None:
    impl = getattr(caching, "CacheImpl", None) or getattr(caching, "_CacheImpl")
    if any(issubclass(cls, _FamilyStamp) for cls in impl._locator_classes):
        return
    ours = [type(f"Graspcli{base.__name__.lstrip('_')}", (_FamilyStamp, base), {}) for base in _locator_names()]
    impl._locator_classes[:0] = ours


_install()

__all__ = ["KERNEL_SOURCES", "family_stamp", "njit"]
