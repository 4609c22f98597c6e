"""pydantic's plugin loader without its imports while plugins are off: start-up of a command-line process.

pydantic builds every validator through its plugin layer, which imports
``pydantic.plugin._loader``. That module imports ``importlib.metadata`` at
its top, for the scan of the installed distributions' entry points, and
``importlib.metadata`` imports the ``email`` package: about 30 ms of CPU in
every process that validates a spec (a tenth of ``graspcli validate``), paid
even when the scan never runs. The command line turns plugins off
(``PYDANTIC_DISABLE_PLUGINS=__all__``, unless the user set the variable), and
then pydantic's ``get_plugins`` returns no plugins without reading anything.

:func:`install` puts a module of that name in place whose ``get_plugins``
does the same: no plugins while the environment turns all of them off (the
values pydantic tests, read at each call, as pydantic reads them), and
pydantic's own loader otherwise, loaded then from its file, under its name,
in place of this one. Any other name asked of the module is the real
loader's too. So what pydantic does is unchanged; only the import is
skipped when nothing would use it. It runs only in the command line's own
processes (:func:`graspcli.cli.app.main`): importing graspcli from Python
leaves pydantic as it is.
"""
from __future__ import annotations

import importlib.machinery
import importlib.util
import os
import sys
import types
from typing import Any

#: The module replaced, and the environment variable and values with which pydantic loads no plugin at all.
MODULE = "pydantic.plugin._loader"
VARIABLE = "PYDANTIC_DISABLE_PLUGINS"
ALL_OFF = ("__all__", "1", "true")


def install() -> bool:
    """Put the lean loader in place unless pydantic's own is imported already; True if it did."""
    if MODULE in sys.modules:
        return False
    lean = types.ModuleType(MODULE, __doc__)
    lean.get_plugins = get_plugins
    lean.__getattr__ = _real_attribute
    sys.modules[MODULE] = lean
    return True


def get_plugins() -> Any:
    """pydantic's ``get_plugins``: none while every plugin is off, else what pydantic's own loader finds."""
    if os.getenv(VARIABLE) in ALL_OFF:
        return ()
    return real_loader().get_plugins()


def _real_attribute(name: str) -> Any:
    if name.startswith("__"):  # the import system's probes (``__path__``, ``__file__``, ...): not the real module's
        raise AttributeError(name)
    return getattr(real_loader(), name)


def real_loader() -> types.ModuleType:
    """pydantic's own ``pydantic.plugin._loader``, imported from its file if the lean one is in its place."""
    module = sys.modules.get(MODULE)
    if module is not None and module.get_plugins is not get_plugins:
        return module
    import pydantic.plugin

    spec = importlib.machinery.PathFinder.find_spec(MODULE, pydantic.plugin.__path__)
    if spec is None or spec.loader is None:  # pragma: no cover - pydantic without the module: nothing to defer
        raise ImportError(f"no module named {MODULE!r}", name=MODULE)
    module = importlib.util.module_from_spec(spec)
    sys.modules[MODULE] = module
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[MODULE]
        raise
    pydantic.plugin._loader = module  # what the import system binds on the package after a child's import
    return module


__all__ = ["ALL_OFF", "MODULE", "VARIABLE", "get_plugins", "install", "real_loader"]
