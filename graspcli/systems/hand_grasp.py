"""Grasps with a target hand: fingertips on contacts, hand limits in the force program,
MLS Table 5.4 properties, and the hardware profile.

:func:`place_hand` runs before the force distribution (it supplies the
joint-torque rows and fingertip force bounds of the one force program every
objective solves); :func:`attach_hand` runs after it and adds the report's
``hand`` and ``grasp_properties`` blocks and returns the profile (the
:class:`~graspcli.systems.result.SystemResult`'s ``profile``, written as
``NAME.profile.yaml``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspcli.closure import best_internal_force
from graspcli.forces.limits import joint_torque_limits, torque_map
from graspcli.hands.jacobian import contact_jacobian, fold_couplings, hand_jacobian
from graspcli.hands.placement import Placement, place, place_coupled
from graspcli.hands.properties import grasp_properties
from graspcli.geometry.se3 import rpy_from_matrix
from graspcli.hands.setpoints import FingerSetpoint, finger_setpoints
from graspcli.spec.records import HandGraspSpec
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
        if self.spec.hand.couplings:
            A, b, labels = self._actuated_torque_rows(shrink)
            fmax = np.array([self.finger_of(i).max_force for i in range(self.system.k)]) * shrink
            return {"ineq_A": A, "ineq_b": b, "ineq_labels": labels, "force_max": fmax}
        limits, names = {}, {}
        for pl in self.placements:
            t = pl.finger.chain.max_torques * shrink
            limits[pl.contact] = np.column_stack((-t, t))
            names[pl.contact] = pl.finger.joint_names
        A, b, labels = joint_torque_limits(self.system, self.jacobians, limits, names)
        fmax = np.array([self.finger_of(i).max_force for i in range(self.system.k)]) * shrink
        return {"ineq_A": A, "ineq_b": b, "ineq_labels": labels, "force_max": fmax}

    def _actuated_torque_rows(self, shrink: float):
        """Rows ``A x ≤ b`` for |τ_a| ≤ max_torque on every actuated joint the placed fingers move.

        τ_a = Σ_i E_iᵀ T_i x (T_i the contact's torque map over its finger's
        joints, :func:`graspcli.forces.limits.torque_map`): a coupled joint's
        torque is carried by its master, times the multiplier.
        """
        hand = self.spec.hand
        T = np.zeros((hand.dof, self.system.m))
        moved = np.zeros(hand.dof, dtype=bool)
        for pl in self.placements:
            E, _ = hand.coupling_map(pl.finger)
            T += E.T @ torque_map(self.system, pl.contact, self.jacobians[pl.contact])
            moved |= np.any(E != 0.0, axis=0)
        max_t = {j.name: j.max_torque for f in hand.fingers for j in f.chain.joints}
        rows, rhs, labels = [], [], []
        for a, name in enumerate(hand.actuated_names):
            if not moved[a] or not np.isfinite(max_t[name]):
                continue
            t = max_t[name] * shrink
            rows += [T[a], -T[a]]
            rhs += [t, t]
            labels += [f"{name} <= {t:g}", f"{name} >= {-t:g}"]
        if not rows:
            return np.zeros((0, self.system.m)), np.zeros(0), ()
        return np.array(rows), np.array(rhs), tuple(labels)

    def actuated_jacobian(self) -> tuple[FloatArray, tuple[str, ...]]:
        """J_h E (m × n_a) and its column names: the hand Jacobian over the actuated joints moved.

        Without couplings this is J_h itself over the placed fingers' joints.
        """
        Jh = hand_jacobian(self.system, self.jacobians)
        return fold_couplings(self.spec.hand, [pl.finger for pl in self.placements], Jh)

    def finger_of(self, contact: int):
        return self.placements[contact].finger

    def setpoints(self, x) -> list[FingerSetpoint]:
        return finger_setpoints(self.system, self.placements, self.jacobians, self.spec.object_pose, x, self.spec.hand)


def place_hand(spec: HandGraspSpec, system: WrenchSystem, placements: tuple[Placement, ...] | None = None) -> HandGrasp:
    """Put each finger on its contact (given joints or IK) and take its contact Jacobian.

    IK starts are seeded by the contact's index only, so a hand's joints never
    change with the run's sampling ``--seed``. ``placements`` already made
    (e.g. by a sampled grasp's approach check) are taken as they are.
    """
    if placements is None and spec.hand.couplings:
        hand = spec.hand
        placements, _ = place_coupled(hand, system.contacts, [hand.finger(n) for n in spec.fingers], spec.object_pose,
                                      spec.joints, seed=0)
    elif placements is None:
        hand = spec.hand
        placements = tuple(place(i, c, hand.finger(fname), spec.object_pose, q, seed=i)
                           for i, (c, fname, q) in enumerate(zip(system.contacts, spec.fingers, spec.joints)))
    jacobians = {pl.contact: contact_jacobian(pl, system.contacts[pl.contact], spec.object_pose) for pl in placements}
    return HandGrasp(spec, system, tuple(placements), jacobians)


def _finger_record(pl: Placement, hand=None) -> dict:
    lim = pl.finger.chain.limits
    margin = pl.position_margin
    extra = {}
    if hand is not None and hand.couplings:
        extra["coupled"] = [{"joint": c.joint, "mimics": c.master, "multiplier": c.multiplier, "offset": c.offset}
                            for n in pl.finger.joint_names if (c := hand.coupling(n)) is not None]
    return extra | {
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


def attach_hand(report: dict, entry: dict, hg: HandGrasp, command: str) -> dict:
    """Add the ``hand`` (and under analyze ``grasp_properties``) block to ``entry``; return the profile."""
    setpoints = describe_hand(entry, hg, command)
    return profile(report, entry, hg, setpoints)


def describe_hand(entry: dict, hg: HandGrasp, command: str) -> list[FingerSetpoint] | None:
    """Add the ``hand`` (and under analyze ``grasp_properties``) block to a grasp entry.

    Returns the set-points when the grasp is within every limit of the hand, else None.
    """
    spec = hg.spec
    block: dict = {"name": spec.hand.name, "file": spec.path, "dof": spec.hand.dof,
                   "fingers": [_finger_record(pl, spec.hand) for pl in hg.placements]}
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
        if spec.hand.couplings:
            rec["actuated_joints"] = list(sp.joint_names)
        rec.update({
            "joint_torques": chop(sp.joint_torques).tolist(),
            "torque_margin": sp.torque_margin.tolist(),
            "force_norm": sp.force_norm,
            "force_margin": sp.force_margin,
            "friction_margin": sp.friction_margin,
        })
    entry["hand"] = block
    if command == "analyze" and hg.reached:
        Jh, joints = hg.actuated_jacobian()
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
    doc = {
        "format": PROFILE_FORMAT,
        "name": report.get("name"),
        "spec": report.get("spec"),
        "hand": {"name": hand.name, "file": spec.path},
        "object_pose": None if object_pose is None else pose_record(object_pose),
        "joint_order": list(hand.actuated_names),
    }
    if hand.couplings:  # not commanded: each follows its master, θ = multiplier·θ_master + offset
        doc["coupled_joints"] = [{"joint": c.joint, "mimics": c.master, "multiplier": c.multiplier, "offset": c.offset}
                                 for c in hand.couplings]
    doc["units"] = {"length": "m", "angle": "rad", "force": "N", "moment": "N m", "torque": "N m (N for prismatic joints)"}
    doc["grasps"] = grasps
    return doc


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
            rec = {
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
            }
            if hand.couplings:
                rec["coupled"] = [{"joint": n, "mimics": m, "position": float(chop(np.array([v]))[0])}
                                  for n, m, _, _, v in sp.coupled]
            fingers.append(rec)
        grasp["fingers"] = fingers
        idle = [f.name for f in hand.fingers if f.name not in hg.spec.fingers]
        grasp["idle_fingers"] = idle
        grasp["joint_positions"] = [float(by_joint[n][0]) if n in by_joint else None for n in hand.actuated_names]
        grasp["joint_torques"] = [float(by_joint[n][1]) if n in by_joint else 0.0 for n in hand.actuated_names]
    return grasp
