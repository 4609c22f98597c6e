"""Grasp contacts → report entries: the helpers explicit, sampled and synthesised grasps share.

A unit of work hands its grasps over as a STACK of wrench systems:
:func:`analyze_stack` decides force closure for all of them
(:func:`graspcli.closure.stack.force_closure_stack`), evaluates the quality
metrics of all of them (:func:`graspcli.quality.stack.evaluate_stack`), then
builds and solves all their force programs (:func:`solve_stack`), and only
then writes one report entry per grasp. Batched implementations of those
three stages replace the loops without touching this module's callers.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from graspcli import REPORT_FORMAT
from graspcli.closure.stack import force_closure_stack
from graspcli.contact.models import Contact
from graspcli.forces import ForceProgram, ForceSolution, build_force_program, forces_block, solve, solve_batch
from graspcli.forces.methods import METHODS, default_method
from graspcli.forces.limits import joint_torque_limits, joint_torques
from graspcli.forces.patches import surface_forces
from graspcli.quality import QualityContext, RobustSettings
from graspcli.quality.stack import evaluate_stack
from graspcli.spec.records import GraspSpec
from graspcli.wrench.system import WrenchSystem, prime_grasp_maps


def external_wrench(spec: GraspSpec) -> np.ndarray:
    """w_ext = [m g ; c × m g] + task.wrench about the COM (so c = 0) [N, N·m]; shape (3,) planar, else (6,)."""
    p = 3 if spec.planar else 6
    w = np.zeros(p)
    if spec.mass is not None:
        d = 2 if spec.planar else 3
        w[:d] = spec.mass * spec.gravity
    return w + spec.task_wrench


def wrench_system(spec: GraspSpec, contacts: tuple[Contact, ...]) -> WrenchSystem:
    """The grasp's wrench system: torques about the COM, λ [m] from the spec."""
    return WrenchSystem(contacts, external_wrench(spec), spec.center_of_mass, spec.torque_length)


def contact_record(c: Contact) -> dict:
    """The report's record of one contact: position [m], inward normal [-], model, μ, μ_torsion [m]."""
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
        friction_margin=spec.forces.friction_margin,
        max_normal_force=spec.forces.max_normal_force,
    )


def solve_stack(programs: Sequence[ForceProgram], method: str | None) -> list[ForceSolution]:
    """Every program of a stack solved by ``method`` (the spec's ``forces.method``), in input order.

    A stacked method (``batched`` and the LMI kernels) solves the whole stack
    in one :func:`graspcli.forces.solve_batch` call: its kernels run each
    problem in its own lane, so every grasp gets exactly the solution of a
    single solve. With no method named, each program takes its default
    (:func:`graspcli.forces.methods.default_method`: ``batched`` for the SOCP
    objectives where its kernel takes the program, clarabel where it does
    not), and the programs of each default are solved together. A
    one-program method (clarabel, the closed forms) is a loop over
    :func:`graspcli.forces.solve`.
    """
    programs = list(programs)
    if not programs:
        return []
    if method is not None and METHODS.get(method) is not None and METHODS[method].stacked:
        return solve_batch(programs, method)
    if method is None:  # the default per objective: group the programs whose default is a stacked method
        out: list[ForceSolution | None] = [None] * len(programs)
        groups: dict[str, list[int]] = {}
        for i, prog in enumerate(programs):
            groups.setdefault(default_method(prog), []).append(i)
        for name, idx in groups.items():
            sols = solve_stack([programs[i] for i in idx], name)
            for i, sol in zip(idx, sols):
                out[i] = sol
        return out  # type: ignore[return-value]
    return [solve(program, method) for program in programs]


def solve_by_method(programs: Sequence[ForceProgram], methods: Sequence[str | None]) -> list[ForceSolution]:
    """``programs[i]`` solved by ``methods[i]`` (a spec's ``forces.method``), one :func:`solve_stack` per method."""
    out: list[ForceSolution | None] = [None] * len(programs)
    by_method: dict[str | None, list[int]] = {}
    for i, method in enumerate(methods):
        by_method.setdefault(method, []).append(i)
    for method, idx in by_method.items():
        for i, sol in zip(idx, solve_stack([programs[i] for i in idx], method)):
            out[i] = sol
    return out  # type: ignore[return-value]


@dataclass(frozen=True)
class GraspJob:
    """One grasp of a stack: its spec (options), wrench system, extra force limits and ``--seed``.

    ``limits`` are further keyword arguments of ``build_force_program`` (a
    hand's joint-torque rows and fingertip force bounds), or None.
    """

    spec: GraspSpec
    system: WrenchSystem
    limits: dict | None = None
    seed: int | None = None


def analyze_jobs(jobs: Sequence[GraspJob], *, command: str, ids: Sequence[int] | None = None) -> list[dict]:
    """The report's ``grasps`` entries of a stack of grasps, of one spec or of many.

    Force closure of all of them in one :func:`force_closure_stack` call,
    their quality in one :func:`evaluate_stack` call per metric list, their
    force programs in one :func:`solve_stack` call per force method; each
    stage groups the grasps by shape itself. ``ids[i]`` is entry i's ``id``
    (default i). Under ``analyze`` each entry holds force closure with its
    certificate and the quality metrics; under every command, the force
    distribution.
    """
    jobs = list(jobs)
    ids = list(range(len(jobs))) if ids is None else list(ids)
    prime_grasp_maps([job.system for job in jobs])  # every stage below reads them
    entries: list[dict] = [{"id": gid, "contacts": [contact_record(c) for c in job.system.contacts]}
                           for gid, job in zip(ids, jobs)]
    if command == "analyze":
        closures = force_closure_stack([job.system for job in jobs])
        contexts = [quality_context(job.spec, job.system, fc, job.seed) for job, fc in zip(jobs, closures)]
        qualities: list[dict | None] = [None] * len(jobs)
        by_names: dict[tuple[str, ...], list[int]] = {}
        for i, job in enumerate(jobs):
            by_names.setdefault(tuple(job.spec.quality), []).append(i)
        for names, idx in by_names.items():
            for i, quality in zip(idx, evaluate_stack(names, [contexts[i] for i in idx])):
                qualities[i] = quality
        for entry, fc, ctx, quality in zip(entries, closures, contexts, qualities):
            entry["force_closure"] = fc.force_closure
            entry["closure_margin"] = fc.margin
            entry["certificate"] = fc.certificate()
            entry["quality"] = quality
            if ctx.evidence():
                entry["quality_details"] = ctx.evidence()
    programs = [force_program(job.spec, job.system, job.limits) for job in jobs]
    solutions = solve_by_method(programs, [job.spec.forces.method for job in jobs])
    for entry, job, sol in zip(entries, jobs, solutions):
        system, spec = job.system, job.spec
        entry["forces"] = forces_block(system, sol)
        entry["forces"].update(surface_forces(system, sol, spec.forces.friction_margin))
        if spec.jacobians and sol.x is not None and sol.status == "optimal":
            torques = joint_torques(system, spec.jacobians, sol.x)
            entry["forces"]["joint_torques"] = [torques[i].tolist() if i in torques else None for i in range(system.k)]
    return entries


def analyze_stack(spec: GraspSpec, systems: Sequence[WrenchSystem], *, command: str, first_id: int = 0,
                  limits: Sequence[dict | None] | None = None, seed: int | None = None) -> list[dict]:
    """The report's ``grasps`` entries of a stack of grasps of one spec, ids ``first_id, first_id + 1, ...``.

    ``limits[i]`` are further keyword arguments of ``build_force_program``
    for grasp i (a hand's joint-torque rows and fingertip force bounds), or
    None; ``seed`` is the command line's ``--seed`` (robust metrics). See
    :func:`analyze_jobs`.
    """
    systems = list(systems)
    limits = list(limits) if limits is not None else [None] * len(systems)
    jobs = [GraspJob(spec, s, lim, seed) for s, lim in zip(systems, limits)]
    return analyze_jobs(jobs, command=command, ids=range(first_id, first_id + len(jobs)))


def analyze_contacts(spec: GraspSpec, system: WrenchSystem, *, command: str, grasp_id: int = 0,
                     limits: dict | None = None, seed: int | None = None) -> dict:
    """One entry of the report's ``grasps`` list: :func:`analyze_stack` of a stack of one."""
    return analyze_stack(spec, [system], command=command, first_id=grasp_id, limits=[limits], seed=seed)[0]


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


def force_program(spec: GraspSpec, system: WrenchSystem, limits: dict | None = None) -> ForceProgram:
    """The grasp's force program: objective, bounds, joint-torque limits (τ = Jᵀf) and LMI weights.

    Torque rows come from the contacts' own ``jacobian``/``torque_limits``
    and from ``limits`` (a target hand's rows and fingertip force bounds),
    stacked into one set of linear limits that every objective sees.
    """
    rows: list[tuple] = []
    if spec.torque_limits:
        A, b, labels = joint_torque_limits(system, spec.jacobians, spec.torque_limits)
        if A.shape[0]:
            rows.append((A, b, labels, torque_bands(spec)))
    extra = dict(limits or {})
    if extra.get("ineq_A") is not None and len(extra["ineq_b"]):
        rows.append((extra.pop("ineq_A"), extra.pop("ineq_b"), tuple(extra.pop("ineq_labels", ())),
                     [np.inf] * len(limits["ineq_b"])))
    for key in ("ineq_A", "ineq_b", "ineq_labels"):
        extra.pop(key, None)
    if rows:
        extra.update(ineq_A=np.vstack([r[0] for r in rows]), ineq_b=np.concatenate([r[1] for r in rows]),
                     ineq_labels=tuple(lab for r in rows for lab in r[2]),
                     ineq_band=np.concatenate([np.asarray(r[3], dtype=float) for r in rows]))
    f = spec.forces
    weights = {k: (None if getattr(f, k) is None else np.array(getattr(f, k), dtype=float)) for k in ("C", "Wp", "Wb")}
    return build_force_program(system, f.objective, fn_max=f.max_normal_force, friction_margin=f.friction_margin,
                               **extra, **weights)


def report_head(spec: GraspSpec, command: str) -> dict:
    """The report fields every grasp report shares (contract §4), before its grasps."""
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
        "external_wrench": external_wrench(spec).tolist(),
        "warnings": list(spec.warnings),
    }
    if command == "analyze":
        report["quality_metrics"] = list(spec.quality)
        report["cone_edges"] = spec.cone_edges
    return report
