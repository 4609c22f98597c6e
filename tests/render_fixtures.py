"""Reports for the picture tests, made by hand after CONTRACT §4.

The numbers in them are real: contact forces, foot forces and cable tensions
are solved with the project's own force programs, so a picture test draws
what a run would report. Only the report *layout* of systems not built in
this package yet (legged, cable, sampled grasps) is written here by hand:

- ``sampled_report``: a grasp report with many entries in ``grasps``, ranked
  by ``epsilon_l1``, with a ``sampling`` block (counts, finger radius);
- ``legged_report``: top-level ``forces`` with ``foot_forces`` (world frame),
  ``feet``, ``center_of_mass``, ``gravity``;
- ``cable_report``: ``cables``, ``pose``, ``forces.tensions``, ``workspace``
  {feasible, total} and the rows of ``NAME.workspace.csv``.
"""
from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from graspcli import REPORT_FORMAT
from graspcli.contact import Contact
from graspcli.forces import build_force_program, forces_block, solve
from graspcli.wrench import WrenchSystem

from conftest import SPECS


def write_report(folder: Path, report: dict, tables: dict | None = None) -> Path:
    """Write ``NAME.report.json`` (and ``NAME.<suffix>.csv`` tables) as a run would."""
    from graspcli.report import dumps_json

    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{report['name']}.report.json"
    path.write_text(dumps_json(report))
    for suffix, rows in (tables or {}).items():
        with open(folder / f"{report['name']}.{suffix}.csv", "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
    return path


def sampled_report(n: int = 9, finger_radius: float = 0.006) -> dict:
    """The cube of ``specs/cube-four-point.yaml`` with ``n`` grasps: the four side contacts
    moved up and down their faces, each analysed, ranked by epsilon_l1 (best first)."""
    from graspcli.spec import load_spec
    from graspcli.systems.contacts import analyze_contacts, external_wrench, wrench_system

    spec_path = SPECS / "cube-four-point.yaml"
    spec = load_spec(spec_path)
    rng = np.random.default_rng(7)
    entries, tried, not_closed = [], 0, 0
    while len(entries) < n:  # like a sampler: candidates until n force-closure grasps are found
        a, b, c, d = rng.uniform(-0.02, 0.02, size=4)
        contacts = (
            Contact([0.03, a, b], [-1, 0, 0], "point", 0.5),
            Contact([-0.03, -a + 0.3 * c, -b], [1, 0, 0], "point", 0.5),
            Contact([c, 0.03, d], [0, -1, 0], "point", 0.5),
            Contact([-c + 0.3 * a, -0.03, -d], [0, 1, 0], "point", 0.5),
        )
        entry = analyze_contacts(spec, wrench_system(spec, contacts), command="analyze", grasp_id=tried)
        tried += 1
        if not entry["force_closure"]:
            not_closed += 1
            continue
        entry["candidate"] = entry["id"]
        entry["rank_score"] = entry["quality"]["epsilon_l1"]
        entries.append(entry)
    entries.sort(key=lambda e: (-e["rank_score"], e["candidate"]))
    return {
        "format": REPORT_FORMAT,
        "name": "cube-sampled",
        "spec": str(spec_path),
        "system": "grasp",
        "command": "analyze",
        "status": "ok",
        "planar": False,
        "object": spec.body.describe(),
        "mass": spec.mass,
        "center_of_mass": spec.center_of_mass.tolist(),
        "torque_length": spec.torque_length,
        "external_wrench": external_wrench(spec).tolist(),
        "grasps": json.loads(json.dumps(entries)),
        "quality_metrics": list(spec.quality),
        "cone_edges": spec.cone_edges,
        "sampling": {"method": "surface", "fingers": 4, "candidates": tried, "keep": n, "seed": 7,
                     "finger_radius": finger_radius, "rank_metric": "epsilon_l1", "rank_order": "descending",
                     "counts": {"tried": tried, "rejected_collision": 0, "not_force_closure": not_closed,
                                "force_closure": n, "kept": n}},
        "warnings": [],
    }


def legged_report(com=(0.03, 0.01, 0.30), name: str = "quadruped-stand") -> dict:
    """A quadruped on flat ground, foot forces of least norm (contract §2.2 example)."""
    feet = [("FL", [0.20, 0.15, 0.0]), ("FR", [0.20, -0.15, 0.0]), ("HL", [-0.20, 0.15, 0.0]), ("HR", [-0.20, -0.15, 0.0])]
    mass, g = 12.0, np.array([0.0, 0.0, -9.81])
    com = np.asarray(com, dtype=float)
    contacts = tuple(Contact(p, [0, 0, 1], "point", 0.6, name=n) for n, p in feet)
    w = np.concatenate((mass * g, np.zeros(3)))
    system = WrenchSystem(contacts, w, com, 0.3)
    block = forces_block(system, solve(build_force_program(system, "min_norm", fn_max=200.0)))
    block["foot_forces"] = block.get("contact_forces")
    return {
        "format": REPORT_FORMAT, "name": name, "spec": "specs/not-shipped.yaml", "system": "legged",
        "command": "optimize", "status": "ok", "planar": False, "mass": mass, "center_of_mass": com.tolist(),
        "gravity": g.tolist(), "external_wrench": w.tolist(),
        "feet": [{"name": n, "position": p, "normal": [0.0, 0.0, 1.0], "model": "point", "mu": 0.6, "mu_torsion": 0.0}
                 for n, p in feet],
        "forces": json.loads(json.dumps(block)),
        "warnings": [],
    }


CABLE_ANCHORS = [[-1, -1, 2], [1, -1, 2], [1, 1, 2], [-1, 1, 2], [-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]]
CABLE_ATTACH = [[-0.1, -0.1, 0.05], [0.1, -0.1, 0.05], [0.1, 0.1, 0.05], [-0.1, 0.1, 0.05],
                [-0.1, -0.1, -0.05], [0.1, -0.1, -0.05], [0.1, 0.1, -0.05], [-0.1, 0.1, -0.05]]
T_MIN, T_MAX, MASS = 5.0, 60.0, 2.0


def cable_tensions(position: np.ndarray) -> tuple[dict, np.ndarray | None]:
    """Tensions of least norm at ``position`` (orientation fixed): cables as frictionless
    contacts pulling towards their anchors, bounded by [T_MIN, T_MAX]."""
    anchors = np.asarray(CABLE_ANCHORS, dtype=float)
    attach = position + np.asarray(CABLE_ATTACH, dtype=float)
    contacts = tuple(Contact(a, anc - a, "frictionless", 1.0) for a, anc in zip(attach, anchors))
    w = np.array([0.0, 0.0, -9.81 * MASS, 0.0, 0.0, 0.0])
    system = WrenchSystem(contacts, w, position, 0.15)
    sol = solve(build_force_program(system, "min_norm", fn_min=T_MIN, fn_max=T_MAX))
    block = forces_block(system, sol)
    t = np.asarray(block["normal_forces"]) if sol.status == "optimal" else None
    return block, t


def tension_margin(position: np.ndarray) -> float:
    """The largest s with T_MIN + s ≤ t ≤ T_MAX − s over all tensions t balancing the weight
    at ``position`` (a linear program); negative when no tensions within the bounds exist."""
    from scipy.optimize import linprog

    anchors = np.asarray(CABLE_ANCHORS, dtype=float)
    attach = position + np.asarray(CABLE_ATTACH, dtype=float)
    u = (anchors - attach) / np.linalg.norm(anchors - attach, axis=1, keepdims=True)
    A = np.vstack((u.T, np.cross(attach - position, u).T))  # (6, m) structure matrix
    w = np.array([0.0, 0.0, -9.81 * MASS, 0.0, 0.0, 0.0])
    m = len(u)
    # variables [t (m), s]: max s  s.t. A t = -w,  -t + s <= -T_MIN,  t + s <= T_MAX
    c = np.zeros(m + 1)
    c[-1] = -1.0
    A_ub = np.block([[-np.eye(m), np.ones((m, 1))], [np.eye(m), np.ones((m, 1))]])
    b_ub = np.concatenate((np.full(m, -T_MIN), np.full(m, T_MAX)))
    res = linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=np.hstack((A, np.zeros((6, 1)))), b_eq=-w,
                  bounds=[(None, None)] * (m + 1), method="highs")
    return float(res.x[-1]) if res.status == 0 else -1.0


def cable_report(grid: int = 5) -> tuple[dict, list[dict]]:
    """An eight-cable robot in a 2 m cube frame (contract §2.3) and its workspace rows."""
    pos = np.array([0.0, 0.0, 1.0])
    block, t = cable_tensions(pos)
    block["tensions"] = None if t is None else t.tolist()
    rows = []
    axis = np.linspace(-0.8, 0.8, grid)
    zs = np.linspace(0.3, 1.7, grid)
    for x in axis:
        for y in axis:
            for z in zs:
                margin = tension_margin(np.array([x, y, z]))
                ok = margin >= 0.0
                rows.append({"x": float(x), "y": float(y), "z": float(z), "feasible": "true" if ok else "false",
                             "status": "optimal" if ok else "infeasible", "tension_margin": margin if ok else ""})
    report = {
        "format": REPORT_FORMAT, "name": "eight-cable", "spec": "specs/not-shipped.yaml", "system": "cable",
        "command": "optimize", "status": "ok", "planar": False, "mass": MASS, "center_of_mass": [0.0, 0.0, 0.0],
        "pose": {"position": pos.tolist(), "rpy": [0.0, 0.0, 0.0]},
        "cables": [{"name": f"c{i + 1}", "anchor": a, "attachment": b, "min_tension": T_MIN, "max_tension": T_MAX}
                   for i, (a, b) in enumerate(zip(CABLE_ANCHORS, CABLE_ATTACH))],
        "forces": json.loads(json.dumps(block)),
        "workspace": {"feasible": sum(r["feasible"] == "true" for r in rows), "total": len(rows),
                      "table": "eight-cable.workspace.csv"},
        "warnings": [],
    }
    return report, rows


def planar_cable_report() -> tuple[dict, list[dict]]:
    """A planar four-cable robot in a 2 m square frame, and its workspace rows (x, y)."""
    anchors = np.array([[-1.0, 1.0], [1.0, 1.0], [1.0, -1.0], [-1.0, -1.0]])
    attach = np.array([[-0.1, 0.05], [0.1, 0.05], [0.1, -0.05], [-0.1, -0.05]])
    w = np.array([0.0, -9.81 * 1.5, 0.0])

    def solve_at(p):
        a = p + attach
        contacts = tuple(Contact(x, anc - x, "frictionless", 1.0) for x, anc in zip(a, anchors))
        system = WrenchSystem(contacts, w, p, 0.1)
        return forces_block(system, solve(build_force_program(system, "min_normal_sum", fn_min=5.0, fn_max=150.0)))

    block = solve_at(np.array([0.0, 0.2]))
    block["tensions"] = block.get("normal_forces")
    rows = []
    for x in np.linspace(-0.9, 0.9, 9):
        for y in np.linspace(-0.9, 0.9, 9):
            b = solve_at(np.array([x, y]))
            ok = b["status"] == "optimal"
            t = np.asarray(b.get("normal_forces") or [0.0])
            rows.append({"x": float(x), "y": float(y), "feasible": "true" if ok else "false",
                         "tension_margin": float(np.min(np.minimum(t - 5.0, 150.0 - t))) if ok else ""})
    report = {
        "format": REPORT_FORMAT, "name": "planar-four-cable", "spec": "", "system": "cable", "command": "optimize",
        "status": "ok", "planar": True, "mass": 1.5, "center_of_mass": [0.0, 0.0],
        "pose": {"position": [0.0, 0.2], "angle": 0.0},
        "cables": [{"name": n, "anchor": a.tolist(), "attachment": b.tolist(), "min_tension": 5.0, "max_tension": 150.0}
                   for n, a, b in zip(("upper-left", "upper-right", "lower-right", "lower-left"), anchors, attach)],
        "forces": json.loads(json.dumps(block)),
        "workspace": {"feasible": sum(r["feasible"] == "true" for r in rows), "total": len(rows)},
        "warnings": [],
    }
    return report, rows


def planar_legged_report() -> dict:
    """A planar two-footed stance (sagittal plane, gravity along −y)."""
    feet = [("front", [0.15, 0.0]), ("hind", [-0.15, 0.0])]
    com, mass, g = np.array([0.02, 0.25]), 5.0, np.array([0.0, -9.81])
    contacts = tuple(Contact(p, [0, 1], "point", 0.5, name=n) for n, p in feet)
    w = np.array([0.0, -9.81 * mass, 0.0])
    system = WrenchSystem(contacts, w, com, 0.3)
    block = forces_block(system, solve(build_force_program(system, "min_norm")))
    block["foot_forces"] = block.get("contact_forces")
    return {
        "format": REPORT_FORMAT, "name": "planar-biped", "spec": "", "system": "legged", "command": "optimize",
        "status": "ok", "planar": True, "mass": mass, "center_of_mass": com.tolist(), "gravity": g.tolist(),
        "feet": [{"name": n, "position": p, "normal": [0.0, 1.0], "model": "point", "mu": 0.5} for n, p in feet],
        "forces": json.loads(json.dumps(block)), "warnings": [],
    }
