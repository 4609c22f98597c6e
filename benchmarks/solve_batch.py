"""The public ``forces.solve_batch`` end to end against clarabel direct, per problem, with the optimum check.

Run:  python benchmarks/solve_batch.py [--count 2000] [--check 300]

For 4 point and 4 soft contacts on random force-closure grasps of a 5 cm
sphere (seeded) and min Σfn, it prints CPU time per problem [µs] (best of 3
runs over the batch; clarabel: each problem's best of 3 solves on prebuilt
matrices, default tolerances, one thread, median over ``--check`` problems)
of

* clarabel direct (the baseline);
* ``solve_batch`` from ForcePrograms to checked ForceSolutions, and its parts:
  the shape grouping (:func:`graspcli.forces.lmi.reduction.shape_groups`),
  stacking (:func:`graspcli.forces.lmi.reduction.stack_models`), the reduction
  (compiled QR elimination + batched assembly), and the rest of
  :func:`graspcli.forces.stacked.solve_reduced` (kernel, certificates,
  solutions, fallbacks);
* the kernel alone, and e2e minus the kernel (``around``: what the driver adds; a
  stack of ``--count 32`` is the command line's size);

with the ratios to clarabel measured in the same run, the problems handed to
clarabel (uncertified or unfinished) and the largest relative difference of
``solve_batch``'s optimum from clarabel's over ``--check`` problems.
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from gfo import clarabel_data  # noqa: E402
from gfo_problems import random_closure_grasp  # noqa: E402

from graspcli.forces import build_force_program, solve_batch  # noqa: E402
from graspcli.forces.lmi import reduction as B  # noqa: E402
from graspcli.forces.solvers import batched  # noqa: E402
from graspcli.forces.stacked import solve_reduced  # noqa: E402


def cpu_best(f, repeat: int = 3) -> float:
    """Best CPU time [s] of ``repeat`` calls (the machine's load only ever adds time)."""
    best = np.inf
    for _ in range(repeat):
        t = time.process_time()
        f()
        best = min(best, time.process_time() - t)
    return best


def clarabel_direct(programs) -> tuple[float, list[float]]:
    """(median µs per solve, optimal values) of clarabel on prebuilt matrices."""
    import clarabel

    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.max_threads = 1
    data = [clarabel_data(p) for p in programs]
    times, values = [], []
    for P, q, A, b, cones in data:
        best = np.inf
        for _ in range(3):
            t = time.process_time()
            sol = clarabel.DefaultSolver(P, q, A, b, cones, settings).solve()
            best = min(best, time.process_time() - t)
        times.append(best)
        values.append(sol.obj_val)
    return 1e6 * statistics.median(times), values


def row(model: str, count: int, check: int, rng: np.random.Generator) -> dict:
    programs = [build_force_program(random_closure_grasp(rng, 4, model), "min_normal_sum") for _ in range(count)]
    solve_batch(programs[:40])  # load the kernels
    out = {"model": model}
    out["clarabel"], ref = clarabel_direct(programs[:check])
    arrays, shape = B.stack_models(programs)
    (R,) = B.reduce_stacked(programs, arrays, shape)

    def kernel():
        Y = np.zeros((R.size, R.n))
        st, its, info = np.zeros(R.size, np.int64), np.zeros(R.size, np.int64), np.zeros((R.size, 3))
        batched.run(R, Y, R.consistent, st, its, info, np.zeros((R.size, batched.dual_size(R))))

    per = 1e6 / count
    out["groups"] = per * cpu_best(lambda: B.shape_groups(programs))
    out["stack"] = per * cpu_best(lambda: B.stack_models(programs))
    out["reduce"] = per * cpu_best(lambda: B.reduce_stacked(programs, arrays, shape))
    out["solve"] = per * cpu_best(lambda: solve_reduced(R, "batched"))
    out["kernel"] = per * cpu_best(kernel)
    out["e2e"] = per * cpu_best(lambda: solve_batch(programs))
    sols = solve_batch(programs)
    out["handed"] = sum("fallback" in s.extra for s in sols)
    out["err"] = max(abs(s.value - r) / abs(r) for s, r in zip(sols[:check], ref))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--count", type=int, default=2000)
    ap.add_argument("--check", type=int, default=300)
    args = ap.parse_args()
    rng = np.random.default_rng(2026)
    rows = [row(m, args.count, args.check, rng) for m in ("point", "soft")]
    print(f"min Σfn, 4 contacts, {args.count} problems; CPU µs per problem (best of 3 runs); clarabel direct: median over {args.check}")
    hdr = (f"{'model':>6} {'clarabel':>9} | {'groups':>6} {'stack':>6} {'reduce':>6} {'solve':>6} | {'e2e':>7} {'e2e×':>5} | "
           f"{'kernel':>7} {'kern×':>5} | {'around':>6} | {'handed':>7} {'max rel err':>11}")
    print(hdr)
    print("-" * len(hdr))
    for r in rows:
        print(f"{r['model']:>6} {r['clarabel']:>9.1f} | {r['groups']:>6.1f} {r['stack']:>6.1f} {r['reduce']:>6.1f} {r['solve']:>6.1f} | "
              f"{r['e2e']:>7.1f} {r['clarabel'] / r['e2e']:>5.1f} | {r['kernel']:>7.1f} {r['clarabel'] / r['kernel']:>5.1f} | "
              f"{r['e2e'] - r['kernel']:>6.1f} | {r['handed']:>7d} {r['err']:>11.1e}")
    print("e2e× and kern× = clarabel direct / solve_batch and / kernel alone (goals: e2e ≥ 8×; kernel ≥ 20× point, ≥ 12× soft);")
    print("around = e2e − kernel: the Python and numpy around the kernel (grouping, stacking, reduction, certificates, solutions);")
    print("handed = problems the kernel did not certify or finish, solved by clarabel (and saying so).")


if __name__ == "__main__":
    main()
