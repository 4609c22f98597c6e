"""Legged robots: stance spec → wrench system → force program → report fields.

The feet are contacts in the world frame and the body's COM is the torque
reference point, so the foot forces are a grasp of the body by the ground
(MLS §5.6): the same wrench system, exact cones, force programs, solvers and
certificates as a grasp. Joint-torque limits τ = Jᵀf are linear limits
(:mod:`graspcli.forces.limits`); the optional 4-facet pyramid is the exact
program plus facet rows (:mod:`graspcli.forces.pyramid`).
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from graspcli import REPORT_FORMAT
from graspcli.closure import force_closure
from graspcli.closure.stack import force_closure_stack
from graspcli.contact.blocks import cone_violation
from graspcli.contact.cones import friction_use
from graspcli.forces import build_force_program, forces_block, solve
from graspcli.forces.limits import joint_torque_limits, joint_torques
from graspcli.forces.patches import surface_forces
from graspcli.forces.program import ForceProgram, with_friction_margin
from graspcli.forces.pyramid import pyramid_system
from graspcli.forces.solution import ForceSolution
from graspcli.geometry.support import has_gravity, support_polygon
from graspcli.spec.legged import Leg, LeggedSpec
from graspcli.systems.contacts import contact_record, external_wrench, solve_by_method
from graspcli.systems.result import SystemResult
from graspcli.tol import chop
from graspcli.wrench.system import WrenchSystem


def stance_system(spec: LeggedSpec) -> WrenchSystem:
    """The stance's wrench system: feet in the world frame, torques about the COM.

    λ (for the solver's row scaling and closure margins) is the largest
    distance from the COM to a foot [m].
    """
    reach = max(float(np.linalg.norm(f.position - spec.center_of_mass)) for f in spec.feet)
    return WrenchSystem(spec.feet, external_wrench(spec), spec.center_of_mass, reach if reach > 0 else 1.0)


def _legs(spec: LeggedSpec, with_limits: bool) -> dict[int, Leg]:
    """Feet with a leg (and, with ``with_limits``, torque limits), by foot index."""
    return {i: leg for i, leg in enumerate(spec.legs) if leg is not None and (leg.torque_limits is not None or not with_limits)}


def stance_program(spec: LeggedSpec, system: WrenchSystem) -> ForceProgram:
    """The force program of a stance: bounds, joint-torque limits and, for ``cone: pyramid``, the facets."""
    limited = _legs(spec, with_limits=True)
    A, b, labels = joint_torque_limits(
        system,
        {i: leg.jacobian for i, leg in limited.items()},
        {i: leg.torque_limits for i, leg in limited.items()},
        {i: leg.joints for i, leg in limited.items()},
    )
    solve_on = with_friction_margin(system, spec.forces.friction_margin)
    if spec.forces.cone == "pyramid":
        solve_on, Ap, bp, lp = pyramid_system(solve_on)
        A, b, labels = np.vstack((A, Ap)), np.concatenate((b, bp)), labels + lp
    f = spec.forces
    return build_force_program(
        solve_on, f.objective, fn_min=f.min_normal_force, fn_max=f.max_normal_force,
        ineq_A=A if A.shape[0] else None, ineq_b=b if A.shape[0] else None, ineq_labels=labels,
    )


def stance_forces(spec: LeggedSpec, system: WrenchSystem, sol: ForceSolution) -> dict:
    """The report's top-level ``forces`` block: foot forces (world), joint torques, cone use."""
    block = forces_block(system, sol)  # cone use measured on the exact cones, whatever was solved
    block["cone"] = spec.forces.cone
    block.update(surface_forces(system, sol, spec.forces.friction_margin))
    if not (sol.ok and sol.x is not None):
        return block
    x = chop(sol.x)
    block["foot_forces"] = block["contact_forces"]
    blocks = system.blocks(x)
    if spec.forces.cone == "pyramid":
        viol = [cone_violation(c, xi) for c, xi in zip(system.contacts, blocks)]
        block["cone_violation"] = viol
        block["max_cone_violation"] = max(viol)
        block["tangential_ratio"] = [friction_use(c, xi, tangential_only=True) for c, xi in zip(system.contacts, blocks)]
    legs = _legs(spec, with_limits=False)
    if legs:
        tau = joint_torques(system, {i: leg.jacobian for i, leg in legs.items()}, x)
        block["torques"] = {system.contacts[i].name: chop(t).tolist() for i, t in tau.items()}
        block["torque_margins"] = {
            system.contacts[i].name: [
                None if leg.torque_limits is None or not np.isfinite(leg.torque_limits[j]).any()
                else float(min(tau[i][j] - leg.torque_limits[j, 0], leg.torque_limits[j, 1] - tau[i][j]))
                for j in range(len(leg.joints))
            ]
            for i, leg in legs.items()
        }
        block["joints"] = {system.contacts[i].name: list(leg.joints) for i, leg in legs.items()}
    return block


def run(spec: LeggedSpec, *, command: str = "optimize", seed: int | None = None) -> SystemResult:
    """The result of a legged spec (contract §4); ``analyze`` adds the stance's force closure."""
    system = stance_system(spec)
    sol = solve(stance_program(spec, system), spec.forces.method)
    fc = force_closure(system) if command == "analyze" else None
    return _result(spec, system, sol, fc, command)


def run_many(specs: Sequence[LeggedSpec], *, command: str = "optimize",
             seeds: Sequence[int | None] | None = None) -> list[SystemResult]:
    """``[run(s, command=command) for s in specs]``, the stances' forces and closure solved as stacks.

    The stance programs go through one :func:`graspcli.systems.contacts.solve_stack`
    call per ``forces.method`` (:func:`graspcli.systems.contacts.solve_by_method`) (the batched kernels solve each problem in its
    own lane) and, under ``analyze``, the stances through one
    :func:`graspcli.closure.force_closure_stack` call, so each result is the
    one :func:`run` gives for its spec alone. ``seeds`` is accepted for the
    dispatcher's signature: a stance has no sampling. Should the stacked pass
    raise, the specs are run one at a time, so the exception is the one the
    first failing spec raises under :func:`run`.
    """
    specs = list(specs)
    try:
        systems = [stance_system(spec) for spec in specs]
        programs = [stance_program(spec, system) for spec, system in zip(specs, systems)]
        sols = solve_by_method(programs, [spec.forces.method for spec in specs])
        closures = force_closure_stack(systems) if command == "analyze" else [None] * len(specs)
        return [_result(spec, system, sol, fc, command)
                for spec, system, sol, fc in zip(specs, systems, sols, closures)]
    except Exception:  # noqa: BLE001 - re-raised below by the spec that fails on its own
        return [run(spec, command=command) for spec in specs]


def _result(spec: LeggedSpec, system: WrenchSystem, sol: ForceSolution, fc, command: str) -> SystemResult:
    """The report of a stance from its system, force solution and (``analyze``) closure result."""
    report: dict = {
        "format": REPORT_FORMAT,
        "name": spec.name,
        "spec": spec.source.path,
        "system": "legged",
        "command": command,
        "status": "ok",
        "planar": spec.planar,
        "mass": spec.mass,
        "center_of_mass": spec.center_of_mass.tolist(),
        "gravity": spec.gravity.tolist(),
        "torque_length": system.torque_length,
        "external_wrench": system.external_wrench.tolist(),
        "feet": [contact_record(f) for f in system.contacts],  # a patch foot as its corners (forces.patches)
        "forces": stance_forces(spec, system, sol),
        "warnings": list(spec.warnings),
    }
    if has_gravity(spec.gravity):  # a direction for the support polygon (the picture's rule too)
        points = system.contacts  # the feet, or a patch foot's corners
        sp = support_polygon([f.position for f in points], spec.center_of_mass, spec.gravity)
        report["stability_margin"] = sp.margin
        report["support_polygon"] = [points[i].name for i in sp.vertices]
    else:
        report["stability_margin"] = None
        report["warnings"].append("no gravity: the static stability margin is undefined")
    if command == "analyze":
        report["closure"] = {"force_closure": fc.force_closure, "closure_margin": fc.margin, "certificate": fc.certificate()}
    return SystemResult(report)
