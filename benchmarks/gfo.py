"""Grasp-force optimisation speed: cvxpy + clarabel, clarabel direct, the seeds' methods, the batched solver.

Run:  python benchmarks/gfo.py [--batch 10000] [--single 200]

For k = 3, 4, 5 point and soft contacts on random force-closure grasps of a
5 cm sphere (seeded), it prints the median time per solve [µs] of

* cvxpy + clarabel, constructing and solving min Σ fn (if cvxpy is installed:
  ``pip install -e ".[bench]"``);
* clarabel direct: clarabel's own solver called on prebuilt matrices of the
  same SOCP (default tolerances, one thread), and on the exponential-cone
  analytic centre;
* each seed method (newton, interior_point, dikin, gradient_flow) on the
  analytic centre, per solve of a stacked batch of ``--single`` problems
  (phase I + kernel; the kernels are compiled and cached beforehand), the
  phase I part of it, and newton with its Newton kernel one problem per call
  (the per-problem kernel that the SIMD lanes replaced) in the same run;
* the batched solver over ``--batch`` problems for min_normal_sum, min_norm
  and analytic_center (compiled QR elimination of the equality + batched
  assembly + start points + kernel), and end to end from ForcePrograms to
  checked ForceSolutions;

with the ratios to clarabel direct, and the largest relative difference of
the batched optimum from clarabel's on ``--single`` problems.
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from gfo_problems import random_closure_grasp  # noqa: E402

from graspcli.forces import build_force_program, solve  # noqa: E402
from graspcli.forces.lmi import newton as lmi_newton  # noqa: E402
from graspcli.forces.lmi.reduction import reduce_batch, start_points  # noqa: E402
from graspcli.forces.solvers import newton as newton_solver  # noqa: E402
from graspcli.forces.methods import METHODS  # noqa: E402
from graspcli.forces.stacked import solve_batch  # noqa: E402

SEEDS_MS = 2.0  # the seeds' SUN Ultra 60 time per solve [ms] (MLS §5.6 table)


def clarabel_data(program):
    """Prebuilt clarabel inputs (P, q, A, b, cones) of a program."""
    import clarabel
    import scipy.sparse as sp

    from graspcli.forces.solvers.exact_cone import build_conic, build_logdet_conic

    cp = build_logdet_conic(program) if program.objective == "analytic_center" else build_conic(program)
    kinds = {"zero": clarabel.ZeroConeT, "nonneg": clarabel.NonnegativeConeT, "soc": clarabel.SecondOrderConeT}
    cones = [clarabel.ExponentialConeT() if k == "exp" else kinds[k](d) for k, d in cp.cones]
    return sp.triu(sp.csc_matrix(cp.P), format="csc"), cp.q, sp.csc_matrix(cp.A), cp.b, cones


def time_clarabel(programs):
    import clarabel

    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.max_threads = 1
    data = [clarabel_data(p) for p in programs]
    times, values = [np.inf] * len(data), []
    for rep in range(3):  # each problem's best of 3 solves, then the median over problems
        for i, (P, q, A, b, cones) in enumerate(data):
            t = time.perf_counter()
            sol = clarabel.DefaultSolver(P, q, A, b, cones, settings).solve()
            times[i] = min(times[i], time.perf_counter() - t)
            if rep == 0:
                values.append(sol.obj_val)
    return 1e6 * statistics.median(times), values


def time_cvxpy(systems):
    try:
        import cvxpy as cp
    except ImportError:
        return None
    times = []
    for sysm in systems:
        t = time.perf_counter()
        x = cp.Variable(sysm.m)
        cons = [sysm.grasp_map @ x == -sysm.external_wrench]
        for c, o in zip(sysm.contacts, sysm.offsets):
            xi = x[o : o + c.dim]
            if c.model.value == "point":
                cons.append(cp.SOC(c.mu * xi[2], xi[:2]))
            else:
                cons.append(cp.SOC(xi[2], cp.hstack([xi[0] / c.mu, xi[1] / c.mu, xi[3] / c.mu_torsion])))
        cp.Problem(cp.Minimize(cp.sum(x[sysm.normal_indices])), cons).solve(solver=cp.CLARABEL)
        times.append(time.perf_counter() - t)
    return 1e6 * statistics.median(times)


@contextmanager
def per_problem_kernel():
    """HHM02's Newton one problem per call: the kernel the SIMD lanes replaced."""
    lanes = newton_solver.newton_all_lanes

    def per_problem(Y, DS, C, kappa, beta, gamma, atol, rtol, maxit, todo, status, iters, info):
        lmi_newton.newton_all(Y, DS, C, kappa, beta, gamma, atol, rtol, maxit, 0, todo, status, iters, info)

    newton_solver.newton_all_lanes = per_problem
    try:
        yield
    finally:
        newton_solver.newton_all_lanes = lanes


def time_kernel(programs, method, repeat=3):
    """(µs per solve, µs of it in phase I, median iterations) of start points + the method's kernel over one
    stacked batch.

    The reduction (batched SVD of G and the stacking of the programs) is excluded here.
    Best of ``repeat`` runs: the machine's noise only ever adds time.
    """

    (R,) = reduce_batch(programs)
    best, phase = np.inf, np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        Y, status, _ = start_points(R, method)
        t1 = time.perf_counter()
        ok = status == 0
        st = np.zeros(R.size, dtype=np.int64)
        its = np.zeros(R.size, dtype=np.int64)
        info = np.zeros((R.size, 3))
        METHODS[method].load_kernel().run(R, Y, ok, st, its, info)
        if time.perf_counter() - t < best:
            best, phase = time.perf_counter() - t, t1 - t
    failed = int(np.sum(st[ok] != 0))
    if failed:
        print(f"{method}: {failed} of {R.size} problems did not converge", file=sys.stderr)
    return 1e6 * best / R.size, 1e6 * phase / R.size, float(np.median(its))


def time_batched(programs, repeat=3):
    """(µs per solve of the numerical pipeline, µs per solve end to end, failures).

    The numerical pipeline is everything after the programs' arrays are stacked
    (:func:`graspcli.forces.lmi.reduction.stack_models`): the compiled QR elimination of
    G x = −w_ext, the batched assembly of the reduced blocks, the start points
    and the kernel. End to end is ``solve_batch`` from
    ForcePrograms to checked ForceSolutions (Python per program on both sides).
    """
    from graspcli.forces.lmi import reduction as B
    from graspcli.forces.solvers import batched as batched_

    arrays, model = B.stack_models(programs)
    n = len(programs)
    best = np.inf
    for _ in range(repeat):  # best of repeat: the machine's noise only ever adds time
        t0 = time.perf_counter()
        (R,) = B.reduce_stacked(programs, arrays, model)
        Y, status, _ = B.start_points(R, "batched")
        st = np.zeros(n, dtype=np.int64)
        its = np.zeros(n, dtype=np.int64)
        info = np.zeros((n, 3))
        batched_.run(R, Y, status == 0, st, its, info)
        best = min(best, time.perf_counter() - t0)
    t1 = time.perf_counter()
    sols = solve_batch(programs)
    t2 = time.perf_counter()
    return 1e6 * best / n, 1e6 * (t2 - t1) / n, sum(not s.ok for s in sols)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--batch", type=int, default=10000)
    ap.add_argument("--single", type=int, default=200)
    args = ap.parse_args()
    rng = np.random.default_rng(2024)
    # load (or compile) every kernel once before timing
    warm = [random_closure_grasp(rng, 4, m) for m in ("point", "soft")]
    for sysm in warm:
        for m in ("newton", "interior_point", "dikin", "gradient_flow", "batched"):
            solve(build_force_program(sysm, "analytic_center"), m)
        for obj in ("min_normal_sum", "min_norm"):
            solve(build_force_program(sysm, obj), "batched")
    rows = []
    for model in ("point", "soft"):
        for k in (3, 4, 5):
            systems = [random_closure_grasp(rng, k, model) for _ in range(args.batch)]
            few = systems[: args.single]
            row = {"k": k, "model": model}
            row["cvxpy"] = time_cvxpy(few[:50])
            sums = [build_force_program(s, "min_normal_sum") for s in few]
            row["clarabel"], ref = time_clarabel(sums)
            acs = [build_force_program(s, "analytic_center") for s in few]
            row["clarabel_ac"], ref_ac = time_clarabel(acs)
            for m in ("newton", "interior_point", "dikin", "gradient_flow"):
                row[m], row[m + "_ph"], row[m + "_its"] = time_kernel(acs, m)
            with per_problem_kernel():
                row["newton_ref"], _, _ = time_kernel(acs, "newton")
            for obj in ("min_normal_sum", "min_norm", "analytic_center"):
                progs = [build_force_program(s, obj) for s in systems]
                row["b_" + obj], row["e_" + obj], row["f_" + obj] = time_batched(progs)
            got = solve_batch(sums)
            row["err_sum"] = max((abs(s.value - r) / abs(r) for s, r in zip(got, ref) if s.ok), default=0.0)
            got = solve_batch(acs)
            ref_ac = [solve(p, "clarabel").value for p in acs]
            row["err_ac"] = max((abs(s.value - r) / max(1.0, abs(r)) for s, r in zip(got, ref_ac) if s.ok and r is not None), default=0.0)
            rows.append(row)
            print(f"done k={k} {model}", file=sys.stderr, flush=True)
    print_table(rows, args)


def fmt(v, w=8, d=1):
    return f"{'-':>{w}}" if v is None else f"{v:>{w}.{d}f}"


def print_table(rows, args) -> None:
    print(f"Time per solve [µs]: cvxpy and clarabel the median over problems of each one's best of 3 solves; the seed methods (over {args.single}")
    print(f"problems, analytic centre) and the batched solver (over {args.batch}) the best of 3 runs over the batch.")
    print("ratio = clarabel direct (min Σfn) / batched (min Σfn); seeds× = 2000 µs / each of the three methods")
    print("timed in the seeds' table (newton HHM02, int.pt HTL00, dikin BFM98); g.fl× = 2000 µs / gradient_flow")
    print("(DEXMART's first-order flow, not in that table); ph.I = HTL00's phase I (in every seed method's time);")
    print("1×1 nt = newton with HHM02's Newton one problem per call (the kernel its SIMD lanes replaced), this run;")
    print("fails = batched problems reported failed (Σfn / ‖x‖² / AC) out of the batch; err = max relative")
    print("difference from clarabel's objective over the single-solve sample.")
    hdr = (f"{'k':>2} {'model':>6} {'cvxpy':>8} {'clarabel':>8} {'cl. AC':>8} | {'newton':>7} {'int.pt':>7} {'dikin':>7} {'g.flow':>7}"
           f" {'ph.I':>5} | {'1×1 nt':>7} | {'b.Σfn':>6} {'b.‖x‖²':>6} {'b.AC':>6} | {'e2e Σfn':>7} | {'ratio':>5}"
           f" {'seeds× nt/ip/dk':>15} {'g.fl×':>5} | {'err Σfn':>8} {'err AC':>8} | fails")
    print(hdr)
    print("-" * len(hdr))
    for r in rows:
        seeds = "/".join(f"{SEEDS_MS * 1000 / r[m]:.0f}" for m in ("newton", "interior_point", "dikin"))
        print(f"{r['k']:>2} {r['model']:>6} {fmt(r['cvxpy'])} {fmt(r['clarabel'])} {fmt(r['clarabel_ac'])} |"
              f" {fmt(r['newton'], 7)} {fmt(r['interior_point'], 7)} {fmt(r['dikin'], 7)} {fmt(r['gradient_flow'], 7)}"
              f" {fmt(r['newton_ph'], 5)} | {fmt(r['newton_ref'], 7)} |"
              f" {fmt(r['b_min_normal_sum'], 6, 2)} {fmt(r['b_min_norm'], 6, 2)} {fmt(r['b_analytic_center'], 6, 2)} |"
              f" {fmt(r['e_min_normal_sum'], 7)} | {r['clarabel'] / r['b_min_normal_sum']:>5.1f} {seeds:>15} {SEEDS_MS * 1000 / r['gradient_flow']:>5.1f} |"
              f" {r['err_sum']:>8.1e} {r['err_ac']:>8.1e} | {r['f_min_normal_sum']}/{r['f_min_norm']}/{r['f_analytic_center']}")
    print("median iterations (analytic centre): " + ", ".join(
        f"k={r['k']} {r['model']}: newton {r['newton_its']:.0f}, int.pt {r['interior_point_its']:.0f}, dikin {r['dikin_its']:.0f}, "
        f"g.flow {r['gradient_flow_its']:.0f}" for r in rows))


if __name__ == "__main__":
    main()
