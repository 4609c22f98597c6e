"""Force solutions and their report block."""
from __future__ import annotations

from dataclasses import MISSING, dataclass, field, fields

import numpy as np

from graspcli.contact.cones import cone_state
from graspcli.tol import UNLOADED_RTOL, chop
from graspcli.typed import FloatArray
from graspcli.wrench.system import WrenchSystem


@dataclass(frozen=True)
class ForceSolution:
    """What a force solver returns, checked.

    Attributes
    ----------
    objective, method : str
    status : str
        ``optimal``, ``infeasible`` (with ``certificate``) or ``failed``.
    value : float or None
        The objective at x.
    x : (m,) float or None
        Contact force coordinates, stacked.
    residual : float or None
        ‖G x + w_ext‖ [N, N·m].
    certificate : (p,) float or None
        Farkas wrench y of an infeasible problem (unit norm).
    certificate_margin : float or None
        y·w_ext + Σ_i min over admissible x_i of y·G_i x_i  [N], > 0.
    iterations : int
    message : str
    extra : dict
        Backend-specific data for the report (e.g. passes, active sets).
    """

    objective: str
    method: str
    status: str
    value: float | None = None
    x: FloatArray | None = None
    residual: float | None = None
    certificate: FloatArray | None = None
    certificate_margin: float | None = None
    iterations: int = 0
    message: str = ""
    extra: dict = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.status == "optimal"


#: Every field of a ForceSolution, in declaration order, with its default (None where it has none).
_DEFAULTS = {f.name: (None if f.default is MISSING else f.default) for f in fields(ForceSolution)}


def optimal_solutions(objective: str, method: str, values: list, xs, residuals: list, iterations: list,
                      extras: list[dict]) -> list[ForceSolution]:
    """Many ``optimal`` ForceSolutions of one objective and method: one per (value, x, residual, iterations, extra).

    The same objects as ``ForceSolution(objective, method, "optimal", value=…, x=…, residual=…,
    iterations=…, extra=…)`` (equal field for field), built without the frozen ``__init__``, which
    pays one ``object.__setattr__`` per field: a stacked solve returns thousands of them, and that
    call is then most of its Python time.
    """
    new = object.__new__
    base = dict(_DEFAULTS)
    base.update(objective=objective, method=method, status="optimal")
    out = []
    for value, x, residual, its, extra in zip(values, xs, residuals, iterations, extras):
        sol = new(ForceSolution)
        d = sol.__dict__
        d.update(base)
        d["value"] = value
        d["x"] = x
        d["residual"] = residual
        d["iterations"] = its
        d["extra"] = extra
        out.append(sol)
    return out


def zero_solution(program, method: str) -> ForceSolution:
    """The exact optimum x = 0 of a program with ``program.zero_is_optimal()`` (no load, no lower bounds)."""
    x = np.zeros(program.system.m)
    return ForceSolution(program.objective, method, "optimal", value=program.value(x), x=x, residual=0.0)


def forces_block(system: WrenchSystem, sol: ForceSolution) -> dict:
    """The report's ``forces`` block (contract §4) for one solution."""
    out: dict = {"objective": sol.objective, "method": sol.method, "status": sol.status, "value": sol.value}
    if sol.x is not None and sol.status == "optimal":
        x = chop(sol.x)
        blocks = system.blocks(x)
        fn = x[system.normal_indices]
        unloaded = UNLOADED_RTOL * max(float(np.max(fn, initial=0.0)), 1e-300)
        out["contact_forces"] = chop(system.contact_forces(x), float(np.max(np.abs(x), initial=0.0))).tolist()
        out["contact_moments"] = [float(xi[3]) if c.model.has_torsion else 0.0 for c, xi in zip(system.contacts, blocks)]
        out["normal_forces"] = fn.tolist()
        depth_use = [cone_state(c, xi, unloaded) for c, xi in zip(system.contacts, blocks)]
        out["friction_use"] = [use for _, use in depth_use]
        out["cone_depth"] = [depth for depth, _ in depth_use]
        out["x"] = x.tolist()
        out["residual"] = sol.residual
    if sol.status == "infeasible" and sol.certificate is not None:
        out["certificate"] = {"wrench": chop(sol.certificate).tolist(), "margin": sol.certificate_margin}
    if sol.iterations or sol.status == "optimal":  # 0 is data too: an optimal start, a closed form
        out["iterations"] = sol.iterations
    if sol.message:
        out["message"] = sol.message
    out.update(sol.extra)
    return out
