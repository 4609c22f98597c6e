#!/usr/bin/env python3
"""Cost of contact-kinematics trajectories, per reported step, on one core.

    python benchmarks/kinematics.py [--repeat 3]

Each row times one shipped spec's section (best of ``--repeat`` runs, the
first run not timed: it imports and warms up), divided by the number of
steps the trajectory reports, with and without the step-doubling error
estimate. The baselines measured in the same run are the evaluations a step
is made of: one ``surface_geometry`` of a chart at one point, one contact's
Montana rates, and one exact-cone force-closure test of the grasp — so the
table says how many of each a reported step costs, whatever the machine.
"""
from __future__ import annotations

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):  # one core
    os.environ.setdefault(_v, "1")

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from graspcli.closure import force_closure  # noqa: E402
from graspcli.kinematics.montana import SurfacePair, contact_rates  # noqa: E402
from graspcli.spec import load_spec  # noqa: E402
from graspcli.systems.kinematics import manipulation_block, rolling_block  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
SPECS = ROOT / "specs" / "kinematics"


def best(fn, repeat: int) -> float:
    fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def per_call(fn, n: int) -> float:
    fn()
    t0 = time.perf_counter()
    for _ in range(n):
        fn()
    return (time.perf_counter() - t0) / n


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()

    roll = load_spec(SPECS / "sphere-on-plane.yaml").rolling
    pair = SurfacePair(roll.finger, roll.object)
    t_geom = per_call(lambda: roll.finger.geometry(roll.start[0:2]), 2000)
    t_rates = per_call(lambda: contact_rates(pair, roll.start, roll.profile.values[0]), 2000)
    manip = load_spec(SPECS / "three-finger-sphere-turn.yaml").manipulation
    block, _ = manipulation_block(manip, "x")
    from graspcli.contact.models import Contact
    from graspcli.wrench.system import WrenchSystem

    cs = tuple(Contact(c["position"], c["normal"], "point", 0.7) for c in block["start"]["contacts"])
    system = WrenchSystem(cs, np.zeros(6), np.zeros(3), manip.torque_length)
    t_fc = per_call(lambda: force_closure(system), 50)

    print(f"baselines: surface_geometry {t_geom * 1e6:.0f} µs, Montana rates of one contact {t_rates * 1e6:.0f} µs, "
          f"force closure (3 point contacts) {t_fc * 1e3:.2f} ms")
    print(f"{'spec':<34} {'estimate':>8} {'steps':>6} {'ms/step':>8} {'geometries':>11} {'closures':>9}")
    rows = []
    for name in ("sphere-on-plane", "sphere-on-sphere", "ellipsoid-on-torus"):
        sec = load_spec(SPECS / f"{name}.yaml").rolling
        for est in (False, True):
            s = dataclasses.replace(sec, error_estimate=est)
            steps = rolling_block(s, "x")[0]["integrator"]["steps"]
            rows.append((name, est, steps, best(lambda s=s: rolling_block(s, "x"), args.repeat) / steps))
    for name in ("three-finger-sphere-turn", "mls-scara-box-roll"):
        sec = load_spec(SPECS / f"{name}.yaml").manipulation
        for est in (False, True):
            s = dataclasses.replace(sec, error_estimate=est)
            steps = manipulation_block(s, "x")[0]["integrator"]["steps"]
            rows.append((name, est, steps, best(lambda s=s: manipulation_block(s, "x"), args.repeat) / steps))
    for name, est, steps, t in rows:
        print(f"{name:<34} {'yes' if est else 'no':>8} {steps:>6} {t * 1e3:>8.2f} {t / t_geom:>11.0f} {t / t_fc:>9.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
