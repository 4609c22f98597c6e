#!/usr/bin/env python3
"""Batched grasp analysis: stacks against the one-grasp-at-a-time baseline, in one run.

    python benchmarks/stack.py [--grasps 200] [--specs 300] [--candidates 10000] [--repeats 3]

CPU time (time.process_time), medians of ``--repeats``, one BLAS thread.

1. Force closure of random force-closure grasps of a unit sphere (k = 4,
   point and soft): the baseline is :func:`graspcli.closure.force_closure`
   per grasp (clarabel margin program); ours is
   :func:`graspcli.closure.stack.force_closure_stack` over the stack. The
   column "same" says whether every verdict, margin and certificate is
   bit-identical.
2. ε (epsilon_l1, 8 edges) of the same grasps: the baseline is scipy's
   ConvexHull of the primitive wrenches (smallest facet offset); ours is the
   compiled expanding polytope on the same wrenches ("epsilon"), the metric
   per grasp with its primitives ("+prims", grasp maps cached), and
   ``evaluate_stack`` over the stack ("stack"), with the largest difference.
   Also volume_l1 against qhull's volume.
3. ``run_many`` of N explicit 4-point-contact specs (specs/cube-four-point.yaml
   with its contacts moved at random) against ``[run(s) for s in specs]``,
   and against the plain loop of the issue (clarabel closure + ConvexHull ε +
   clarabel force solve per grasp); no file writing.
4. 10,000 two-finger soft antipodal candidates on the shipped mug: closure
   and the ``min_singular`` score per candidate (the path before stacks,
   timed on a fifth of them) against the stacked path over all of them.
"""
from __future__ import annotations

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):  # one core, as promised
    os.environ.setdefault(_v, "1")

import argparse  # noqa: E402
from dataclasses import replace  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from scipy.spatial import ConvexHull  # noqa: E402

from graspcli.closure import force_closure  # noqa: E402
from graspcli.closure.stack import force_closure_stack  # noqa: E402
from graspcli.contact.models import Contact  # noqa: E402
from graspcli.quality import METRICS, QualityContext  # noqa: E402
from graspcli.quality import wrench_space as ws  # noqa: E402
from graspcli.quality.stack import evaluate_stack  # noqa: E402
from graspcli.wrench.system import WrenchSystem  # noqa: E402
from timing import cpu  # noqa: E402  (benchmarks/timing.py, beside this script)

ROOT = Path(__file__).resolve().parent.parent


def random_closed(rng, count, k, model):
    out = []
    while len(out) < count:
        p = rng.normal(size=(k, 3))
        p /= np.linalg.norm(p, axis=1)[:, None]
        cs = tuple(Contact(q, -q + 0.4 * rng.normal(size=3), model, rng.uniform(0.3, 0.8),
                           0.02 if model == "soft" else 0.0) for q in p)
        s = WrenchSystem(cs, np.array([0, 0, -1.0, 0, 0, 0]), np.zeros(3), 1.0)
        if force_closure(s).force_closure:
            out.append(s)
    return out


def fresh(systems):
    """Copies without cached grasp maps, so both sides pay for them."""
    return [WrenchSystem(s.contacts, s.external_wrench, s.reference_point, s.torque_length) for s in systems]


def closure_table(rng, n, repeats):
    print("1. force closure (clarabel margin SOCP per grasp vs the stack)")
    print(f"{'case':<10} {'grasps':>7} {'base us':>9} {'stack us':>9} {'ratio':>7} {'same':>5}")
    cases = {}
    for model in ("point", "soft"):
        systems = random_closed(rng, n, 4, model)
        cases[model] = systems
        tb, a = cpu(lambda: [force_closure(s) for s in fresh(systems)], repeats)
        ts, b = cpu(lambda: force_closure_stack(fresh(systems)), repeats)
        same = all(x.force_closure == y.force_closure and x.margin == y.margin and x.certificate() == y.certificate()
                   for x, y in zip(a, b))
        print(f"{'4 ' + model:<10} {n:>7} {tb / n * 1e6:>9.0f} {ts / n * 1e6:>9.0f} {tb / ts:>7.1f} {str(same):>5}")
    return cases


def epsilon_table(cases, repeats):
    print()
    print("2. wrench-space metrics (8 edges): scipy ConvexHull vs the compiled kernels")
    print(f"{'case':<10} {'metric':<10} {'qhull us':>9} {'ours us':>9} {'ratio':>7} {'max diff':>10}")
    for model, systems in cases.items():
        n = len(systems)
        W = [ws.primitive_wrenches(s, 8) for s in systems]

        def hull_eps():
            return [max(float((-ConvexHull(w).equations[:, -1]).min()), 0.0) for w in W]

        tb, a = cpu(hull_eps, repeats)
        ts, b = cpu(lambda: [ws.epsilon_of_primitives(w) for w in W], repeats)
        diff = max(abs(x - y) for x, y in zip(a, b))
        print(f"{'4 ' + model:<10} {'epsilon':<10} {tb / n * 1e6:>9.0f} {ts / n * 1e6:>9.0f} {tb / ts:>7.1f} {diff:>10.1e}")
        ts2, b2 = cpu(lambda: [METRICS["epsilon_l1"](QualityContext(s, 8)) for s in systems], repeats)
        print(f"{'':<10} {'+prims':<10} {tb / n * 1e6:>9.0f} {ts2 / n * 1e6:>9.0f} {tb / ts2:>7.1f} "
              f"{max(abs(x - y) for x, y in zip(a, b2)):>10.1e}")
        ts3, b3 = cpu(lambda: [v["epsilon_l1"] for v in evaluate_stack(["epsilon_l1"], [QualityContext(s, 8)
                                                                                         for s in systems])], repeats)
        print(f"{'':<10} {'stack':<10} {tb / n * 1e6:>9.0f} {ts3 / n * 1e6:>9.0f} {tb / ts3:>7.1f} "
              f"{max(abs(x - y) for x, y in zip(a, b3)):>10.1e}")
        tv, va = cpu(lambda: [ConvexHull(w).volume for w in W], repeats)
        tw, vb = cpu(lambda: [ws.hull_volume(w) for w in W], repeats)
        rel = max(abs(x - y) / x for x, y in zip(va, vb))
        print(f"{'':<10} {'volume_l1':<10} {tv / n * 1e6:>9.0f} {tw / n * 1e6:>9.0f} {tv / tw:>7.1f} {rel:>10.1e}")


def specs_table(rng, n, repeats):
    from graspcli.forces import solve
    from graspcli.spec import load_spec
    from graspcli.systems import grasp
    from graspcli.systems.contacts import force_program

    print()
    print(f"3. {n} explicit 4-point-contact specs (cube-four-point, contacts moved), analyze, no file writing")
    base = load_spec(ROOT / "specs" / "cube-four-point.yaml")
    specs = []
    for i in range(n):
        cs = tuple(replace(c, position=c.position + 0.002 * rng.normal(size=3), frame=None) for c in base.contacts)
        specs.append(replace(base, contacts=cs))

    def plain():
        for s in specs:
            system = grasp.wrench_system(s, s.contacts)
            force_closure(system)
            W = ws.primitive_wrenches(system, s.cone_edges)
            float((-ConvexHull(W).equations[:, -1]).min())
            solve(force_program(s, system), "clarabel")

    tp, _ = cpu(plain, repeats)
    tr, a = cpu(lambda: [grasp.run(s) for s in specs], repeats)
    tm, b = cpu(lambda: grasp.run_many(specs), repeats)
    from graspcli.report.jsonfmt import dumps_json

    same = all(dumps_json(x.report) == dumps_json(y.report) for x, y in zip(a, b))
    print(f"metrics: {', '.join(base.quality)}")
    print(f"{'path':<34} {'ms/grasp':>9} {'vs plain':>9}")
    print(f"{'plain loop (clarabel+qhull+SOCP)':<34} {tp / n * 1e3:>9.3f} {1.0:>9.2f}")
    print(f"{'run per spec':<34} {tr / n * 1e3:>9.3f} {tp / tr:>9.2f}")
    print(f"{'run_many':<34} {tm / n * 1e3:>9.3f} {tp / tm:>9.2f}   reports identical to run: {same}")


def candidates_table(n, repeats):
    from graspcli.quality.stack import candidate_score
    from graspcli.sampling.pipeline import CandidateBatch, ContactSpec, SamplingRequest, evaluate_candidates, sample_candidates
    from graspcli.sampling.surfaces import MeshSurface
    from graspcli.spec.meshes import load_mesh

    print()
    print(f"4. {n} two-finger soft antipodal candidates (mug), closure + min_singular score, collision excluded")
    body = load_mesh(ROOT / "meshes" / "mug.ply", 1.0)
    surface = MeshSurface(body)
    request = SamplingRequest("antipodal", 2, n, 100, 0, 0.008)
    contact = ContactSpec("soft", 0.6, 0.004)
    com, lam = body.centroid, body.max_distance(body.centroid)
    w = np.array([0, 0, -0.35 * 9.81, 0, 0, 0])
    cands = sample_candidates(surface, request, contact)

    class AllFree:  # collision checking is timed in benchmarks/sampling.py
        def collision_free(self, points, normals):
            return np.ones(points.shape[0], dtype=bool)

    def system_of(cs):
        return WrenchSystem(cs, w, com, lam)

    def score(s):
        return METRICS["min_singular"](QualityContext(s, 8, True))

    part = max(1, n // 5)
    tb, a = cpu(lambda: evaluate_candidates(cands, request, contact, system_of, score, AllFree(), 0, part), 1)
    batch = CandidateBatch(com, lam, candidate_score("min_singular", contact.model, contact.mu, contact.mu_torsion, 8))
    ts, b = cpu(lambda: evaluate_candidates(cands, request, contact, system_of, score, AllFree(), 0, n, batch=batch),
                repeats)
    head = b.closed[: len(a.closed)]
    same = head == a.closed
    diff = max((abs(x - y) / abs(x) for x, y in zip(a.scores, b.scores)), default=0.0)
    print(f"{'path':<22} {'candidates':>10} {'s':>8} {'us/cand':>8} {'ratio':>7}")
    print(f"{'per candidate':<22} {part:>10} {tb:>8.3f} {tb / part * 1e6:>8.0f} {1.0:>7.1f}")
    print(f"{'stacked':<22} {n:>10} {ts:>8.3f} {ts / n * 1e6:>8.0f} {(tb / part) / (ts / n):>7.1f}")
    print(f"closed {len(b.closed)}, screened {b.screened}; verdicts identical: {same}; scores max rel diff {diff:.1e}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grasps", type=int, default=200)
    ap.add_argument("--specs", type=int, default=300)
    ap.add_argument("--candidates", type=int, default=10000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    # compile (or load) the kernels before any timing
    warm = random_closed(rng, 2, 4, "point")
    ws.epsilon_l1(warm[0]), ws.volume_l1(warm[0]), ws.epsilon_linf(warm[0])
    cases = closure_table(rng, args.grasps, args.repeats)
    epsilon_table(cases, args.repeats)
    specs_table(rng, args.specs, args.repeats)
    candidates_table(args.candidates, args.repeats)


if __name__ == "__main__":
    main()
