"""Grasps: spec → wrench system → closure, quality, forces → report fields."""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from graspcli import REPORT_FORMAT
from graspcli.closure import force_closure
from graspcli.contact.models import Contact
from graspcli.errors import SpecError
from graspcli.forces import build_force_program, forces_block, solve
from graspcli.quality import QualityContext, RobustSettings, evaluate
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


def quality_context(spec: GraspSpec, system: WrenchSystem, fc=None, seed: int | None = None) -> QualityContext:
    """The analysis options of ``spec`` for ``system``; ``seed`` (``--seed``) overrides the spec's."""
    robust = spec.robust or RobustSettings()
    if seed is not None:
        robust = replace(robust, seed=int(seed))
    return QualityContext(
        system,
        spec.cone_edges,
        None if fc is None else fc.force_closure,
        None if fc is None else fc.internal_force,
        task_matrix=spec.task_matrix,
        task_wrenches=spec.task_wrenches,
        robust=robust,
        body=spec.body,
        seed=robust.seed,
    )


def analyze_contacts(spec: GraspSpec, system: WrenchSystem, *, command: str, grasp_id: int = 0, seed: int | None = None) -> dict:
    """One entry of the report's ``grasps`` list."""
    entry: dict = {"id": grasp_id, "contacts": [contact_record(c) for c in system.contacts]}
    if command == "analyze":
        fc = force_closure(system)
        entry["force_closure"] = fc.force_closure
        entry["closure_margin"] = fc.margin
        entry["certificate"] = fc.certificate()
        ctx = quality_context(spec, system, fc, seed)
        entry["quality"] = evaluate(spec.quality, ctx)
        if ctx.evidence():
            entry["quality_details"] = ctx.evidence()
    program = build_force_program(system, spec.forces.objective, fn_max=spec.forces.max_normal_force)
    entry["forces"] = forces_block(system, solve(program, spec.forces.method))
    return entry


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
        "grasps": [analyze_contacts(spec, system, command=command, seed=seed)],
        "warnings": list(spec.warnings),
    }
    if command == "analyze":
        report["quality_metrics"] = list(spec.quality)
        report["cone_edges"] = spec.cone_edges
    return report
