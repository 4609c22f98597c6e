"""graspcli: statics of robotic grasping, legged stances and cable robots.

The package is layered: a pure numerical core (:mod:`graspcli.contact`,
:mod:`graspcli.wrench`, :mod:`graspcli.closure`, :mod:`graspcli.quality`,
:mod:`graspcli.forces`, :mod:`graspcli.geometry`), the systems that map spec
records onto it and return a ``SystemResult`` (:mod:`graspcli.systems`), spec
and report I/O (:mod:`graspcli.spec`, :mod:`graspcli.report`), the per-spec
path from file to written outputs (:mod:`graspcli.pipeline`), scheduling of
many specs (:mod:`graspcli.batch`) and a thin typer CLI (:mod:`graspcli.cli`).
Importing the package itself is cheap: it imports no subpackage.
"""

__version__ = "0.1.0"

REPORT_FORMAT = "graspcli-report/1"

__all__ = ["__version__", "REPORT_FORMAT"]
