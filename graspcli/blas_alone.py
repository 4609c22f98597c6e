"""SciPy's BLAS for the kernels without ``scipy.linalg``'s package: start-up of a command-line process.

The compiled kernels call BLAS (numba lowers ``@`` on vectors to ``ddot``
and ``dgemv``) through the function pointers of one extension module,
``scipy.linalg.cython_blas``. numba checks that it is there when its target
context first loads, by importing it; that import runs
``scipy/linalg/__init__.py`` first, which loads all of ``scipy.linalg`` and,
through SciPy's array-API layer, ``numpy.f2py`` and ``numpy.testing``: about
0.15 s of CPU in every process that loads a kernel (about a tenth of ``graspcli
analyze`` of a primitive spec), for a package none of the kernels use.

:func:`load` loads that one extension, from the file the import would load,
under its own name, so numba's import finds it and goes no further. The
package ``scipy.linalg`` is then imported as usual by whatever needs it
(``scipy.spatial``, a hand's QR), and it works as usual: ``from scipy.linalg
import cython_blas`` and Cython's imports of the module find this same
module. Only the attribute ``scipy.linalg.cython_blas`` stays unbound, since
a package binds a child as its attribute only when it imports the child
itself; neither graspcli nor numba reads it. That is why this runs only in
the command line's own processes (:func:`install`, from
:func:`graspcli.cli.app.main`), where no user code runs: importing graspcli
from Python leaves SciPy's import as it is. It acts when numba is first
imported, so a command that loads no kernel (``validate``) pays nothing.
"""
from __future__ import annotations

import importlib.machinery
import importlib.util
import sys
from pathlib import Path

#: The one module the kernels need: numba resolves ``ddot``/``dgemv`` from its ``__pyx_capi__``.
MODULE = "scipy.linalg.cython_blas"



_installed = False


def install() -> None:
    """Run :func:`load` when this process first imports numba (now, if it has): the command line's entry point.

    The ahead-of-time kernels (:mod:`graspcli.kernel_cache`) call :func:`load`
    themselves when this was called (:func:`installed`), as they import no numba.
    """
    global _installed
    _installed = True
    if "numba" in sys.modules:
        load()
    elif not any(isinstance(finder, _BeforeNumba) for finder in sys.meta_path):
        sys.meta_path.insert(0, _BeforeNumba())


def installed() -> bool:
    """:func:`install` ran in this process."""
    return _installed


class _BeforeNumba:
    """A one-shot import hook: loads :data:`MODULE` alone, then lets numba import as usual."""

    def find_spec(self, fullname: str, path=None, target=None):
        if fullname == "numba":
            sys.meta_path.remove(self)
            load()
        return None  # the ordinary finders import numba

    def invalidate_caches(self) -> None:
        pass


def load() -> bool:
    """Load :data:`MODULE` alone unless it or ``scipy.linalg`` is imported already; True if it did.

    Any failure (no SciPy, another layout) leaves the import to numba, which then imports it the usual way:
    this only saves time, it never decides whether BLAS is there.
    """
    if MODULE in sys.modules or "scipy.linalg" in sys.modules:
        return False
    try:
        spec = importlib.util.find_spec("scipy")  # locates the package without running its __init__
        folders = list(spec.submodule_search_locations or ()) if spec is not None else []
        path = next((f for folder in folders for suffix in importlib.machinery.EXTENSION_SUFFIXES
                     if (f := Path(folder, "linalg", "cython_blas" + suffix)).is_file()), None)
        if path is None:
            return False
        loader = importlib.machinery.ExtensionFileLoader(MODULE, str(path))
        module_spec = importlib.util.spec_from_file_location(MODULE, path, loader=loader)
        module = importlib.util.module_from_spec(module_spec)
        loader.exec_module(module)
    except Exception:  # noqa: BLE001 - an optimisation: any failure falls back to the ordinary import
        return False
    sys.modules[MODULE] = module
    return True


__all__ = ["MODULE", "install", "installed", "load"]
