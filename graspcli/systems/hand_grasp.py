"""Grasps with a target hand: fingertips on contacts, hand limits in the force program,
MLS Table 5.4 properties, and the hardware profile.

:func:`place_hand` runs before the force distribution (it supplies the
joint-torque rows and fingertip force bounds of the one force program every
objective solves); :func:`attach_hand` runs after it and adds the report's
``hand`` and ``grasp_properties`` blocks and the profile the batch runner
writes as ``NAME.profile.yaml``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspcli.closure import best_internal_force
from graspcli.forces.limits import joint_torque_limits
from graspcli.hands.jacobian import contact_jacobian, hand_jacobian
from graspcli.hands.placement import Placement, place
from graspcli.hands.properties import grasp_properties
from graspcli.hands.se3 import rpy_from_matrix
from graspcli.hands.setpoints import FingerSetpoint, finger_setpoints
from graspcli.spec.records import HandGraspSpec
from graspcli.systems import PROFILE_KEY
from graspcli.tol import LIMIT_BACKOFF, PLACEMENT_TOL, chop
from graspcli.typed import FloatArray
from graspcli.wrench.system import WrenchSystem

PROFILE_FORMAT = "graspcli-profile/1"


@dataclass(frozen=True)
class HandGrasp:
    """A grasp's contacts with the target hand's fingers on them."""

    spec: HandGraspSpec
    system: WrenchSystem
    placements: tuple[Placement, ...]
    jacobians: dict[int, FloatArray]

    @property
    def problems(self) -> list[str]:
        """Why the hand cannot take this grasp at all (kinematics), one line each."""
        out = []
        for pl in self.placements:
            if not pl.reached:
                how = "inverse kinematics within its joint limits gets" if pl.source == "ik" else "its given joints put its fingertip"
                out.append(f"finger {pl.finger.name!r} cannot reach contacts[{pl.contact}]: {how} "
                           f"{pl.residual:.3g} m from it (tolerance {PLACEMENT_TOL:g} m)")
        return out

    @property
    def reached(self) -> bool:
        return not self.problems

    def force_limits(self) -> dict | None:
        """Keyword arguments of ``build_force_program``: τ rows and force bounds (None if unreached).

        Both are shrunk by LIMIT_BACKOFF so that a solution at a limit stays
        inside the true limit the profile checks.
        """
        if not self.reached:
            return None
        shrink = 1.0 - LIMIT_BACKOFF
        limits, names = {}, {}
        for pl in self.placements:
            t = pl.finger.chain.max_torques * shrink
            limits[pl.contact] = np.column_stack((-t, t))
            names[pl.contact] = pl.finger.joint_names
        A, b, labels = joint_torque_limits(self.system, self.jacobians, limits, names)
        fmax = np.array([self.finger_of(i).max_force for i in range(self.system.k)]) * shrink
        return {"ineq_A": A, "ineq_b": b, "ineq_labels": labels, "force_max": fmax}

    def finger_of(self, contact: int):
        return self.placements[contact].finger

    def setpoints(self, x) -> list[FingerSetpoint]:
        return finger_setpoints(self.system, self.placements, self.jacobians, self.spec.object_pose, x)


def place_hand(spec: HandGraspSpec, system: WrenchSystem, placements: tuple[Placement, ...] | None = None) -> HandGrasp:
    """Put each finger on its contact (given joints or IK) and take its contact Jacobian.

    IK starts are seeded by the contact's index only, so a hand's joints never
    change with the run's sampling ``--seed``. ``placements`` already made
    (e.g. by a sampled grasp's approach check) are taken as they are.
    """
    if placements is None:
        hand = spec.hand
        placements = tuple(place(i, c, hand.finger(fname), spec.object_pose, q, seed=i)
                           for i, (c, fname, q) in enumerate(zip(system.contacts, spec.fingers, spec.joints)))
    jacobians = {pl.contact: contact_jacobian(pl, system.contacts[pl.contact], spec.object_pose) for pl in placements}
    return HandGrasp(spec, system, tuple(placements), jacobians)


def _finger_record(pl: Placement) -> dict:
    lim = pl.finger.chain.limits
    margin = pl.position_margin
    return {
        "finger": pl.finger.name,
        "contact": pl.contact,
        "joints": list(pl.finger.joint_names),
        "joint_positions": chop(pl.theta).tolist(),
        "source": pl.source,
        "ik_iterations": pl.iterations,
        "placement_residual": pl.residual,
        "reached": pl.reached,
        "position_limits": [[_finite(lo), _finite(hi)] for lo, hi in lim],
        "position_margin": [_finite(v) for v in margin],
    }


def _finite(v: float) -> float | None:
    return float(v) if np.isfinite(v) else None


def attach_hand(report: dict, entry: dict, hg: HandGrasp, command: str) -> None:
    """Add the ``hand`` (and under analyze ``grasp_properties``) block and the profile."""
    setpoints = describe_hand(entry, hg, command)
    report[PROFILE_KEY] = profile(report, entry, hg, setpoints)


def describe_hand(entry: dict, hg: HandGrasp, command: str) -> list[FingerSetpoint] | None:
    """Add the ``hand`` (and under analyze ``grasp_properties``) block to a grasp entry.

    Returns the set-points when the grasp is within every limit of the hand, else None.
    """
    spec = hg.spec
    block: dict = {"name": spec.hand.name, "file": spec.path, "dof": spec.hand.dof,
                   "fingers": [_finger_record(pl) for pl in hg.placements]}
    forces = entry.get("forces") or {}
    setpoints: list[FingerSetpoint] = []
    problems = hg.problems
    if problems:
        status = "unreachable"
        block["message"] = "; ".join(problems) + " (forces ignore the hand's limits)"
    elif forces.get("status") == "optimal":
        x = np.asarray(forces["x"], dtype=float)
        setpoints = hg.setpoints(x)
        viol = [v for sp in setpoints for v in sp.violations()]
        status = "feasible" if not viol else "limit_exceeded"
        if viol:
            block["message"] = "; ".join(viol)
        block["limits"] = {"torque_rows": len(hg.force_limits()["ineq_labels"]), "force_bounds": hg.system.k}
    elif forces.get("status") == "infeasible":
        status = "infeasible"
        block["message"] = ("no contact forces within the hand's torque, force and friction limits balance the load "
                            "(Farkas certificate in forces.certificate)")
    else:
        status = "failed"
        block["message"] = f"force distribution {forces.get('status')}: {forces.get('message', '')}".rstrip(": ")
    block["status"] = status
    block["feasible"] = status == "feasible"
    for rec, sp in zip(block["fingers"], setpoints):
        rec.update({
            "joint_torques": chop(sp.joint_torques).tolist(),
            "torque_margin": sp.torque_margin.tolist(),
            "force_norm": sp.force_norm,
            "force_margin": sp.force_margin,
            "friction_margin": sp.friction_margin,
        })
    entry["hand"] = block
    if command == "analyze" and hg.reached:
        Jh = hand_jacobian(hg.system, hg.jacobians)
        joints = tuple(n for pl in hg.placements for n in pl.finger.joint_names)
        props = grasp_properties(hg.system, Jh, best_internal_force(hg.system))
        entry["grasp_properties"] = props.report(joints, entry.get("force_closure"))
    return setpoints if status == "feasible" else None


def pose_record(g: FloatArray) -> dict:
    """``{position, rpy}`` of a (4, 4) pose [m, rad]."""
    return {"position": chop(g[:3, 3]).tolist(), "rpy": chop(rpy_from_matrix(g[:3, :3])).tolist()}


def profile(report: dict, entry: dict, hg: HandGrasp, setpoints: list[FingerSetpoint] | None) -> dict:
    """The hardware profile (contract §5) of one grasp; set-points only for a grasp within every limit."""
    return profile_document(report, hg.spec, hg.spec.object_pose, [profile_grasp(entry, hg, setpoints)])


def profile_document(report: dict, spec: HandGraspSpec, object_pose: FloatArray | None, grasps: list[dict]) -> dict:
    """The profile around its grasp records (:func:`profile_grasp`), ``object_pose`` that of the first."""
    hand = spec.hand
    return {
        "format": PROFILE_FORMAT,
        "name": report.get("name"),
        "spec": report.get("spec"),
        "hand": {"name": hand.name, "file": spec.path},
        "object_pose": None if object_pose is None else pose_record(object_pose),
        "joint_order": list(hand.joint_names),
        "units": {"length": "m", "angle": "rad", "force": "N", "moment": "N m",
                  "torque": "N m (N for prismatic joints)"},
        "grasps": grasps,
    }


def profile_grasp(entry: dict, hg: HandGrasp, setpoints: list[FingerSetpoint] | None, extra: dict | None = None) -> dict:
    """One grasp of the profile; ``extra`` keys (e.g. a sampled grasp's pose) follow its status."""
    hand = hg.spec.hand
    grasp: dict = {"id": entry.get("id", 0), "feasible": setpoints is not None, "status": entry["hand"]["status"]}
    grasp.update(extra or {})
    if setpoints is None:
        grasp["reason"] = entry["hand"].get("message", "")
    else:
        by_joint = {}
        fingers = []
        for sp in setpoints:
            for n, th, tau in zip(sp.joint_names, chop(sp.joint_positions), chop(sp.joint_torques)):
                by_joint[n] = (th, tau)
            fingers.append({
                "finger": sp.finger,
                "contact": sp.contact,
                "contact_name": hg.system.contacts[sp.contact].name,
                "joints": list(sp.joint_names),
                "joint_positions": chop(sp.joint_positions).tolist(),
                "joint_torques": chop(sp.joint_torques).tolist(),
                "force": {"object_frame": chop(sp.force_object).tolist(), "fingertip_frame": chop(sp.force_fingertip).tolist()},
                "moment": {"object_frame": chop(sp.moment_object).tolist(), "fingertip_frame": chop(sp.moment_fingertip).tolist()},
                "margins": {
                    "torque": sp.torque_margin.tolist(),
                    "force": sp.force_margin,
                    "friction": sp.friction_margin,
                    "friction_use": sp.friction_use,
                    "joint_position": [_finite(v) for v in sp.position_margin],
                },
            })
        grasp["fingers"] = fingers
        idle = [f.name for f in hand.fingers if f.name not in hg.spec.fingers]
        grasp["idle_fingers"] = idle
        grasp["joint_positions"] = [float(by_joint[n][0]) if n in by_joint else None for n in hand.joint_names]
        grasp["joint_torques"] = [float(by_joint[n][1]) if n in by_joint else 0.0 for n in hand.joint_names]
    return grasp
