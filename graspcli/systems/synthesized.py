"""``synthesis:`` specs: MLS §5.5 grasp synthesis, reported as the start and the synthesised grasp.

The object's chart (sphere and ellipsoid: MLS's ``(a cos u cos v, b cos u sin v,
c sin u)``; cylinder: the side, ``(r cos u, r sin u, v)``) or its mesh carries
the contacts; ψ is minimised from ``start`` (see :mod:`graspcli.synthesis`).
The report's ``grasps`` are the start (id 0) and the result (id 1), each
analysed like explicit contacts, as one stack
(:func:`graspcli.systems.contacts.analyze_stack`); ``synthesis`` holds the path.
"""
from __future__ import annotations

import numpy as np

from graspcli.contact.models import Contact, ContactModel
from graspcli.errors import SpecError
from graspcli.geometry.mesh import MeshBody
from graspcli.geometry.surface import body_chart, mesh_surface_geometry
from graspcli.quality.algebraic import psi
from graspcli.spec.records import GraspSpec
from graspcli.synthesis import synthesize_on_chart, synthesize_on_mesh
from graspcli.systems.contacts import analyze_stack, report_head, wrench_system
from graspcli.systems.result import SystemResult


def run(spec: GraspSpec, *, command: str = "analyze", seed: int | None = None) -> SystemResult:
    """The result of a ``synthesis:`` grasp spec (``seed`` only reaches robust metrics: synthesis is deterministic)."""
    y = spec.synthesis
    start = np.array(y.start, dtype=float)
    ref, lam = spec.center_of_mass, spec.torque_length
    d = spec.defaults
    model = ContactModel(d.model)
    body = spec.body
    found = body_chart(body)
    if found is not None:
        chart_name, chart = found
        uv0 = start if start.shape[1] == 2 else chart.coordinates(start)
        result = synthesize_on_chart(chart, uv0, ref, lam, max_iterations=y.max_iterations, tolerance=y.tolerance)
        start_g = chart.geometry(result.start.coordinates)
        start_points, start_normals = start_g.point, start_g.inward_normal
    elif isinstance(body, MeshBody):
        chart_name = "mesh"
        result = synthesize_on_mesh(body, start, ref, lam, max_iterations=y.max_iterations, tolerance=y.tolerance)
        q0, _, f0 = body.nearest_faces(start)
        m = body.mesh
        g0 = mesh_surface_geometry(m.vertices, m.faces, m.vertex_normals, body.shape_operators, f0, q0)
        start_points, start_normals = g0.point, g0.inward_normal
    else:
        raise SpecError(f"synthesis needs a smooth surface; got a {body.kind}", path=spec.source.path, field="object")

    def contacts(points, normals) -> tuple[Contact, ...]:
        return tuple(Contact(p, n, model, d.mu, d.mu_torsion) for p, n in zip(points, normals))

    final_points = result.final.points
    final_normals = result.normals
    report = report_head(spec, command)
    roles = (("start", start_points, start_normals), ("synthesized", final_points, final_normals))
    systems = [wrench_system(spec, contacts(pts, nrm)) for _, pts, nrm in roles]
    grasps = analyze_stack(spec, systems, command=command, seed=seed)
    for entry, system, (role, _, _) in zip(grasps, systems, roles):
        entry["role"] = role
        entry["psi"] = psi(system)
    report["grasps"] = grasps
    path = []
    for st in result.path:
        row = {"iteration": st.iteration, "psi": st.psi, "move": st.move, "positions": st.points.tolist()}
        if st.coordinates is not None:
            row["coordinates"] = st.coordinates.tolist()
        path.append(row)
    report["synthesis"] = {
        "surface": chart_name,
        "contact": {"model": d.model, "mu": d.mu, "mu_torsion": d.mu_torsion},
        "psi_start": result.start.psi,
        "psi": result.final.psi,
        "iterations": result.final.iteration,
        "reason": result.reason,
        "tolerance": y.tolerance,
        "path": path,
    }
    if result.reason not in ("converged",):
        report["warnings"].append(f"synthesis stopped ({result.reason}) at psi = {result.final.psi:.3g} after {result.final.iteration} iterations")
    return SystemResult(report)
