"""Wrench-feasible workspace scans: one force program per grid position, solved as a batch.

A position is *wrench-feasible* when forces within every bound balance the
external wrench there (Bosscher, Riechel & Ebert-Uphoff, "Wrench-feasible
workspace generation for cable-driven robots", IEEE T-RO 2006), decided on
the exact program. A scan builds all its programs first and hands the list to
:func:`solve_all`, the one place where a batched backend can replace the loop.
"""
from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from graspcli.forces.program import ForceProgram
from graspcli.forces.solution import ForceSolution
from graspcli.forces.dispatch import solve
from graspcli.forces.methods import METHODS
from graspcli.forces.stacked import solve_batch
from graspcli.typed import ArrayLike, FloatArray, frozen


def grid_points(axes: Sequence[tuple[float, float, int]]) -> FloatArray:
    """(N, d) grid positions [m], the first axis varying slowest.

    Each axis is ``(lo, hi, count)``: ``count`` evenly spaced values from lo to
    hi inclusive (just lo when count is 1).
    """
    values = [np.linspace(lo, hi, int(n)) if int(n) > 1 else np.array([float(lo)]) for lo, hi, n in axes]
    mesh = np.meshgrid(*values, indexing="ij")
    return frozen(np.column_stack([m.ravel() for m in mesh]))


def solve_all(programs: Sequence[ForceProgram], method: str | None = None) -> list[ForceSolution]:
    """Solve a list of force programs with one method, in order.

    Without a named method, programs the batched solver handles (its
    objectives, no contact-force norm bounds) are solved together by it
    (:func:`graspcli.forces.solve_batch`, same optimum as clarabel to 1e-7
    relative, clarabel as its fallback); the others one by one.
    """
    programs = list(programs)
    if method is None and programs:
        batchable = [i for i, p in enumerate(programs)
                     if p.objective in METHODS["batched"].objectives and p.force_max is None]
        if len(batchable) > 1:
            out: list = [None] * len(programs)
            for i, sol in zip(batchable, solve_batch([programs[i] for i in batchable], "batched")):
                out[i] = sol
            # a problem the batched kernel leaves unresolved is decided by the default method
            return [sol if sol is not None and sol.status != "failed" else solve(p) for sol, p in zip(out, programs)]
    return [solve(p, method) for p in programs]


def bound_margin(program: ForceProgram, x: ArrayLike) -> float:
    """Smallest distance of any normal force (tension) to its bounds, min_i min(fn − lo, hi − fn) [N]."""
    fn = np.asarray(x, dtype=float)[program.system.normal_indices]
    lower = fn - program.fn_min
    upper = np.where(np.isfinite(program.fn_max), program.fn_max - fn, np.inf)
    return float(np.min(np.minimum(lower, upper)))


@dataclass(frozen=True)
class ScanPoint:
    """One scanned position.

    Attributes
    ----------
    position : (d,) float
        [m]
    status : str
        ``optimal``, ``infeasible``, ``failed``, or ``degenerate`` (no program
        could be built there, e.g. a cable of zero length).
    feasible : bool
        Bounded forces that balance the wrench exist here.
    margin : float or None
        :func:`bound_margin` of the solution found [N].
    solution : ForceSolution or None
    """

    position: FloatArray
    status: str
    feasible: bool
    margin: float | None
    solution: ForceSolution | None


def is_feasible(sol: ForceSolution) -> bool:
    """A solution shows feasibility when it is optimal or says so (an incomplete method that failed)."""
    return sol.ok or bool(sol.extra.get("feasible", False))


def scan(
    points: ArrayLike,
    program_at: Callable[[FloatArray], ForceProgram | None],
    method: str | None = None,
) -> tuple[ScanPoint, ...]:
    """Build the program of every position (None: degenerate), solve them all, and classify.

    Parameters
    ----------
    points : (N, d) float
        Positions [m].
    program_at : callable
        Position → its force program, or None where no program exists.
    method : str, optional
        Force method for every program (default per objective).
    """
    P = np.atleast_2d(np.asarray(points, dtype=float))
    programs = [program_at(frozen(p)) for p in P]
    built = [i for i, pr in enumerate(programs) if pr is not None]
    solutions = dict(zip(built, solve_all([programs[i] for i in built], method)))
    out = []
    for i, p in enumerate(P):
        sol = solutions.get(i)
        if sol is None:
            out.append(ScanPoint(frozen(p), "degenerate", False, None, None))
            continue
        margin = bound_margin(programs[i], sol.x) if sol.ok and sol.x is not None else None
        out.append(ScanPoint(frozen(p), sol.status, is_feasible(sol), margin, sol))
    return tuple(out)
