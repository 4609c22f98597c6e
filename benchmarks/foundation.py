"""Foundation timings: cold starts of the CLI and in-process time per grasp.

Run:  python benchmarks/foundation.py [--grasps 1000]

Prints the median wall time of ``graspcli --help``, ``graspcli validate`` and
``graspcli analyze`` on one shipped spec (fresh processes), and the median
in-process time per grasp of force closure, epsilon_l1 and one force solve
over random four-contact point grasps on a sphere.
"""
from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
SPEC = ROOT / "specs" / "mls-soft-box.yaml"


def cold(args: list[str], repeat: int = 7) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "graspcli", *args], check=False, capture_output=True)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def per_grasp(n: int) -> dict[str, float]:
    from graspcli.closure import force_closure
    from graspcli.contact import Contact
    from graspcli.forces import build_force_program, solve
    from graspcli.quality.wrench_space import epsilon_l1
    from graspcli.wrench import WrenchSystem

    rng = np.random.default_rng(0)
    systems = []
    for _ in range(n):
        p = rng.normal(size=(4, 3))
        p /= np.linalg.norm(p, axis=1, keepdims=True)
        cs = tuple(Contact(0.05 * q, -q, "point", 0.6) for q in p)
        systems.append(WrenchSystem(cs, np.array([0, 0, -2.943, 0, 0, 0]), np.zeros(3), 0.05))
    out = {}
    for name, fn in (
        ("force_closure", force_closure),
        ("epsilon_l1", lambda s: epsilon_l1(s, 8)),
        ("force solve (min_normal_sum, clarabel)", lambda s: solve(build_force_program(s, "min_normal_sum"))),
    ):
        fn(systems[0])  # warm imports
        ts = []
        for s in systems:
            t0 = time.perf_counter()
            fn(s)
            ts.append(time.perf_counter() - t0)
        out[name] = statistics.median(ts)
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--grasps", type=int, default=1000)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        rows = [
            ("graspcli --help (cold)", cold(["--help"])),
            ("graspcli validate, 1 spec (cold)", cold(["validate", "-q", str(SPEC)])),
            ("graspcli analyze, 1 spec (cold)", cold(["analyze", "-q", str(SPEC), "-o", d])),
        ]
    print(f"{'what':45s} {'median':>12s}")
    for what, t in rows:
        print(f"{what:45s} {t * 1e3:9.1f} ms")
    for what, t in per_grasp(a.grasps).items():
        print(f"{what + ' per grasp':45s} {t * 1e6:9.1f} µs")


if __name__ == "__main__":
    main()
