"""The force methods: one table of what each solves and how it is run.

A method either solves one program at a time (``solve``: the exact-cone
formulation, the generalized inverse, the closed form) or is a compiled
kernel that the stacked driver (:mod:`graspcli.forces.stacked`) runs over a
stack of reduced programs (``kernel``: the LMI methods and ``batched``). The
kernel modules are imported on first use, because numba compiles or loads
their machine code then; everything else is a plain import. An unknown name,
or an objective the method does not solve, is answered with the methods that
do solve the objective.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from importlib import import_module
from types import ModuleType

from graspcli.errors import SolverError
from graspcli.forces.program import ForceProgram
from graspcli.forces.solution import ForceSolution
from graspcli.forces.solvers import closed_form, exact_cone, generalized_inverse

#: The objectives of the LMI kernels (Newton, interior point, Dikin, gradient flow).
_LMI = ("analytic_center", "barrier")


@dataclass(frozen=True)
class Method:
    """One force method.

    Attributes
    ----------
    name : str
        What a spec's ``forces.method`` calls it.
    objectives : tuple of str
        The objectives it solves.
    solve : callable or None
        ``solve(program) -> ForceSolution`` of a one-program method.
    kernel : str or None
        Module of a stacked method's compiled kernel (exposing
        ``run(R, Y, todo, status, iters, info)``), imported on first use.
    """

    name: str
    objectives: tuple[str, ...]
    solve: Callable[[ForceProgram], ForceSolution] | None = None
    kernel: str | None = None

    @property
    def stacked(self) -> bool:
        """Solved by the stacked driver over many programs at once."""
        return self.kernel is not None

    def load_kernel(self) -> ModuleType:
        """The kernel module (numba compiles or loads it from its cache on first import)."""
        return import_module(self.kernel)


#: name → method, in the order the methods are listed to users.
METHODS: dict[str, Method] = {m.name: m for m in (
    Method("clarabel", exact_cone.OBJECTIVES, solve=exact_cone.solve),
    Method("newton", _LMI, kernel="graspcli.forces.solvers.newton"),
    Method("interior_point", _LMI, kernel="graspcli.forces.solvers.interior_point"),
    Method("dikin", _LMI, kernel="graspcli.forces.solvers.dikin"),
    Method("gradient_flow", _LMI, kernel="graspcli.forces.solvers.gradient_flow"),
    Method("batched", ("min_normal_sum", "min_norm") + _LMI, kernel="graspcli.forces.solvers.batched"),
    Method("generalized_inverse", ("internal_scaling",), solve=generalized_inverse.solve),
    Method("closed_form", ("closed_form",), solve=closed_form.solve),
)}

#: The method used when a spec names none, per objective.
DEFAULT_METHOD: dict[str, str] = {
    "min_normal_sum": "clarabel",
    "min_max_normal": "clarabel",
    "min_norm": "clarabel",
    "closed_form": "closed_form",
    "analytic_center": "newton",
    "barrier": "newton",
    "internal_scaling": "generalized_inverse",
}

#: The method of :func:`graspcli.forces.stacked.solve_batch` when none is named.
DEFAULT_STACKED = "batched"


def methods_for(objective: str, stacked: bool = False) -> list[str]:
    """Names of the methods (the stacked ones only, if ``stacked``) that solve ``objective``."""
    return [m.name for m in METHODS.values() if objective in m.objectives and (m.stacked or not stacked)]


def lookup(name: str, objective: str, stacked: bool = False) -> Method:
    """The method ``name`` for ``objective`` (a stacked one, if ``stacked``).

    Raises
    ------
    SolverError
        Unknown name, a one-program method where a stacked one is needed, or
        an objective the method does not solve; the message lists the
        methods that do solve ``objective``.
    """
    entry = METHODS.get(name)
    which = "stacked methods" if stacked else "methods"
    able = f"{which} available for objective {objective!r}: {', '.join(methods_for(objective, stacked)) or 'none'}"
    if entry is None:
        raise SolverError(f"unknown force method {name!r}; {able}")
    if stacked and not entry.stacked:
        raise SolverError(f"method {name!r} has no stacked kernel; {able}")
    if objective not in entry.objectives:
        raise SolverError(f"method {name!r} does not solve objective {objective!r} (it solves "
                          f"{', '.join(entry.objectives)}); {able}")
    return entry
