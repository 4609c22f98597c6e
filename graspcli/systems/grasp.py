"""Grasps: spec → wrench system → closure, quality, forces → report fields."""
from __future__ import annotations

import numpy as np

from graspcli import REPORT_FORMAT
from graspcli.closure import force_closure
from graspcli.contact.models import Contact
from graspcli.errors import SpecError
from graspcli.forces import build_force_program, forces_block, solve
from graspcli.forces.limits import joint_torque_limits, joint_torques
from graspcli.quality import QualityContext, evaluate
from graspcli.spec.records import GraspSpec
from graspcli.wrench.system import WrenchSystem


def external_wrench(spec: GraspSpec) -> np.ndarray:
    """w_ext = [m g ; c × m g] + task.wrench about the COM (so c = 0) [N, N·m]."""
    p = 3 if spec.planar else 6
    w = np.zeros(p)
    if spec.mass is not None:
        d = 2 if spec.planar else 3
        w[:d] = spec.mass * spec.gravity
    return w + spec.task_wrench


def wrench_system(spec: GraspSpec, contacts: tuple[Contact, ...]) -> WrenchSystem:
    """The grasp's wrench system: torques about the COM, λ from the spec."""
    return WrenchSystem(contacts, external_wrench(spec), spec.center_of_mass, spec.torque_length)


def contact_record(c: Contact) -> dict:
    out = {
        "position": c.position.tolist(),
        "normal": c.normal.tolist(),
        "model": c.model.value,
        "mu": c.mu,
        "mu_torsion": c.mu_torsion,
    }
    if c.name is not None:
        out["name"] = c.name
    return out


def analyze_contacts(spec: GraspSpec, system: WrenchSystem, *, command: str, grasp_id: int = 0) -> dict:
    """One entry of the report's ``grasps`` list."""
    entry: dict = {"id": grasp_id, "contacts": [contact_record(c) for c in system.contacts]}
    if command == "analyze":
        fc = force_closure(system)
        entry["force_closure"] = fc.force_closure
        entry["closure_margin"] = fc.margin
        entry["certificate"] = fc.certificate()
        ctx = QualityContext(system, spec.cone_edges, fc.force_closure)
        entry["quality"] = evaluate(spec.quality, ctx)
    program = force_program(spec, system)
    sol = solve(program, spec.forces.method)
    entry["forces"] = forces_block(system, sol)
    if spec.jacobians and sol.x is not None and sol.status == "optimal":
        torques = joint_torques(system, spec.jacobians, sol.x)
        entry["forces"]["joint_torques"] = [torques[i].tolist() if i in torques else None for i in range(system.k)]
    return entry


def torque_bands(spec: GraspSpec) -> list[float]:
    """Absolute activation band of every torque-limit row, in the row order of joint_torque_limits.

    ``forces.torque_band`` is a fraction of the joint's range (hi − lo); a
    one-sided limit uses |limit| instead, and a zero one-sided limit is
    always active.
    """
    frac = spec.forces.torque_band
    out = []
    for i in sorted(spec.torque_limits):
        for lo, hi in spec.torque_limits[i]:
            span = hi - lo if np.isfinite(lo) and np.isfinite(hi) else None
            for side in (hi, lo):
                if np.isfinite(side):
                    ref = span if span is not None else abs(side)
                    out.append(frac * ref if frac is not None and ref > 0 else np.inf)
    return out


def force_program(spec: GraspSpec, system: WrenchSystem):
    """The grasp's force program: objective, bounds, joint-torque limits (tau = J^T f) and LMI weights."""
    limits = {}
    if spec.torque_limits:
        A, b, labels = joint_torque_limits(system, spec.jacobians, spec.torque_limits)
        if A.shape[0]:
            limits = {"ineq_A": A, "ineq_b": b, "ineq_labels": labels, "ineq_band": torque_bands(spec)}
    f = spec.forces
    weights = {k: (None if getattr(f, k) is None else np.array(getattr(f, k), dtype=float)) for k in ("C", "Wp", "Wb")}
    return build_force_program(system, f.objective, fn_max=f.max_normal_force, **limits, **weights)


def run(spec: GraspSpec, *, command: str = "analyze", seed: int | None = None) -> dict:
    """The report body of a grasp spec (contract §4)."""
    if spec.contacts is None:
        raise SpecError(
            "contact sampling on the object's surface is not available in this version; give explicit contacts",
            path=spec.source.path,
            field="sampling",
        )
    system = wrench_system(spec, spec.contacts)
    report = {
        "format": REPORT_FORMAT,
        "name": spec.name,
        "spec": spec.source.path,
        "system": "grasp",
        "command": command,
        "status": "ok",
        "planar": spec.planar,
        "object": spec.body.describe(),
        "mass": spec.mass,
        "center_of_mass": spec.center_of_mass.tolist(),
        "torque_length": spec.torque_length,
        "external_wrench": system.external_wrench.tolist(),
        "grasps": [analyze_contacts(spec, system, command=command)],
        "warnings": list(spec.warnings),
    }
    if command == "analyze":
        report["quality_metrics"] = list(spec.quality)
        report["cone_edges"] = spec.cone_edges
    return report
