#!/usr/bin/env python3
"""Contact-sampling speed: ray engines, and the whole candidate pipeline on one core.

    python benchmarks/sampling.py [--candidates 10000] [--fallback-draws 300]

1. Antipodal sampling rate on the shipped 10k-face mug (meshes/mug.ply) with
   embree (embreex) and with trimesh's fallback intersector, as candidates per
   second and their ratio, measured in the same run (the first call of each
   engine builds its acceleration structure and is not timed).
2. The pipeline of ``analyze`` for N two-finger (soft) antipodal candidates:
   sampled, collision-checked with python-fcl (8 mm fingertips), force
   closure decided and scored, the best 100 kept, with the time of each stage,
   candidates per second and peak memory (tracemalloc peak of Python
   allocations and the process's maximum resident set). The ranking metric is
   ``min_singular``, scored with the candidates as one stack (goal: closure
   and score of 10,000 in under 1 s; benchmarks/stack.py compares it with
   the per-candidate path), then ``epsilon_l1``: a compiled expanding
   polytope per candidate that can rank among the best 100 (upper bounds
   from support values leave out the rest), and, on a tenth of the
   candidates, with every candidate measured.
3. The same pipeline with the parallel-jaw gripper (hands/parallel-jaw.yaml):
   candidates per second without and with the approach check (jaw inverse
   kinematics, then the housing, jaw plates and open pads checked with
   python-fcl at up to 8 approach angles, at the grasp pose and 5 poses backed
   off 5 cm), and their ratio, in the same run.
"""
from __future__ import annotations

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):  # one core, as promised
    os.environ.setdefault(_v, "1")

import argparse  # noqa: E402
import resource  # noqa: E402
import time  # noqa: E402
import tracemalloc  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from graspcli.hands.gripper import gripper  # noqa: E402
from graspcli.quality import METRICS, QualityContext  # noqa: E402
from graspcli.sampling.approach import ApproachChecker  # noqa: E402
from graspcli.sampling.collision import FingertipChecker  # noqa: E402
from graspcli.quality.stack import candidate_score  # noqa: E402
from graspcli.sampling.pipeline import (  # noqa: E402
    CandidateBatch,
    ContactSpec,
    SamplingRequest,
    sample_candidates,
    select_grasps,
)
from graspcli.sampling.samplers import antipodal_candidates  # noqa: E402
from graspcli.sampling.surfaces import MeshSurface  # noqa: E402
from graspcli.spec.hand import load_hand  # noqa: E402
from graspcli.spec.meshes import load_mesh  # noqa: E402
from graspcli.wrench.system import WrenchSystem  # noqa: E402

MUG = Path(__file__).resolve().parent.parent / "meshes" / "mug.ply"
HAND = Path(__file__).resolve().parent.parent / "hands" / "parallel-jaw.yaml"


def rate(surface, draws: int, seed: int = 0) -> tuple[float, int]:
    """(candidates per second, candidates found) of the antipodal sampler over ``draws`` first contacts."""
    surface.body.first_hits(np.zeros((1, 3)), np.ones((1, 3)), engine=surface.ray_engine)  # build the BVH first
    t0 = time.perf_counter()
    c = antipodal_candidates(surface, np.random.default_rng(seed), draws, 2, 0.6, max_draws=draws)
    dt = time.perf_counter() - t0
    return c.n / dt, c.n


def pipeline(body, n: int, metric: str, keep: int = 100, measure_all: bool = False) -> dict:
    surface = MeshSurface(body)
    request = SamplingRequest("antipodal", 2, n, keep, 0, 0.008)
    contact = ContactSpec("soft", 0.6, 0.004)
    com, lam = body.centroid, body.max_distance(body.centroid)
    w = np.array([0, 0, -0.35 * 9.81, 0, 0, 0])

    def system_of(contacts):
        return WrenchSystem(contacts, w, com, lam)

    def score(system):
        return METRICS[metric](QualityContext(system, 8, True))

    # the CLI's path: candidates scored as one stack where the metric is a function of the singular values
    stacked = candidate_score(metric, contact.model, contact.mu, contact.mu_torsion, 8)
    if measure_all:  # every candidate's value, none left out for ranking below the best `keep`
        batch = CandidateBatch(com, lam, lambda Gr, sv, keep: stacked(Gr, sv))
    else:
        batch = CandidateBatch(com, lam, stacked)
    times = {}
    t0 = time.perf_counter()
    cands = sample_candidates(surface, request, contact)
    times["sample"] = time.perf_counter() - t0
    t1 = time.perf_counter()
    FingertipChecker(surface.collision_geometry(), request.finger_radius).collision_free(cands.points, cands.tip_normals)
    times["collision"] = time.perf_counter() - t1
    t2 = time.perf_counter()
    sel = select_grasps(surface, request, contact, system_of, score, True, batch=batch)
    times["total"] = time.perf_counter() - t2
    times["closure+score"] = times["total"] - times["sample"] - times["collision"]
    # tracemalloc slows Python several-fold: the peak is taken in a second, untimed run
    tracemalloc.start()
    select_grasps(surface, request, contact, system_of, score, True, batch=batch)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return {"times": times, "counts": sel.counts, "peak_mib": peak / 2**20}


def gripper_pipeline(body, n: int, with_approach: bool) -> dict:
    """The pipeline for the parallel-jaw gripper's pads, with or without its approach check."""
    hand, _ = load_hand(HAND)
    f = hand.fingers[0]
    surface = MeshSurface(body)
    request = SamplingRequest("antipodal", 2, n, 100, 0, f.radius)
    contact = ContactSpec(f.model, f.mu, f.mu_torsion)
    com, lam = body.centroid, body.max_distance(body.centroid)
    w = np.array([0, 0, -0.35 * 9.81, 0, 0, 0])
    approach = ApproachChecker(gripper(hand), surface.collision_geometry()) if with_approach else None
    t0 = time.perf_counter()
    sel = select_grasps(surface, request, contact, lambda cs: WrenchSystem(cs, w, com, lam),
                        lambda system: METRICS["min_singular"](QualityContext(system, 8, True)), True, approach=approach)
    return {"seconds": time.perf_counter() - t0, "counts": sel.counts}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--candidates", type=int, default=10000)
    ap.add_argument("--fallback-draws", type=int, default=2000)
    ap.add_argument("--approach-candidates", type=int, default=2000)
    args = ap.parse_args()
    body = load_mesh(MUG, 1.0)
    print(f"mesh: {MUG.name}, {len(body.mesh.faces)} faces; one thread per BLAS")
    print()
    print("1. antipodal sampling rate")
    print(f"{'engine':<10} {'draws':>8} {'found':>8} {'candidates/s':>14} {'ratio':>8}")
    r_tri, n_tri = rate(MeshSurface(body, ray_engine="triangle"), args.fallback_draws)
    r_emb, n_emb = rate(MeshSurface(body, ray_engine="embree"), 20000)
    print(f"{'triangle':<10} {args.fallback_draws:>8} {n_tri:>8} {r_tri:>14.1f} {1.0:>8.1f}")
    print(f"{'embree':<10} {20000:>8} {n_emb:>8} {r_emb:>14.1f} {r_emb / r_tri:>8.1f}")
    print()
    print("2. pipeline: two soft fingers, antipodal, 8 mm fingertips, keep 100")
    print(f"{'metric':<13} {'candidates':>10} {'sample s':>9} {'collide s':>10} {'closure+score s':>16} {'total s':>8} "
          f"{'cand/s':>8} {'closed':>7} {'peak MiB':>9}")
    pipeline(body, 200, "epsilon_l1")  # numba's import and the compiled hull kernels' load, outside the timing
    rows = (("min_singular", args.candidates, False), ("epsilon_l1", args.candidates, False),
            ("epsilon_l1*", max(1, args.candidates // 10), True))
    for label, n, every in rows:
        r = pipeline(body, n, label.rstrip("*"), measure_all=every)
        t = r["times"]
        print(f"{label:<13} {n:>10} {t['sample']:>9.3f} {t['collision']:>10.3f} {t['closure+score']:>16.3f} "
              f"{t['total']:>8.3f} {n / t['total']:>8.0f} {r['counts']['force_closure']:>7} {r['peak_mib']:>9.1f}")
    print("  * every candidate's ε measured (the path before ranking by bounds), on a tenth of the candidates")
    print()
    n = args.approach_candidates
    print(f"3. parallel-jaw gripper, {n} antipodal candidates, min_singular, keep 100")
    print(f"{'approach check':<16} {'total s':>8} {'cand/s':>8} {'reach rej':>10} {'approach rej':>13} {'closed':>7} {'ratio':>6}")
    base = None
    for label, r in (("without", gripper_pipeline(body, n, False)), ("with", gripper_pipeline(body, n, True))):
        rate_ = n / r["seconds"]
        base = base or rate_
        c = r["counts"]
        print(f"{label:<16} {r['seconds']:>8.3f} {rate_:>8.0f} {c.get('rejected_reach', 0):>10} {c.get('rejected_approach', 0):>13} "
              f"{c['force_closure']:>7} {rate_ / base:>6.2f}")
    print()
    print(f"process max resident set: {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MiB")


if __name__ == "__main__":
    main()
