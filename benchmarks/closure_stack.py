#!/usr/bin/env python3
"""Force closure in the batched SOCP kernel against clarabel, in one run.

    python benchmarks/closure_stack.py [--grasps 80] [--repeats 5] [--agreement 2000] [--seed 0]

CPU time (time.process_time), medians of ``--repeats``, one BLAS thread.

1. Time per grasp of random force-closure grasps of a unit sphere (k = 4,
   point and soft contacts):

   - ``clarabel 1-by-1``: the one-at-a-time path before the kernel (rank by
     SVD, the margin program built and solved by clarabel, its internal
     force verified in closed form);
   - ``clarabel solves``: clarabel's solves alone on matrices built before
     the clock starts, plus the same verification: the floor of the stack
     before the kernel, which laid the programs out densely and still called
     clarabel per grasp;
   - ``kernel 1-by-1``: :func:`graspcli.closure.force_closure` per grasp (a
     stack of one in the kernel);
   - ``kernel stack``: :func:`graspcli.closure.stack.force_closure_stack`.

   Ratios are against ``clarabel 1-by-1``; every path builds the grasp maps
   of fresh copies of the systems, and the last lines repeat the first and
   the last path with the maps already built.
2. Agreement with clarabel over ``--agreement`` random grasps of several
   shapes (closure or not): verdicts, the largest and median |Δ closure_margin|,
   the largest difference of the internal force (∞-norm, in units of the mean
   normal force), how many reports' ``closure_margin`` and ``certificate``
   are equal at the report's 12 significant digits, and on how many closure
   grasps the kernel's margin is at least clarabel's (both are cone depths of
   feasible internal forces, so neither exceeds t*: the larger is the closer),
   and the largest and median difference of the separating wrench of the other
   grasps (∞-norm of two unit vectors: the kernel's dual against clarabel's
   separation program).
"""
from __future__ import annotations

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):  # one core, as promised
    os.environ.setdefault(_v, "1")

import argparse  # noqa: E402
import statistics  # noqa: E402

import numpy as np  # noqa: E402

from graspcli.closure import force_closure  # noqa: E402
from graspcli.closure.force_closure import (  # noqa: E402
    closure_from_margin,
    grasp_rank,
    margin_program,
    rank_deficient,
)
from graspcli.closure.stack import force_closure_stack  # noqa: E402
from graspcli.conic import solve_conic  # noqa: E402
from graspcli.conic.clarabel_ import CSC, solve_sparse  # noqa: E402
from graspcli.contact.models import Contact  # noqa: E402
from graspcli.report.jsonfmt import dumps_json  # noqa: E402
from graspcli.wrench.system import WrenchSystem  # noqa: E402
from timing import cpu  # noqa: E402  (benchmarks/timing.py, beside this script)


def clarabel_closure(s: WrenchSystem):
    """The one-at-a-time clarabel path: rank, margin program by clarabel, closed-form verification."""
    rank, sv, U = grasp_rank(s)
    if rank < s.p:
        return rank_deficient(s, rank, sv, U)
    return closure_from_margin(s, rank, sv, solve_conic(margin_program(s)))


def sphere_grasps(rng, count, k, model, closed_only=True):
    out = []
    while len(out) < count:
        p = rng.normal(size=(k, 3))
        p /= np.linalg.norm(p, axis=1)[:, None]
        cs = tuple(Contact(q, -q + 0.4 * rng.normal(size=3), model, rng.uniform(0.3, 0.8),
                           0.02 if model == "soft" else 0.0) for q in p)
        s = WrenchSystem(cs, np.array([0, 0, -1.0, 0, 0, 0]), np.zeros(3), 1.0)
        if not closed_only or clarabel_closure(s).force_closure:
            out.append(s)
    return out


def random_grasps(rng, model, k, count, planar=False):
    """Grasps of random contacts around the origin (closure or not), as the closure tests draw them."""
    d = 2 if planar else 3
    out = []
    for _ in range(count):
        p = rng.normal(size=(k, d))
        n = -p + 0.6 * rng.normal(size=(k, d))
        mt = rng.uniform(0.005, 0.03) if model == "soft" else 0.0
        cs = tuple(Contact(a, b, model, rng.uniform(0.2, 0.9), mt) for a, b in zip(p, n))
        out.append(WrenchSystem(cs, np.zeros(3 if planar else 6), np.zeros(d), rng.uniform(0.5, 2.0)))
    return out


def fresh(systems):
    """Copies without cached grasp maps, so every path pays for them."""
    return [WrenchSystem(s.contacts, s.external_wrench, s.reference_point, s.torque_length) for s in systems]


def timing_table(rng, n, repeats):
    print("1. force closure per grasp, random force-closure grasps, k = 4 (CPU us per grasp; ratio vs clarabel 1-by-1)")
    print(f"{'case':<9} {'grasps':>6} {'clarabel 1-by-1':>16} {'clarabel solves':>16} {'kernel 1-by-1':>14} "
          f"{'kernel stack':>13} {'verdicts':>9}")
    ready = []
    for model in ("point", "soft"):
        systems = sphere_grasps(rng, n, 4, model)
        force_closure_stack(systems[:1])  # compile (or load) the kernel before the clock starts
        ta, a = cpu(lambda: [clarabel_closure(s) for s in fresh(systems)], repeats)
        progs = [margin_program(s) for s in systems]
        mats = [(CSC(np.triu(pr.P)), pr.q, CSC(pr.A), pr.b, pr.cones) for pr in progs]

        def solves_only():
            out = []
            for s, (P, q, A, b, cones) in zip(fresh(systems), mats):
                rank, sv, _ = grasp_rank(s)
                out.append(closure_from_margin(s, rank, sv, solve_sparse(P, q, A, b, cones)))
            return out

        tb, _ = cpu(solves_only, repeats)
        tc, c = cpu(lambda: [force_closure(s) for s in fresh(systems)], repeats)
        td, d = cpu(lambda: force_closure_stack(fresh(systems)), repeats)
        agree = sum(x.force_closure == y.force_closure for x, y in zip(a, d))
        assert all(x.margin == y.margin for x, y in zip(c, d))  # one grasp alone = the same grasp in the stack
        cells = [f"{t / n * 1e6:7.0f} ({ta / t:4.1f}x)" for t in (ta, tb, tc, td)]
        print(f"{'4 ' + model:<9} {n:>6} {cells[0]:>16} {cells[1]:>16} {cells[2]:>14} {cells[3]:>13} "
              f"{agree:>5}/{n:<3}")
        # the grasp maps (wrench/system.py, ~half of the above) computed before the clock, as in a pipeline
        # that shares them with quality and forces
        ready.append((model, cpu(lambda: [clarabel_closure(s) for s in systems], repeats)[0],
                      cpu(lambda: force_closure_stack(systems), repeats)[0]))
    for model, ta, td in ready:
        print(f"{'4 ' + model:<9} {'maps ready:':>6} clarabel 1-by-1 {ta / n * 1e6:.0f}, kernel stack "
              f"{td / n * 1e6:.0f} ({ta / td:.1f}x)")


def agreement_table(rng, count):
    print()
    print(f"2. kernel (force_closure_stack) vs clarabel (one-at-a-time), {count} random grasps per shape")
    print(f"{'shape':<18} {'closure':>8} {'verdicts':>9} {'max|dm|':>9} {'med|dm|':>9} {'max|dx|':>9} "
          f"{'margin=12':>10} {'cert=12':>8} {'deeper':>7} {'fallbacks':>9} {'max|dv|':>9} {'med|dv|':>9}")
    for model, k, planar in (("point", 4, False), ("soft", 4, False), ("point", 3, False), ("soft", 3, False),
                             ("frictionless", 7, False), ("point", 3, True)):
        systems = random_grasps(rng, model, k, count, planar)
        ours = force_closure_stack(systems)
        dm, dx, dv, same_v, closed, m12, c12, fb, deeper = [], [], [], 0, 0, 0, 0, 0, 0
        for s, x in zip(systems, ours):
            y = clarabel_closure(s)
            same_v += x.force_closure == y.force_closure
            closed += y.force_closure
            fb += "solved by clarabel" in x.message
            m12 += dumps_json(x.margin) == dumps_json(y.margin)
            c12 += dumps_json(x.certificate()) == dumps_json(y.certificate())
            if x.force_closure and y.force_closure:
                dm.append(abs(x.margin - y.margin))
                deeper += x.margin >= y.margin  # both are depths of feasible points, so ≤ t*: larger is closer
                dx.append(float(np.max(np.abs(x.internal_force - y.internal_force))))
            elif x.separating_wrench is not None and y.separating_wrench is not None:
                dv.append(float(np.max(np.abs(x.separating_wrench - y.separating_wrench))))
        name = f"{k} {model}{' planar' if planar else ''}"
        mx = max(dm, default=0.0)
        md = statistics.median(dm) if dm else 0.0
        print(f"{name:<18} {closed:>8} {same_v:>5}/{count:<3} {mx:>9.1e} {md:>9.1e} {max(dx, default=0.0):>9.1e} "
              f"{m12:>10} {c12:>8} {deeper:>7} {fb:>9} {max(dv, default=0.0):>9.1e} "
              f"{statistics.median(dv) if dv else 0.0:>9.1e}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grasps", type=int, default=80)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--agreement", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    timing_table(rng, args.grasps, args.repeats)
    if args.agreement:
        agreement_table(rng, args.agreement)


if __name__ == "__main__":
    main()
