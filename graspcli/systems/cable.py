"""Cable-driven parallel robots: spec → wrench system → tensions, workspace → report fields.

Cables are frictionless contacts at their attachment points whose normals
point along the cable towards the anchor, in the platform frame
(:mod:`graspcli.wrench.cables`); tensions are their normal forces with the
cable's bounds as ``fn_min``/``fn_max``. Every objective of the force core
applies, plus ``min_sum`` (Σ t, the core's Σ fn) and ``closed_form`` (Pott's
improved closed form, :mod:`graspcli.forces.solvers.closed_form`).
"""
from __future__ import annotations

import numpy as np

from graspcli import REPORT_FORMAT
from graspcli.closure import force_closure
from graspcli.forces import build_force_program, forces_block, solve
from graspcli.forces.program import ForceProgram
from graspcli.forces.solution import ForceSolution
from graspcli.forces.workspace import bound_margin, grid_points, scan
from graspcli.spec.cable import CableSpec
from graspcli.systems.result import SystemResult, Table
from graspcli.tol import chop
from graspcli.wrench.cables import cable_system, cable_vectors, slack_cables
from graspcli.wrench.system import WrenchSystem

#: Columns of NAME.workspace.csv after the position's.
WORKSPACE_COLUMNS = ("feasible", "status", "tension_margin", "lowest_tension", "highest_tension", "residual")


def platform_wrench(spec: CableSpec) -> np.ndarray:
    """w_ext on the platform about its COM, platform frame: [m Rᵀg ; 0] + task.wrench [N, N·m]."""
    d = 2 if spec.planar else 3
    w = np.zeros(3 if spec.planar else 6)
    if spec.mass is not None:
        w[:d] = spec.mass * (spec.rotation.T @ spec.gravity)
    return w + spec.task_wrench


def torque_length(spec: CableSpec) -> float:
    """λ: given, or the largest distance from the COM to an attachment (1 m for a point platform) [m]."""
    if spec.torque_length is not None:
        return spec.torque_length
    reach = float(np.max(np.linalg.norm(spec.attachments - spec.center_of_mass, axis=1)))
    return reach if reach > 0 else 1.0


def system_at(spec: CableSpec, position: np.ndarray) -> WrenchSystem:
    """The cable robot's wrench system with the platform at ``position`` (orientation from the spec)."""
    return cable_system(spec.anchors, spec.attachments, position, spec.rotation, platform_wrench(spec),
                        spec.center_of_mass, torque_length(spec), spec.names)


def tension_program(spec: CableSpec, system: WrenchSystem) -> ForceProgram:
    """Tensions as normal forces, bounded by each cable's [min_tension, max_tension]."""
    return build_force_program(system, spec.program_objective, fn_min=spec.t_min, fn_max=spec.t_max)


def tension_forces(spec: CableSpec, system: WrenchSystem, program: ForceProgram, sol: ForceSolution) -> dict:
    """The report's top-level ``forces`` block with ``tensions`` (N, cable order)."""
    block = forces_block(system, sol)
    block["objective"] = spec.objective
    if sol.ok and sol.x is not None:
        block["tensions"] = chop(sol.x[system.normal_indices]).tolist()
        block["tension_margin"] = bound_margin(program, sol.x)
    return block


def _cable_records(spec: CableSpec) -> list[dict]:
    vec = cable_vectors(spec.anchors, spec.attachments, spec.position, spec.rotation)
    L = np.linalg.norm(vec, axis=1)
    return [
        {
            "name": spec.names[i],
            "anchor": spec.anchors[i].tolist(),
            "attachment": spec.attachments[i].tolist(),
            "min_tension": float(spec.t_min[i]),
            "max_tension": float(spec.t_max[i]) if np.isfinite(spec.t_max[i]) else None,
            "length": float(L[i]),
            "direction": (vec[i] / L[i]).tolist(),
        }
        for i in range(len(spec.names))
    ]


def workspace_scan(spec: CableSpec) -> tuple[dict, Table]:
    """Scan the grid: (the report's ``workspace`` block, the NAME.workspace.csv table)."""
    axes = ("x", "y") if spec.planar else ("x", "y", "z")
    points = grid_points(spec.workspace)

    def program_at(position: np.ndarray) -> ForceProgram | None:
        if slack_cables(spec.anchors, spec.attachments, position, spec.rotation):
            return None
        return tension_program(spec, system_at(spec, position))

    rows = []
    for pt in scan(points, program_at, spec.method):
        row: dict = dict(zip(axes, pt.position.tolist()))
        row.update(feasible=pt.feasible, status=pt.status, tension_margin=pt.margin)
        sol = pt.solution
        if sol is not None and sol.ok and sol.x is not None:
            row.update(lowest_tension=float(np.min(sol.x)), highest_tension=float(np.max(sol.x)), residual=sol.residual)
        rows.append(row)
    block = {
        "feasible": sum(1 for r in rows if r["feasible"]),
        "solved": sum(1 for r in rows if r["status"] == "optimal"),
        "degenerate": sum(1 for r in rows if r["status"] == "degenerate"),
        "total": len(rows),
        "grid": {a: [lo, hi, n] for a, (lo, hi, n) in zip(axes, spec.workspace)},
        "table": f"{spec.name}.workspace.csv",
        "objective": spec.objective,
    }
    return block, Table((*axes, *WORKSPACE_COLUMNS), rows)


def _closure(spec: CableSpec, system: WrenchSystem) -> dict:
    """Wrench closure (a fully constrained robot): force closure of the cables as frictionless contacts."""
    n = sum(spec.dof)
    if n < system.p:
        return {"force_closure": None,
                "message": f"the cables act on {n} of the {system.p} wrench directions; closure is not defined"}
    fc = force_closure(system)
    return {"force_closure": fc.force_closure, "closure_margin": fc.margin, "certificate": fc.certificate()}


def run(spec: CableSpec, *, command: str = "optimize", seed: int | None = None) -> SystemResult:
    """The result of a cable spec (contract §4), with a ``workspace`` table for a workspace scan."""
    system = system_at(spec, spec.position)
    program = tension_program(spec, system)
    sol = solve(program, spec.method)
    pose: dict = {"position": spec.position.tolist(), "rotation": spec.rotation.tolist()}
    pose["angle" if spec.planar else "rpy"] = spec.orientation[0] if spec.planar else spec.orientation.tolist()
    report: dict = {
        "format": REPORT_FORMAT,
        "name": spec.name,
        "spec": spec.source.path,
        "system": "cable",
        "command": command,
        "status": "ok",
        "planar": spec.planar,
        "mass": spec.mass,
        "center_of_mass": spec.center_of_mass.tolist(),
        "torque_length": system.torque_length,
        "pose": pose,
        "dof": {"translations": spec.dof[0], "rotations": spec.dof[1]},
        "cables": _cable_records(spec),
        "external_wrench": system.external_wrench.tolist(),
        "structure_matrix": chop(system.grasp_map).tolist(),
        "forces": tension_forces(spec, system, program, sol),
        "warnings": list(spec.warnings),
    }
    if command == "analyze":
        report["closure"] = _closure(spec, system)
    tables = {}
    if spec.workspace is not None:
        block, table = workspace_scan(spec)
        report["workspace"] = block
        tables["workspace"] = table  # written as NAME.workspace.csv
    return SystemResult(report, tables)
