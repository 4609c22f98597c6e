"""Kinematics specs: rolling contacts, coordinated manipulation, synergies → report fields and tables.

Each section of the spec becomes one report block; trajectories and
per-posture results go to side tables (the result's ``tables``, written as
``NAME.rolling.csv``, ``NAME.manipulation.csv``, ``NAME.synergies.csv``).
A trajectory that stops early (a chart's edge, a joint limit, a twist the
hand cannot follow) is a result: its block says ``status: stopped`` and why.
What a block finds doubtful (an inaccurate integration, bodies that
interpenetrate, a posture set that does not vary or leaves the hand's limits)
is a line of the report's ``warnings``, and a key of the block where a script
reads it.
"""
from __future__ import annotations

import numpy as np

from graspcli import REPORT_FORMAT
from graspcli.contact.models import Contact
from graspcli.hands.placement import place
from graspcli.geometry.se3 import rpy_from_matrix
from graspcli.kinematics.montana import RELATIVE_VELOCITY, SurfacePair, relative_curvature
from graspcli.kinematics.rolling import RollingTrajectory, rolling_trajectory
from graspcli.kinematics.rolling_grasp import (GraspTrajectory, RollingGrasp, Snapshot, body_twist_of, motion_problem,
                                               move_object, snapshot, start_state)
from graspcli.kinematics.synergies import fingertip_errors, limit_violations, no_variation_message, principal_synergies
from graspcli.systems.result import SystemResult, Table
from graspcli.spec.kinematics import KinematicsSpec, ManipulationSpec, RollingSpec, SynergiesSpec
from graspcli.tol import chop
from graspcli.typed import FloatArray

ETA = ("u_f", "v_f", "u_o", "v_o", "psi")


def _num(v) -> float | None:
    """A float for the report, None for a non-finite value (strict JSON)."""
    v = float(v)
    return v if np.isfinite(v) else None


def _vec(a) -> list:
    return [_num(x) for x in np.asarray(a, dtype=float).ravel()]


def _max(a) -> float | None:
    a = np.asarray(a, dtype=float)
    return _num(np.max(np.abs(a))) if a.size else None


# -- rolling ------------------------------------------------------------------

def _rolling_table(tr: RollingTrajectory) -> Table:
    cols = ["time", *ETA, *(f"rate_{e}" for e in ETA), *RELATIVE_VELOCITY, "arc_finger", "arc_object",
            "finger_x", "finger_y", "finger_z", "object_x", "object_y", "object_z", "pose_error_position",
            "pose_error_angle", "error_estimate"]
    rows = []
    for i, t in enumerate(tr.times):
        vals = [t, *tr.eta[i], *tr.rates[i], *tr.relative[i], *tr.arc_length[i], *tr.finger_point[i],
                *tr.object_point[i], *tr.pose_error[i],
                None if tr.error_estimate is None else np.max(np.abs(tr.error_estimate[i]))]
        rows.append({c: (None if v is None else _num(v)) for c, v in zip(cols, vals)})
    return Table(cols, rows)


def rolling_block(spec: RollingSpec, name: str) -> tuple[dict, Table, list[str]]:
    """(the report's ``rolling`` block, the NAME.rolling.csv table, its warnings).

    ``checks`` gains ``within_tolerance: false`` and ``tolerance`` when the errors exceed their tolerances,
    and ``interpenetration`` when the bodies overlap near the contact (keys absent otherwise).
    """
    pair = SurfacePair(spec.finger, spec.object)
    tr = rolling_trajectory(pair, spec.start, spec.profile, spec.step, spec.integrator,
                            estimate_error=spec.error_estimate)
    rel = tr.relative
    sliding = np.linalg.norm(rel[:, 0:2], axis=1)
    spin = np.abs(rel[:, 5])
    last = -1
    block = {
        "finger": {"surface": spec.shapes[0], "chart": type(spec.finger).__name__},
        "object": {"surface": spec.shapes[1], "chart": type(spec.object).__name__},
        "integrator": {"method": tr.method, "order": tr.order, "step": tr.step, "steps": tr.steps},
        "duration": spec.profile.end - spec.profile.start,
        "interpolation": spec.profile.interpolation,
        "status": "complete" if tr.stopped is None else "stopped",
        "start": {
            "eta": _vec(tr.eta[0]), "rates": _vec(tr.rates[0]), "relative_velocity": _vec(rel[0]),
            "relative_curvature": chop(relative_curvature(pair, tr.eta[0])).tolist(),
            "finger_point": _vec(tr.finger_point[0]), "object_point": _vec(tr.object_point[0]),
        },
        "end": {
            "time": float(tr.times[last]), "eta": _vec(tr.eta[last]),
            "finger_point": _vec(tr.finger_point[last]), "object_point": _vec(tr.object_point[last]),
            "arc_length": {"finger": float(tr.arc_length[last, 0]), "object": float(tr.arc_length[last, 1])},
        },
        "motion": {
            "rolling_only": bool(np.all(sliding == 0.0) and np.all(spin == 0.0)),
            "max_sliding": _num(np.max(sliding)), "max_spin": _num(np.max(spin)),
            "max_rolling": _num(np.max(np.linalg.norm(rel[:, 3:5], axis=1))),
        },
        "checks": {
            "pose_position_error": _max(tr.pose_error[:, 0]),
            "pose_angle_error": _max(tr.pose_error[:, 1]),
            "error_estimate": None if tr.error_estimate is None else _max(tr.error_estimate),
            "arc_length_difference": abs(float(tr.arc_length[last, 0] - tr.arc_length[last, 1])),
        },
        "table": f"{name}.rolling.csv",
    }
    if tr.stopped is not None:
        block["message"] = tr.stopped
    acc = tr.accuracy
    if acc is not None and not acc.within:
        block["checks"]["within_tolerance"] = False
        block["checks"]["tolerance"] = {"length": acc.length, "position": acc.position_tolerance,
                                        "angle": acc.angle_tolerance, "exceeded_at": acc.exceeded_at}
    ip = tr.interpenetration
    if ip is not None:
        block["checks"]["interpenetration"] = {"time": ip.time, "at_start": ip.at_start, "eta": _vec(ip.eta),
                                               "relative_curvature_eigenvalues": _vec(ip.eigenvalues)}
    return block, _rolling_table(tr), list(tr.warnings)


# -- manipulation -------------------------------------------------------------------

def _pose(g: FloatArray) -> dict:
    return {"position": chop(g[:3, 3]).tolist(), "rpy": chop(rpy_from_matrix(g[:3, :3])).tolist()}


def _instant_block(grasp: RollingGrasp, snap: Snapshot) -> dict:
    """What the report says about one snapshot: the twist, the joint rates and each contact's motion."""
    ins, mo = snap.instant, snap.instant.motion
    props = snap.properties
    fingertips, contacts = [], []
    for i, (rf, th, dth) in enumerate(zip(grasp.fingers, grasp.thetas(snap.state.theta), grasp.thetas(mo.joint_rates))):
        chain = rf.finger.chain
        w = chain.spatial_jacobian(th)[3:] @ dth
        fingertips.append({"finger": rf.finger.name, "velocity": _vec(chop(chain.tip_jacobian(th) @ dth)),
                           "angular_velocity": _vec(chop(w))})
        r = ins.relative[i]
        contacts.append({
            "finger": rf.finger.name, "eta": _vec(snap.state.eta[i]), "eta_rate": _vec(chop(ins.eta_rates[i])),
            "position": _vec(ins.system.contacts[i].position), "normal": _vec(ins.system.contacts[i].normal),
            "sliding": _vec(chop(r[0:2], 1.0)), "normal_velocity": _num(chop([r[2]], 1.0)[0]),
            "rolling": _vec(chop(r[3:5], 1.0)), "spin": _num(chop([r[5]], 1.0)[0]),
            "gap": float(snap.gap[i]), "misalignment": float(snap.misalignment[i]),
        })
    return {
        "time": snap.time,
        "object_pose": _pose(snap.state.object_pose),
        "joint_positions": _vec(snap.state.theta),
        "force_closure": snap.closure.force_closure,
        "closure_margin": snap.closure.margin,
        "manipulable": {"value": props.manipulable, "residual": props.manipulability_residual,
                        "rank_J_h": props.jh_rank, "rank_G": props.g_rank},
        "coordination": {
            "twist": _vec(mo.twist), "required": _vec(chop(mo.required)), "joint_rates": _vec(chop(mo.joint_rates)),
            "residual": mo.residual, "relative_residual": mo.relative_residual, "feasible": mo.feasible,
            "direction_residual": mo.direction_residual, "direction_feasible": mo.direction_feasible,
            "max_scale": None if mo.max_scale is None else _num(mo.max_scale),
            "at_limit": [grasp.joint_names[j] for j in mo.at_limit],
        },
        "fingertips": fingertips,
        "contacts": contacts,
    }


def _manipulation_table(grasp: RollingGrasp, tr: GraspTrajectory) -> Table:
    cols = ["time", "x", "y", "z", "roll", "pitch", "yaw", *grasp.joint_names]
    for i in range(grasp.k):
        cols += [f"c{i}_{e}" for e in ETA] + [f"c{i}_{a}" for a in ("px", "py", "pz", "rolling", "spin", "sliding", "gap")]
    cols += ["force_closure", "closure_margin", "manipulable", "manipulability_residual", "rank_J_h",
             "feasible", "relative_residual", "max_scale"]
    rows = []
    for s in tr.snapshots:
        g = s.state.object_pose
        row = dict(zip(cols, [s.time, *g[:3, 3], *rpy_from_matrix(g[:3, :3]), *s.state.theta]))
        for i in range(grasp.k):
            r = s.instant.relative[i]
            row.update(zip([f"c{i}_{e}" for e in ETA], s.state.eta[i]))
            row.update(zip([f"c{i}_px", f"c{i}_py", f"c{i}_pz"], s.instant.system.contacts[i].position))
            row[f"c{i}_rolling"] = np.linalg.norm(r[3:5])
            row[f"c{i}_spin"] = r[5]
            row[f"c{i}_sliding"] = np.linalg.norm(r[0:2])
            row[f"c{i}_gap"] = s.gap[i]
        mo = s.instant.motion
        row.update(force_closure=s.closure.force_closure, closure_margin=s.closure.margin,
                   manipulable=s.properties.manipulable, manipulability_residual=s.properties.manipulability_residual,
                   rank_J_h=s.properties.jh_rank, feasible=mo.feasible, relative_residual=mo.relative_residual,
                   max_scale=mo.max_scale)
        rows.append({k: (_num(v) if isinstance(v, (float, np.floating)) else v) for k, v in row.items()})
    return Table(cols, rows)


def _first(snaps, test) -> float | None:
    return next((s.time for s in snaps if test(s)), None)


def manipulation_block(spec: ManipulationSpec, name: str) -> tuple[dict, Table | None]:
    """(the report's ``manipulation`` block, the NAME.manipulation.csv table or None)."""
    hand = spec.hand
    fingers = [hand.finger(c.finger) for c in spec.contacts]
    placements, starts = [], []
    for i, (c, f) in enumerate(zip(spec.contacts, fingers)):
        go = c.chart.geometry(c.coordinates)
        contact = Contact(go.point[0], go.inward_normal[0], c.model, c.mu, c.mu_torsion)
        pl = place(i, contact, f, spec.object_pose, c.joints, seed=i)  # seeded by the contact: --seed never moves a hand
        placements.append(pl)
        starts.append({"finger": f.name, "surface": c.surface, "coordinates": _vec(c.coordinates),
                       "position": _vec(go.point[0]), "model": c.model, "mu": c.mu, "mu_torsion": c.mu_torsion,
                       "joints": list(f.joint_names), "joint_positions": _vec(chop(pl.theta)),
                       "placement": pl.source, "placement_residual": pl.residual, "reached": pl.reached})
    block: dict = {
        "hand": {"name": hand.name, "file": spec.hand_path},
        "object": spec.body.describe(),
        "center_of_mass": _vec(spec.center_of_mass),
        "torque_length": spec.torque_length,
        "object_pose": _pose(spec.object_pose),
        "twist_frame": spec.twist_frame,
        "interpolation": spec.profile.interpolation,
        "duration": spec.profile.end - spec.profile.start,
        "contacts": starts,
        "joint_speed_limits": None if spec.speed_limits is None else _vec(spec.speed_limits),
    }
    missed = [f"finger {pl.finger.name!r} cannot reach contacts[{pl.contact}] ({pl.residual:.3g} m away)"
              for pl in placements if not pl.reached]
    if missed:
        block.update(status="unreachable", message="; ".join(missed))
        return block, None
    grasp, state0, _ = start_state(
        fingers, [c.chart for c in spec.contacts], np.array([c.coordinates for c in spec.contacts]),
        [pl.theta for pl in placements], spec.object_pose, models=[(c.model, c.mu, c.mu_torsion) for c in spec.contacts],
        names=[c.name for c in spec.contacts], reference_point=spec.center_of_mass, torque_length=spec.torque_length,
        speed_limits=spec.speed_limits)
    block["joints"] = list(grasp.joint_names)
    if spec.profile.segments == 0:  # one knot: the coordinated motion at one instant
        snap = snapshot(grasp, state0, body_twist_of(spec.profile.values[0], spec.twist_frame, spec.object_pose),
                        spec.profile.start)
        problem = motion_problem(grasp, snap.instant.motion)
        stopped = None if problem is None else f"at t = {snap.time:.6g} s: {problem}"
        tr = GraspTrajectory((snap,), spec.integrator, 0, spec.step, 0, None, stopped)
    else:
        tr = move_object(grasp, state0, spec.profile, spec.step, spec.integrator, twist_frame=spec.twist_frame,
                         estimate_error=spec.error_estimate)
    snaps = tr.snapshots
    block["integrator"] = {"method": tr.method, "order": tr.order, "step": tr.step, "steps": tr.steps}
    block["status"] = "complete" if tr.stopped is None else "stopped"
    if tr.stopped is not None:
        block["message"] = tr.stopped
    block["start"] = _instant_block(grasp, snaps[0])
    joints = grasp.joint_names
    block["grasp_properties"] = snaps[0].properties.report(joints, snaps[0].closure.force_closure)
    block["end"] = _instant_block(grasp, snaps[-1])
    block["summary"] = {
        "snapshots": len(snaps),
        "force_closure": sum(s.closure.force_closure for s in snaps),
        "manipulable": sum(s.properties.manipulable for s in snaps),
        "feasible": sum(s.instant.motion.feasible for s in snaps),
        "first_without_closure": _first(snaps, lambda s: not s.closure.force_closure),
        "first_not_manipulable": _first(snaps, lambda s: not s.properties.manipulable),
        "first_infeasible": _first(snaps, lambda s: not s.instant.motion.feasible),
        "min_closure_margin": min(s.closure.margin for s in snaps),
        "max_contact_gap": max(float(np.max(s.gap)) for s in snaps),
        "max_misalignment": max(float(np.max(s.misalignment)) for s in snaps),
        "max_rolling": max(float(np.max(np.linalg.norm(s.instant.relative[:, 3:5], axis=1))) for s in snaps),
        "error_estimate": None if tr.error_estimate is None else _max(tr.error_estimate),
    }
    block["table"] = f"{name}.manipulation.csv"
    return block, _manipulation_table(grasp, tr)


# -- synergies ----------------------------------------------------------------------

def synergies_block(spec: SynergiesSpec, name: str) -> tuple[dict, Table, list[str]]:
    """(the report's ``synergies`` block, the NAME.synergies.csv table: one row per posture of the set, its warnings).

    A set that does not vary has no eigenpostures: they are null, and so are ``explained`` and ``cumulative``.
    """
    hand = spec.hand
    syn = principal_synergies(spec.postures)
    k = spec.components
    C = spec.postures
    warns = ([] if syn.varies else [no_variation_message(syn)]) + limit_violations(hand, C, spec.names)
    lim = np.vstack([f.chain.limits for f in hand.fingers])

    def fit(q: FloatArray, j: int) -> tuple[FloatArray, FloatArray, FloatArray]:
        alpha = syn.coefficients(q, j)
        qh = syn.reconstruct(alpha, j)
        return alpha, qh, fingertip_errors(hand, q, qh)

    recon = []
    for j in range(1, syn.components.shape[1] + 1):
        errs = np.array([fit(q, j)[2] for q in C])
        qh = syn.project(C, j)
        recon.append({"synergies": j, "explained": float(syn.cumulative[j - 1]) if syn.varies else None,
                      "rms_joint_error": float(np.sqrt(np.mean((qh - C) ** 2))),
                      "mean_fingertip_error": float(np.mean(errs)), "max_fingertip_error": float(np.max(errs))})
    projections = []
    for pname, q in spec.projections:
        alpha, qh, e = fit(q, k)
        projections.append({
            "name": pname, "coefficients": _vec(alpha), "joints": _vec(q), "approximation": _vec(qh),
            "rms_joint_error": float(np.sqrt(np.mean((qh - q) ** 2))),
            "fingertip_errors": dict(zip(hand.finger_names, e.tolist())), "max_fingertip_error": float(np.max(e)),
            "within_limits": bool(np.all((qh >= lim[:, 0]) & (qh <= lim[:, 1]))),
        })
    cols = ["posture", *(f"alpha_{j + 1}" for j in range(k)), "rms_joint_error",
            *(f"fingertip_error_{f}" for f in hand.finger_names), "max_fingertip_error"]
    rows = []
    for pname, q in zip(spec.names, C):
        alpha, qh, e = fit(q, k)
        rows.append(dict(zip(cols, [pname, *alpha, float(np.sqrt(np.mean((qh - q) ** 2))), *e, float(np.max(e))])))
    block = {
        "hand": {"name": hand.name, "file": spec.hand_path},
        "postures": spec.postures_path,
        "samples": syn.samples,
        "joints": list(hand.joint_names),
        "components": k,
        "mean": _vec(syn.mean),
        "eigenpostures": [_vec(chop(e)) if syn.varies else None for e in syn.components[:, :k].T],
        "variance": _vec(syn.variances),
        "explained": _vec(syn.explained) if syn.varies else [None] * syn.variances.size,
        "cumulative": _vec(syn.cumulative) if syn.varies else [None] * syn.variances.size,
        "reconstruction": recon,
        "projections": projections,
        "table": f"{name}.synergies.csv",
    }
    return block, Table(cols, rows), warns


# -- the report -------------------------------------------------------------------

def run(spec: KinematicsSpec, *, command: str = "kinematics", seed: int | None = None) -> SystemResult:
    """The result of a kinematics spec: its report and a table per trajectory (``seed`` is unused)."""
    report: dict = {
        "format": REPORT_FORMAT,
        "name": spec.name,
        "spec": spec.source.path,
        "system": "kinematics",
        "command": command,
        "status": "ok",
        "warnings": list(spec.warnings),
    }
    tables: dict[str, Table] = {}
    for key, section, build in (("rolling", spec.rolling, rolling_block),
                                ("manipulation", spec.manipulation, lambda s, n: (*manipulation_block(s, n), [])),
                                ("synergies", spec.synergies, synergies_block)):
        if section is None:
            continue
        block, table, warns = build(section, spec.name)
        report[key] = block
        report["warnings"].extend(warns)
        if table is not None:
            tables[key] = table
    return SystemResult(report, tables)
