"""Cable-driven parallel robots: spec → wrench system → tensions, workspace → report fields.

Cables are frictionless contacts at their attachment points whose normals
point along the cable towards the anchor, in the platform frame
(:mod:`graspcli.wrench.cables`); tensions are their normal forces with the
cable's bounds as ``fn_min``/``fn_max``. Every objective of the force core
applies, plus ``min_sum`` (Σ t, the core's Σ fn) and ``closed_form`` (Pott's
improved closed form, :mod:`graspcli.forces.solvers.closed_form`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspcli import REPORT_FORMAT
from graspcli.cables.capacity import CapacityMargin, capacity_margin
from graspcli.cables.interference import Body, cable_body_hits, cable_cable_clearance, cable_pairs
from graspcli.cables.structure import structure_matrices
from graspcli.closure import force_closure
from graspcli.closure.stack import force_closure_stack
from graspcli.forces import build_force_program, forces_block, solve
from graspcli.forces.program import ForceProgram
from graspcli.forces.solution import ForceSolution
from graspcli.forces.workspace import bound_margin, grid_points, is_feasible, scan, solve_all
from graspcli.spec.cable import CableSpec
from graspcli.systems.result import SystemResult, Table
from graspcli.tol import CABLE_EXIT_RTOL, CAPACITY_FEASIBLE_RTOL, chop
from graspcli.typed import FloatArray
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


# -- workspace criteria (capacity margin, wrench closure, interference) ------------------

#: Height [m] given to planar obstacles and platform shapes for the 3-D collision checker: the cables lie
#: in z = 0, where the section of the extruded (centred) body is the planar shape, whatever its height.
PLANAR_EXTRUSION = 1.0


@dataclass(frozen=True)
class Poses:
    """The poses of a criteria scan: every grid position × every orientation, orientations varying fastest.

    Attributes
    ----------
    positions : (N, d) float [m]
    angles : (N, 3) or (N, 1) float
        rpy or the planar angle [rad].
    rotations : (N, d, d) float
    position_index : (N,) int
        Which grid position each pose is at.
    """

    positions: FloatArray
    angles: FloatArray
    rotations: FloatArray
    position_index: np.ndarray


def scan_poses(spec: CableSpec) -> Poses:
    """Grid positions × orientations of ``spec.criteria`` (the pose's orientation when none are scanned)."""
    from graspcli.geometry.se3 import planar_rotation, rpy_matrix

    points = np.asarray(grid_points(spec.workspace))
    axes = spec.criteria.orientations
    angles = np.asarray(grid_points(axes)) if axes is not None else np.asarray(spec.orientation, dtype=float)[None, :]
    n_pos, n_ori = len(points), len(angles)
    positions = np.repeat(points, n_ori, axis=0)
    ang = np.tile(angles, (n_pos, 1))
    if spec.planar:
        rot = np.array([planar_rotation(a[0]) for a in angles])
    else:
        rot = np.array([rpy_matrix(a) for a in angles])
    return Poses(positions, ang, np.tile(rot, (n_pos, 1, 1)), np.repeat(np.arange(n_pos), n_ori))


def required_wrenches(spec: CableSpec, rotations: FloatArray) -> FloatArray:
    """(N, V, p) wrenches the cables must apply at each pose, −(m Rᵀg + e) for every e of the wrench set [N, N·m]."""
    d = 2 if spec.planar else 3
    p = 3 if spec.planar else 6
    g = np.zeros((len(rotations), p))
    if spec.mass is not None:
        g[:, :d] = spec.mass * np.einsum("nji,j->ni", rotations, spec.gravity)  # Rᵀ g
    return -(g[:, None, :] + spec.criteria.wrench_set[None, :, :])


def capacity_at(spec: CableSpec, poses: Poses) -> tuple[CapacityMargin, np.ndarray]:
    """Capacity margins of the wrench set at every pose [N, torque-scaled] (NaN where a cable has zero
    length), and which poses are so degenerate."""
    A, slack = structure_matrices(spec.anchors, spec.attachments, poses.positions, poses.rotations, spec.center_of_mass)
    S = system_at(spec, spec.position).row_scale  # (p,) 1 on forces, 1/λ on torques: the grasps' torque scaling
    req = required_wrenches(spec, poses.rotations) * S[None, None, :]
    cm = capacity_margin(S[None, :, None] * A, spec.t_min, spec.t_max, req)
    if np.any(slack):  # a cable of zero length has no direction: no available set to measure from
        normal = cm.normal.copy()
        normal[slack] = np.nan
        cm = CapacityMargin(np.where(slack, np.nan, cm.margin), cm.rank, normal, np.where(slack, np.nan, cm.offset),
                            np.where(slack, -1, cm.required_index))
    return cm, slack


def _feasible_tol(spec: CableSpec) -> float:
    return CAPACITY_FEASIBLE_RTOL * max(1.0, float(np.sum(spec.t_max - spec.t_min)))


def _system_pose(spec: CableSpec, position: FloatArray, rotation: FloatArray, external: FloatArray) -> WrenchSystem:
    return cable_system(spec.anchors, spec.attachments, position, rotation, external, spec.center_of_mass,
                        torque_length(spec), spec.names)


def _fcl_geometry(body, planar: bool):
    """The python-fcl geometry of an obstacle or platform body (planar shapes extruded along z)."""
    from graspcli.geometry.primitives import Box, Cylinder, Ellipsoid, Sphere
    from graspcli.sampling.surfaces import MeshSurface, PrimitiveSurface

    if isinstance(body, (Box, Sphere, Cylinder, Ellipsoid)):
        if planar:
            if isinstance(body, Box):
                body = Box((*(2.0 * np.asarray(body.half)), PLANAR_EXTRUSION))
            elif isinstance(body, Sphere):
                body = Cylinder(float(body.radius), PLANAR_EXTRUSION)
            else:
                body = Ellipsoid((*body.axes, PLANAR_EXTRUSION))
        return PrimitiveSurface(body).collision_geometry()
    return MeshSurface(body).collision_geometry()


def _embed(v: FloatArray, planar: bool) -> FloatArray:
    """Planar points (…, 2) as (…, 3) with z = 0; spatial ones unchanged."""
    if not planar:
        return v
    return np.concatenate((v, np.zeros((*v.shape[:-1], 1))), axis=-1)


def _embed_rotation(R: FloatArray, planar: bool) -> FloatArray:
    if not planar:
        return R
    out = np.zeros((*R.shape[:-2], 3, 3))
    out[..., :2, :2] = R
    out[..., 2, 2] = 1.0
    return out


def interference_at(spec: CableSpec, poses: Poses) -> tuple[np.ndarray, FloatArray, list[str | None]]:
    """Interference-free verdicts, cable–cable clearances [m] and the first interference per pose."""
    c = spec.criteria
    planar = spec.planar
    world_att = poses.positions[:, None, :] + np.einsum("nij,kj->nki", poses.rotations, spec.attachments)
    pairs = cable_pairs(spec.anchors, spec.attachments)
    cc = cable_cable_clearance(spec.anchors, world_att, pairs, c.cable_diameter)
    bodies = [Body(_fcl_geometry(o.body, planar), _embed_rotation(np.asarray(o.rotation), planar),
                   _embed(np.asarray(o.position), planar), o.name) for o in c.obstacles]
    platform = None
    exit_length = 0.0
    if c.platform_shape is not None:
        platform = Body(_fcl_geometry(c.platform_shape, planar), np.eye(3), np.zeros(3), "platform")
        exit_length = CABLE_EXIT_RTOL * float(c.platform_shape.bounding_diagonal)
    hits = cable_body_hits(_embed(spec.anchors, planar), _embed(world_att, planar), _embed(poses.positions, planar),
                           _embed_rotation(poses.rotations, planar), c.cable_diameter, bodies, platform, exit_length)
    names = [b.name for b in bodies] + (["platform"] if platform is not None else [])
    free = (cc.clearance >= 0.0) & ~hits.any(axis=(1, 2))
    why: list[str | None] = []
    for n in range(len(free)):
        if cc.clearance[n] < 0.0:
            i, j = cc.pair[n]
            why.append(f"{spec.names[i]}/{spec.names[j]}")
        elif hits[n].any():
            i, b = np.argwhere(hits[n])[0]
            why.append(f"{spec.names[i]}/{names[b]}")
        else:
            why.append(None)
    return free, cc.clearance, why


def _tension_rows(spec: CableSpec, poses: Poses, slack: np.ndarray) -> list[dict]:
    """The tension program at the task wrench at every pose (batched), as the plain scan's columns."""
    external = platform_wrench_at(spec, poses.rotations)
    programs = [None if slack[n] else tension_program(spec, _system_pose(spec, poses.positions[n], poses.rotations[n], external[n]))
                for n in range(len(slack))]
    built = [n for n, pr in enumerate(programs) if pr is not None]
    sols = dict(zip(built, solve_all([programs[n] for n in built], spec.method)))
    rows = []
    for n in range(len(slack)):
        sol = sols.get(n)
        if sol is None:
            rows.append({"status": "degenerate", "tension_margin": None, "solved_feasible": False})
            continue
        row = {"status": sol.status, "solved_feasible": is_feasible(sol),
               "tension_margin": bound_margin(programs[n], sol.x) if sol.ok and sol.x is not None else None}
        if sol.ok and sol.x is not None:
            row.update(lowest_tension=float(np.min(sol.x)), highest_tension=float(np.max(sol.x)), residual=sol.residual)
        rows.append(row)
    return rows


def platform_wrench_at(spec: CableSpec, rotations: FloatArray) -> FloatArray:
    """(N, p) w_ext at each orientation: [m Rᵀg ; 0] + task.wrench [N, N·m]."""
    d = 2 if spec.planar else 3
    w = np.tile(np.asarray(spec.task_wrench, dtype=float), (len(rotations), 1))
    if spec.mass is not None:
        w[:, :d] += spec.mass * np.einsum("nji,j->ni", rotations, spec.gravity)
    return w


def _wrench_feasible(spec: CableSpec, poses: Poses, cm: CapacityMargin, slack: np.ndarray) -> np.ndarray:
    """Every required wrench is feasible: capacity margin ≥ −tol where the available set has an interior;
    elsewhere (a rank-deficient structure matrix) the exact tension program of each required wrench decides."""
    ok = np.where(np.isnan(cm.margin), False, cm.margin >= -_feasible_tol(spec)) & ~slack
    flat = np.flatnonzero(np.isnan(cm.margin) & ~slack)
    if flat.size:
        g = platform_wrench_at(spec, poses.rotations[flat]) - spec.task_wrench[None, :]
        programs, owner = [], []
        for j, n in enumerate(flat):
            for e in spec.criteria.wrench_set:
                programs.append(tension_program(spec, _system_pose(spec, poses.positions[n], poses.rotations[n], g[j] + e)))
                owner.append(n)
        verdict = dict.fromkeys(flat.tolist(), True)
        for n, sol in zip(owner, solve_all(programs, spec.method)):
            verdict[n] = verdict[n] and is_feasible(sol)
        ok[flat] = [verdict[n] for n in flat.tolist()]
    return ok


def criteria_scan(spec: CableSpec) -> tuple[dict, dict[str, Table]]:
    """Scan every position × orientation for the spec's criteria: the ``workspace`` block and its tables."""
    c = spec.criteria
    d = 2 if spec.planar else 3
    axes = ("x", "y") if spec.planar else ("x", "y", "z")
    angle_axes = ("angle",) if spec.planar else ("roll", "pitch", "yaw")
    poses = scan_poses(spec)
    N = len(poses.positions)
    _, slack = structure_matrices(spec.anchors, spec.attachments, poses.positions, poses.rotations, spec.center_of_mass)
    rows = _tension_rows(spec, poses, slack)
    verdicts: dict[str, np.ndarray] = {}
    if "wrench_feasible" in c.criteria:
        cm, _ = capacity_at(spec, poses)
        verdicts["wrench_feasible"] = _wrench_feasible(spec, poses, cm, slack)
    if "wrench_closure" in c.criteria:
        closure = np.zeros(N, dtype=bool)
        built = np.flatnonzero(~slack)
        systems = [_system_pose(spec, poses.positions[n], poses.rotations[n], np.zeros(3 if spec.planar else 6)) for n in built]
        for n, fc in zip(built, force_closure_stack(systems)):
            closure[n] = fc.force_closure
        verdicts["wrench_closure"] = closure
    if "interference_free" in c.criteria:
        free, clearance, why = interference_at(spec, poses)
        verdicts["interference_free"] = free & ~slack
    feasible = np.logical_and.reduce([verdicts[k] for k in c.criteria]) if c.criteria else ~slack
    columns = [*axes, *(angle_axes if c.orientations is not None else ()), *WORKSPACE_COLUMNS]
    for key in c.criteria:
        columns += {"wrench_feasible": ["wrench_feasible", "capacity_margin"], "wrench_closure": ["wrench_closure"],
                    "interference_free": ["interference_free", "cable_clearance", "interference"]}[key]
    out_rows = []
    for n in range(N):
        row: dict = dict(zip(axes, poses.positions[n].tolist()))
        if c.orientations is not None:
            row.update(zip(angle_axes, poses.angles[n].tolist()))
        base = rows[n]
        row["feasible"] = bool(feasible[n])
        row.update({k: v for k, v in base.items() if k != "solved_feasible"})
        if "wrench_feasible" in c.criteria:
            row["wrench_feasible"] = bool(verdicts["wrench_feasible"][n])
            row["capacity_margin"] = None if np.isnan(cm.margin[n]) else float(cm.margin[n])
        if "wrench_closure" in c.criteria:
            row["wrench_closure"] = bool(verdicts["wrench_closure"][n])
        if "interference_free" in c.criteria:
            row["interference_free"] = bool(verdicts["interference_free"][n])
            row["cable_clearance"] = float(clearance[n]) if np.isfinite(clearance[n]) else None
            row["interference"] = why[n]
        out_rows.append(row)
    block: dict = {
        "feasible": int(np.count_nonzero(feasible)),
        "solved": sum(1 for r in rows if r["status"] == "optimal"),
        "degenerate": int(np.count_nonzero(slack)),
        "total": N,
        "grid": {a: [lo, hi, n] for a, (lo, hi, n) in zip(axes, spec.workspace)},
        "table": f"{spec.name}.workspace.csv",
        "objective": spec.objective,
        "criteria": list(c.criteria),
        "counts": {k: int(np.count_nonzero(v)) for k, v in verdicts.items()},
        "wrench_set": ({"min": c.wrench_set_box[0].tolist(), "max": c.wrench_set_box[1].tolist()} if c.wrench_set_box is not None
                       else {"wrenches": c.wrench_set.tolist()}),
        "wrench_coordinates": {"torque_length": torque_length(spec),
                               "scaling": "forces [N]; torques divided by torque_length [N·m/m]"},
    }
    if "interference_free" in c.criteria:
        block["cable_diameter"] = c.cable_diameter
        block["obstacles"] = [o.name for o in c.obstacles]
        block["platform_shape"] = c.platform_shape is not None
    if "wrench_feasible" in c.criteria:
        cap = cm.margin[~np.isnan(cm.margin)]
        block["capacity_margin"] = {"min": float(cap.min()) if cap.size else None, "max": float(cap.max()) if cap.size else None}
    tables = {"workspace": Table(tuple(columns), out_rows)}
    if c.orientations is not None:
        n_pos = int(poses.position_index[-1]) + 1 if N else 0
        block["orientations"] = {a: [lo, hi, n] for a, (lo, hi, n) in zip(angle_axes, c.orientations)}
        block["positions"] = n_pos
        per = feasible.reshape(n_pos, -1)
        total = per.all(axis=1)
        block["total_orientation"] = {"feasible": int(np.count_nonzero(total)), "table": f"{spec.name}.orientation_workspace.csv"}
        pos_rows = []
        grid = poses.positions.reshape(n_pos, -1, d)[:, 0]
        margin = cm.margin.reshape(n_pos, -1) if "wrench_feasible" in c.criteria else None
        for i in range(n_pos):
            r: dict = dict(zip(axes, grid[i].tolist()))
            r.update(feasible=bool(total[i]), orientations_feasible=int(np.count_nonzero(per[i])), orientations=int(per.shape[1]))
            if margin is not None:
                m = margin[i]
                r["capacity_margin"] = None if np.isnan(m).any() else float(np.min(m))
            pos_rows.append(r)
        pos_cols = (*axes, "feasible", "orientations_feasible", "orientations", *(("capacity_margin",) if margin is not None else ()))
        tables["orientation_workspace"] = Table(pos_cols, pos_rows)
    return block, tables


def pose_criteria(spec: CableSpec, system: WrenchSystem) -> dict:
    """``capacity_margin`` (with its limiting facet) and ``wrench_closure`` (with its certificate) at the spec's pose."""
    out: dict = {}
    R = np.asarray(spec.rotation)[None]
    one = Poses(np.asarray(spec.position)[None], np.asarray(spec.orientation)[None], R, np.zeros(1, dtype=np.int64))
    if np.all(np.isfinite(spec.t_max)):
        cm, _ = capacity_at(spec, one)
        ok = not np.isnan(cm.margin[0])
        out["capacity_margin"] = float(cm.margin[0]) if ok else None
        if ok:
            out["capacity_facet"] = {"normal": chop(cm.normal[0]).tolist(), "offset": float(cm.offset[0]),
                                     "wrench": int(cm.required_index[0])}
    else:
        out["capacity_margin"] = None
    fc = force_closure(system)
    out["wrench_closure"] = fc.force_closure
    out["wrench_closure_certificate"] = fc.certificate()
    return out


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
    if spec.criteria is not None:
        report.update(pose_criteria(spec, system))
        report["workspace"], tables = criteria_scan(spec)  # NAME.workspace.csv (and NAME.orientation_workspace.csv)
    elif spec.workspace is not None:
        block, table = workspace_scan(spec)
        report["workspace"] = block
        tables["workspace"] = table  # written as NAME.workspace.csv
    return SystemResult(report, tables)
