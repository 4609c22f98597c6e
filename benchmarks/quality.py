"""Quality metrics: median time per grasp against a straightforward baseline, in one run.

    python benchmarks/quality.py                 # 1000 grasps per case for ε, 40 for the rest
    python benchmarks/quality.py --grasps 200 --slow-grasps 20
    python benchmarks/quality.py --volume       # the L1 volume's two hulls, 4 to 64 contacts

Random force-closure grasps of a unit sphere (contacts at random points,
normals tilted off the radius, μ ∈ [0.3, 0.8], λ = 1), k = 3, 4, 5 contacts,
point and soft. For each metric the table gives our median time per grasp,
the baseline's, their ratio (baseline / ours, > 1 means we are faster) and
the largest difference of the values where both compute the same number.

Baselines:

* ``epsilon_l1``: scipy ``ConvexHull`` over the primitive wrenches, the
  smallest facet offset (GraspIt!'s and Dex-Net's method without its per-facet QP).
* ``epsilon_linf``: ``ConvexHull`` over the Minkowski sum's vertices
  (built contact by contact, pruned to hull vertices at each step).
* ``task_l1`` (random SPD task matrix): the full hull's facets, min b_f/√(n_fᵀA⁻¹n_f).
* ``epsilon_l1_exact``: ``ConvexHull`` ε of a 32-edge linearisation (not
  the same number: the column "diff" is its error against the exact bracket).
* ``volume_linf``: qhull's volume (joggled: the Minkowski vertices of
  symmetric grasps are degenerate) of the Minkowski sum's vertices, built
  contact by contact and pruned to hull vertices at each step.
* ``robust_epsilon_l1`` (32 samples, σ_μ = 0.05, σ_p = 0.005, σ_n = 0.05):
  a ``ConvexHull`` ε per perturbed grasp, the structure of Dex-Net's robust ε.
* the rest have no competitor here; their own time is shown.
"""
from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
from scipy.spatial import ConvexHull

from graspcli.closure import force_closure
from graspcli.contact.models import Contact
from graspcli.geometry import Sphere
from graspcli.quality import METRICS, QualityContext, RobustSettings, evaluate
from graspcli.quality import wrench_space as ws
from graspcli.quality.robust import perturbed_systems
from graspcli.wrench.system import WrenchSystem


def random_grasps(rng, count, k, model):
    out = []
    while len(out) < count:
        p = rng.normal(size=(k, 3))
        p /= np.linalg.norm(p, axis=1)[:, None]
        cs = [Contact(q, -q + 0.4 * rng.normal(size=3), model, rng.uniform(0.3, 0.8), 0.02 if model == "soft" else 0.0) for q in p]
        s = WrenchSystem(cs, np.array([0, 0, -1.0, 0, 0, 0]), np.zeros(3), 1.0)
        fc = force_closure(s)
        if fc.force_closure:
            out.append((s, fc))
    return out


def timed(fn):
    t = time.perf_counter()
    v = fn()
    return time.perf_counter() - t, v


def hull_taskscale(s, A):
    from scipy.spatial import ConvexHull

    H = ConvexHull(ws.primitive_wrenches(s, 8))
    n, b = H.equations[:, :-1], -H.equations[:, -1]
    return max(float(np.min(b / np.sqrt(np.einsum("fi,ij,fj->f", n, np.linalg.inv(A), n)))), 0.0)  # origin outside: 0


def volume_paths(rng, contacts=(4, 8, 12, 16, 24, 32, 48, 64), grasps: int = 3) -> None:
    """The L1 volume's two hulls against each other, by size: where ``hull_volume`` changes path.

    Per contact count (point contacts, 8 edges: 8k points in 6-D), the median
    CPU time of the compiled beneath–beyond hull and of qhull's, their ratio,
    the largest relative difference of the volumes, and the path
    ``ws.hull_volume`` takes (``KERNEL_HULL_POINTS``).
    """
    from graspcli.quality import hull_kernel
    from graspcli.tol import CONVEX_RTOL, HULL_RANK_RTOL, VISIBLE_RTOL

    def cpu(fn):
        t = time.process_time()
        v = fn()
        return time.process_time() - t, v

    print(f"{'L1 volume, point contacts':28s} {'k':>3s} {'points':>6s} {'kernel ms':>10s} {'qhull ms':>10s} "
          f"{'qhull/kernel':>12s} {'rel diff':>9s}  path", flush=True)
    for k in contacts:
        tk, tq, diff = [], [], 0.0
        for s, _ in random_grasps(rng, grasps, k, "point"):
            W = np.ascontiguousarray(ws.primitive_wrenches(s, 8))
            idx, _ = hull_kernel.affine_basis(W, HULL_RANK_RTOL)
            vt = VISIBLE_RTOL * float(np.max(np.abs(W)))
            a, va = cpu(lambda: float(hull_kernel.hull_volume(W, idx, vt, max(10.0 * vt, CONVEX_RTOL * float(np.max(np.abs(W)))))))
            b, vb = cpu(lambda: ConvexHull(W).volume)
            tk.append(a), tq.append(b)
            diff = max(diff, abs(va - vb) / vb)
        n = 8 * k
        mk, mq = 1e3 * statistics.median(tk), 1e3 * statistics.median(tq)
        path = "kernel" if n <= ws.KERNEL_HULL_POINTS else "qhull"
        print(f"{'':28s} {k:3d} {n:6d} {mk:10.2f} {mq:10.2f} {mq / mk:12.2f} {diff:9.1e}  {path}", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grasps", type=int, default=1000, help="grasps per case for epsilon_l1")
    ap.add_argument("--slow-grasps", type=int, default=40, help="grasps per case for the other metrics")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--volume", action="store_true",
                    help="only the L1 volume's compiled hull against qhull's, from 4 to 64 contacts")
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    if args.volume:
        volume_paths(rng)
        return
    robust_settings = RobustSettings(samples=32, mu_sigma=0.05, position_sigma=0.005, normal_sigma=0.05, seed=1)
    L = rng.normal(size=(6, 6))
    A = L @ L.T + 0.5 * np.eye(6)
    print(f"{'metric':32s} {'model':6s} {'k':>2s} {'n':>5s} {'ours ms':>10s} {'base ms':>10s} {'ratio':>7s} {'max diff':>10s}", flush=True)

    def emit(row):
        name, model, k, n, ours, base, diff = row
        mo = 1e3 * statistics.median(ours)
        if base is None:
            print(f"{name:32s} {model:6s} {k:2d} {n:5d} {mo:10.3f} {'':>10s} {'':>7s} {'':>10s}", flush=True)
        else:
            mb = 1e3 * statistics.median(base)
            print(f"{name:32s} {model:6s} {k:2d} {n:5d} {mo:10.3f} {mb:10.3f} {mb / mo:7.1f} {diff:10.2e}", flush=True)

    for model in ("point", "soft"):
        for k in (3, 4, 5):
            grasps = random_grasps(rng, max(args.grasps, args.slow_grasps), k, model)
            # -- epsilon_l1 against a full hull
            ours, base, diff = [], [], 0.0
            for s, _ in grasps[: args.grasps]:
                W = ws.primitive_wrenches(s, 8)
                tb, vb = timed(lambda: ws.hull_epsilon(W))
                to, vo = timed(lambda: ws.epsilon_l1(s, 8))
                ours.append(to), base.append(tb)
                diff = max(diff, abs(vo - vb))
            emit(("epsilon_l1", model, k, len(ours), ours, base, diff))
            few = grasps[: args.slow_grasps]
            # -- epsilon_linf against the hull of the Minkowski vertices
            ours, base, diff = [], [], 0.0
            # (k = 5, or soft k = 4: the baseline hull of the Minkowski vertices takes minutes per grasp)
            linf_few = (few if k == 3 else few[:2]) if (k == 3 or (k == 4 and model == "point")) else []
            for s, _ in linf_few:
                blocks = ws.contact_primitives(s, 8)
                tb, vb = timed(lambda: ws.hull_epsilon(ws.minkowski_vertices(blocks)))
                to, vo = timed(lambda: ws.epsilon_linf(s, 8))
                ours.append(to), base.append(tb)
                diff = max(diff, abs(vo - vb))
            if ours:
                emit(("epsilon_linf", model, k, len(ours), ours, base, diff))
            # -- ellipsoid task measure against the facet formula
            ours, base, diff = [], [], 0.0
            for s, _ in few:
                tb, vb = timed(lambda: hull_taskscale(s, A))
                to, vo = timed(lambda: METRICS["task_l1"](QualityContext(s, 8, task_matrix=A)))
                ours.append(to), base.append(tb)
                diff = max(diff, abs(vo - vb))
            emit(("task_l1", model, k, len(ours), ours, base, diff))
            # -- exact-cone ε against a dense linearisation
            ours, base, diff = [], [], 0.0
            for s, fc in few[:3]:
                W = ws.primitive_wrenches(s, 32)
                tb, vb = timed(lambda: ws.hull_epsilon(W))
                to, br = timed(lambda: ws.epsilon_l1_exact_bracket(s, fc.internal_force))
                ours.append(to), base.append(tb)
                diff = max(diff, br.upper - vb)
            emit(("epsilon_l1_exact (vs E=32)", model, k, len(ours), ours, base, diff))
            # -- robust ε against a hull per perturbed grasp
            ours, base, diff = [], [], 0.0
            for s, _ in few[: max(5, args.slow_grasps // 4)]:
                def baseline():
                    vals = [ws.hull_epsilon(ws.primitive_wrenches(p, 8)) for p in perturbed_systems(s, robust_settings, Sphere(1.0))]
                    return float(np.mean(vals))

                tb, vb = timed(baseline)
                to, vo = timed(lambda: evaluate(["robust_epsilon_l1"], QualityContext(s, 8, robust=robust_settings, body=Sphere(1.0)))["robust_epsilon_l1"])
                ours.append(to), base.append(tb)
                diff = max(diff, abs(vo - vb))
            emit(("robust_epsilon_l1 (32 samples)", model, k, len(ours), ours, base, diff))
            # -- L∞ volume (coherent tiling) against qhull's volume of the Minkowski vertices
            ours, base, diff = [], [], 0.0
            vol_few = few[:2] if k == 3 else (few[:1] if (k == 4 and model == "point") else [])
            for s, _ in vol_few:
                blocks = ws.contact_primitives(s, 8)
                tb, vb = timed(lambda: ConvexHull(ws.minkowski_vertices(blocks), qhull_options="QJ").volume)
                to, vo = timed(lambda: ws.volume_linf(s, 8))
                ours.append(to), base.append(tb)
                diff = max(diff, abs(vo - vb) / vb)
            if ours:
                emit(("volume_linf (rel diff)", model, k, len(ours), ours, base, diff))
            if (k == 5 and model == "point") or (k == 4 and model == "soft"):  # no baseline in reasonable time: ours alone
                to, _ = timed(lambda: ws.volume_linf(few[0][0], 8))
                emit(("volume_linf", model, k, 1, [to], None, None))
            # -- the others: own time only
            for name in ("volume_l1", "min_singular", "ellipsoid_volume", "analytic_center_lb", "external_margin_l1", "contact_area"):
                ours = []
                subset = few[: max(2, args.slow_grasps // 10)] if name == "analytic_center_lb" else few
                for s, fc in subset:
                    ctx = QualityContext(s, 8, fc.force_closure, fc.internal_force)
                    to, _ = timed(lambda: METRICS[name](ctx))
                    ours.append(to)
                emit((name, model, k, len(ours), ours, None, None))


if __name__ == "__main__":
    main()
