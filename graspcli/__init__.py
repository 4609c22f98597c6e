"""graspcli: statics of robotic grasping, legged stances and cable robots.

The package is layered: a pure numerical core (:mod:`graspcli.contact`,
:mod:`graspcli.wrench`, :mod:`graspcli.closure`, :mod:`graspcli.quality`,
:mod:`graspcli.forces`, :mod:`graspcli.geometry`), the systems that map specs
onto it (:mod:`graspcli.systems`), spec and report I/O (:mod:`graspcli.spec`,
:mod:`graspcli.report`), batch execution (:mod:`graspcli.batch`) and a thin
typer CLI (:mod:`graspcli.cli`). Importing the package is cheap: nothing heavy
is imported until it is used.
"""

__version__ = "0.1.0"

REPORT_FORMAT = "graspcli-report/1"

__all__ = ["__version__", "REPORT_FORMAT"]
