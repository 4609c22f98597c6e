"""graspcli: statics of robotic grasping, legged stances and cable robots.

The Python API (:mod:`graspcli.api`), importable from here::

    import graspcli
    report = graspcli.analyze("specs/cube-four-point.yaml")    # the mapping NAME.report.json holds
    report.grasps[0]["quality"]["epsilon_l1"]
    graspcli.epsilon(positions, normals, mu=0.5)               # (n,) ε of n grasps at once

- ``load_spec(path_or_mapping)``, ``analyze(spec)``, ``optimize(spec)`` → :class:`~graspcli.api.Report`;
- ``force_closure(positions, normals, mu, ...)``, ``epsilon(...)``, ``solve_forces(...)`` on stacked
  ``(n, k, 3)`` positions and normals.

The package is layered: a pure numerical core (:mod:`graspcli.contact`,
:mod:`graspcli.wrench`, :mod:`graspcli.closure`, :mod:`graspcli.quality`,
:mod:`graspcli.forces`, :mod:`graspcli.geometry`), the systems that map spec
records onto it and return a ``SystemResult`` (:mod:`graspcli.systems`), spec
and report I/O (:mod:`graspcli.spec`, :mod:`graspcli.report`), the per-spec
path from file to written outputs (:mod:`graspcli.pipeline`), scheduling of
many specs (:mod:`graspcli.batch`) and a thin typer CLI (:mod:`graspcli.cli`).
Importing the package itself is cheap: the API's names are imported on first
use (PEP 562), so ``graspcli --help`` imports no numpy.

The API follows semantic versioning from release 0.2.0 on (CHANGELOG.md): the names
in ``__all__``, their parameters and the report keys of the contract change
incompatibly only with a new major version.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

REPORT_FORMAT = "graspcli-report/1"

#: the API's names, each from :mod:`graspcli.api` on first use
_API = ("load_spec", "analyze", "optimize", "Report", "force_closure", "ClosureBatch", "epsilon", "solve_forces",
        "ForceBatch", "wrench_systems")

__all__ = ["__version__", "REPORT_FORMAT", *_API]

if TYPE_CHECKING:  # for type checkers and editors; at run time __getattr__ imports them
    from graspcli.api import (ClosureBatch, ForceBatch, Report, analyze, epsilon, force_closure, load_spec, optimize,
                              solve_forces, wrench_systems)


def __getattr__(name: str) -> Any:
    if name in _API:
        from graspcli import api

        value = getattr(api, name)
        globals()[name] = value  # once: the next lookup does not come here
        return value
    raise AttributeError(f"module 'graspcli' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_API))
