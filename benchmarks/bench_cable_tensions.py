"""Tension distribution per pose over a workspace scan: improved closed form vs the exact programs.

Run from the project root:  python benchmarks/bench_cable_tensions.py [spec] [repeats]

Scans the spec's workspace grid (default: specs/eight-cable-crossed.yaml) once per
objective through the same scan as the cable system, and prints the time per pose
as a ratio to min_norm (clarabel QP) in the same run, with how many poses each
objective solved and at how many it failed although bounded tensions exist. Times
include building each pose's program (shown alone as "build only") and, where a
pose is infeasible, the exact program's Farkas certificate (the closed form asks
the exact program whenever it fails).

With a spec whose workspace asks for criteria (e.g. specs/cable-planar-capacity.yaml), it
also times the capacity margin over the scan (hyperplane shifting, all poses at once)
against deciding the same wrench-feasible workspace by one exact tension program per pose
and required wrench (solved as a batch), as a ratio of CPU times in the same run, and
counts the poses where the two verdicts differ.
"""
from __future__ import annotations

import dataclasses
import sys
import time

from graspcli.forces.workspace import grid_points, scan
from graspcli.spec import load_spec
from graspcli.systems.cable import system_at, tension_program

OBJECTIVES = (("min_norm", "min_norm"), ("min_sum", "min_normal_sum"), ("closed_form", "closed_form"))


def main(argv: list[str]) -> int:
    path = argv[1] if len(argv) > 1 else "specs/eight-cable-crossed.yaml"
    repeats = int(argv[2]) if len(argv) > 2 else 3
    spec = load_spec(path)
    if spec.workspace is None:
        print(f"{path}: no workspace grid to scan")
        return 1
    points = grid_points(spec.workspace)
    first = scan(points, lambda p: tension_program(spec, system_at(spec, p)))
    feasible_points = points[[pt.feasible for pt in first]]
    print(f"{path}: {len(points)} poses ({len(feasible_points)} wrench-feasible), best of {repeats}")
    for label, pts in (("all poses", points), ("wrench-feasible poses only", feasible_points)):
        table(spec, pts, repeats, label)
    print("missed: poses where bounded tensions exist but the objective's method found none")
    if spec.criteria is not None and "wrench_feasible" in spec.criteria.criteria:
        capacity_table(spec, repeats)
    return 0


def capacity_table(spec, repeats: int) -> None:
    """CPU time of the capacity margins of a criteria scan vs one tension program per pose and required wrench."""
    import numpy as np

    from graspcli.forces.workspace import is_feasible, solve_all
    from graspcli.systems.cable import (_feasible_tol, _system_pose, capacity_at, platform_wrench_at, scan_poses,
                                        tension_program)

    poses = scan_poses(spec)
    times = {"capacity margin": [], "tension programs": []}
    for _ in range(repeats):
        t0 = time.process_time()
        cm, slack = capacity_at(spec, poses)
        times["capacity margin"].append(time.process_time() - t0)
        t0 = time.process_time()
        g = platform_wrench_at(spec, poses.rotations) - spec.task_wrench[None, :]
        programs = [tension_program(spec, _system_pose(spec, poses.positions[n], poses.rotations[n], g[n] + e))
                    for n in range(len(g)) for e in spec.criteria.wrench_set]
        sols = solve_all(programs)
        times["tension programs"].append(time.process_time() - t0)
    by_lp = np.array([is_feasible(s) for s in sols]).reshape(len(g), -1).all(axis=1)
    by_margin = cm.margin >= -_feasible_tol(spec)
    base = float(np.median(times["tension programs"]))
    V = len(spec.criteria.wrench_set)
    print(f"-- wrench-feasible workspace over {V} required wrenches, {len(g)} poses (CPU, median of {repeats})")
    for name, ts in times.items():
        med = float(np.median(ts))
        print(f"{name:<18} {1e3 * med / len(g):8.3f} ms/pose {med / base:7.3f}")
    print(f"verdicts that differ: {int(np.count_nonzero(by_lp != by_margin))} of {len(g)}")


def table(spec, points, repeats: int, label: str) -> None:
    rows = []
    for name, program_objective in OBJECTIVES:
        s = dataclasses.replace(spec, objective=name, program_objective=program_objective)
        best = float("inf")
        for _ in range(repeats):
            t0 = time.perf_counter()
            result = scan(points, lambda p, s=s: tension_program(s, system_at(s, p)))
            best = min(best, time.perf_counter() - t0)
        solved = sum(pt.status == "optimal" for pt in result)
        feasible = sum(pt.feasible for pt in result)
        rows.append((name, best / len(points), solved, feasible - solved))
    t0 = time.perf_counter()
    for p in points:
        tension_program(spec, system_at(spec, p))
    build = (time.perf_counter() - t0) / len(points)
    base = rows[0][1]
    print(f"-- {label}")
    print(f"{'objective':<12} {'ms/pose':>8} {'ratio':>7} {'solved':>7} {'missed':>7}")
    for name, per, solved, missed in rows:
        print(f"{name:<12} {1e3 * per:8.3f} {per / base:7.2f} {solved:7d} {missed:7d}")
    print(f"{'(build only)':<12} {1e3 * build:8.3f} {build / base:7.2f}")


if __name__ == "__main__":
    sys.exit(main(sys.argv))
