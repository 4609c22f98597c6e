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

import math
from collections.abc import Callable
from dataclasses import dataclass
from importlib import import_module
from types import ModuleType

from graspcli.contact.blocks import has_lmi_block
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

#: The method used when a spec names none, per objective (see :func:`default_method`
#: for the programs ``batched`` cannot take).
DEFAULT_METHOD: dict[str, str] = {
    "min_normal_sum": "batched",
    "min_max_normal": "clarabel",
    "min_norm": "batched",
    "closed_form": "closed_form",
    "analytic_center": "newton",
    "barrier": "newton",
    "internal_scaling": "generalized_inverse",
}

#: The method of :func:`graspcli.forces.stacked.solve_batch` when none is named.
DEFAULT_STACKED = "batched"

#: The one-program method of an SOCP objective whose default kernel cannot take a program.
EXACT_DEFAULT = "clarabel"


def default_method(program: ForceProgram) -> str:
    """The method that solves ``program`` when its spec names none.

    The SOCP objectives default to ``batched``, whose kernel models every
    cone as a block of the MLS LMI (§5.2); a program with a soft-linear
    contact (a polyhedral cone, no LMI block) or a contact-force norm bound
    (a hand's ``max_force``, an affine block the kernel does not carry) is
    solved by the exact-cone formulation instead, so that no program fails
    for want of its default.
    """
    name = DEFAULT_METHOD.get(program.objective, EXACT_DEFAULT)
    if name == "batched" and not _batched_takes(program):
        return EXACT_DEFAULT
    return name


def _batched_takes(program: ForceProgram) -> bool:
    fmax = program.force_max
    if fmax is not None and any(math.isfinite(v) for v in fmax.tolist()):
        return False
    return all(has_lmi_block(c) for c in program.system.contacts)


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
