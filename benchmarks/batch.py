"""Batch throughput, scaling and per-spec overhead.

Run:  python benchmarks/batch.py [--specs 200] [--separate 30] [--memory-specs 10000]

Prints, in one run (ratios against baselines measured in the same run):
- wall time of a batch of ``--specs`` specs at --jobs 1, --jobs 2 and on a
  2-worker Dask LocalCluster (127.0.0.1), and the steady-state throughput
  (grasps per second) from the difference of an N- and a 4N-spec run, so that
  start-up (imports, pool or cluster start) cancels out; the ratios;
- the per-spec cost of one ``graspcli analyze`` call over 1,000 tiny specs
  against separate ``graspcli analyze`` calls (measured on ``--separate``
  calls and scaled), and the ratio;
- the peak resident memory of one call over ``--memory-specs`` specs.
"""
from __future__ import annotations

import argparse
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SPEC = """name: {name}
object: {{shape: {{box: [0.1, 0.1, 0.1]}}, mass: {mass}}}
defaults: {{model: soft, mu: {mu}, mu_torsion: 0.01}}
contacts:
  - {{position: [0.05, 0.01, 0.0], normal: [-1, 0, 0]}}
  - {{position: [-0.05, -0.01, 0.0], normal: [1, 0, 0]}}
  - {{position: [0.0, 0.05, 0.02], normal: [0, -1, 0]}}
analysis: {{quality: [epsilon_l1, volume_l1, min_singular, isotropy, psi]}}
forces: {{objective: min_norm}}
"""
TINY = """name: {name}
object: {{shape: {{sphere: 0.05}}}}
contacts:
  - {{position: [0, 0, -0.05], normal: [0, 0, 1], model: frictionless}}
analysis: {{quality: [psi]}}
"""


def write(folder: Path, n: int, template: str) -> list[str]:
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for i in range(n):
        p = folder / f"s{i:05d}.yaml"
        p.write_text(template.format(name=f"s{i:05d}", mass=0.1 + 1e-4 * i, mu=0.4 + 1e-5 * i))
        out.append(str(p))
    return out


def timed(args: list[str], repeat: int = 1) -> float:
    """Best wall time of ``repeat`` runs of ``graspcli ARGS`` [s] (the least disturbed)."""
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        r = subprocess.run([sys.executable, "-m", "graspcli", *args], capture_output=True, text=True)
        if r.returncode != 0:
            raise SystemExit(r.stderr)
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--specs", type=int, default=200)
    ap.add_argument("--separate", type=int, default=30)
    ap.add_argument("--memory-specs", type=int, default=10000)
    ap.add_argument("--repeat", type=int, default=3, help="best of this many runs per timing")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        specs = write(d / "specs", 4 * a.specs, SPEC)
        half = specs[: a.specs]
        runs = {
            "--jobs 1": ["--jobs", "1"],
            "--jobs 2": ["--jobs", "2"],
            "--engine dask, 2 workers": ["--engine", "dask", "--jobs", "2"],
        }
        res = {}
        for label, extra in runs.items():
            t_n = timed(["analyze", *half, "-o", str(d / "a"), "-q", *extra], a.repeat)
            t_2n = timed(["analyze", *specs, "-o", str(d / "b"), "-q", *extra], a.repeat)
            rate = 3 * a.specs / max(t_2n - t_n, 1e-9)  # marginal: start-up cancels out
            res[label] = (t_n, rate, t_n - a.specs / rate)
        base = res["--jobs 1"][1]
        print(f"{a.specs}-spec batch (one grasp each): wall time, and steady-state throughput from the")
        print(f"difference of a {a.specs}- and a {4 * a.specs}-spec run (start-up cancels out)")
        print(f"  {'':28s} {'wall [s]':>9s} {'grasps/s':>9s} {'start-up [s]':>12s} {'throughput ratio':>17s}")
        for label, (t_n, rate, start) in res.items():
            print(f"  {label:28s} {t_n:9.2f} {rate:9.1f} {start:12.2f} {rate / base:12.2f} (vs --jobs 1)")
        print(f"  dask vs process pool: {res['--engine dask, 2 workers'][1] / res['--jobs 2'][1]:.2f} of its throughput")

        tiny = write(d / "tiny", 1000, TINY)
        one = timed(["analyze", *tiny, "-o", str(d / "one"), "-q"])
        sep = sum(timed(["analyze", p, "-o", str(d / "sep"), "-q"]) for p in tiny[: a.separate]) / a.separate
        print("\nper-spec overhead, 1000 tiny specs")
        print(f"  one call                      {one:8.2f} s   {one / 1000 * 1e3:7.2f} ms/spec")
        print(f"  separate calls (x{a.separate}, scaled) {sep * 1000:8.2f} s   {sep * 1e3:7.2f} ms/spec")
        print(f"  ratio                         {sep * 1000 / one:8.1f}x")

        if a.memory_specs:
            many = write(d / "many", a.memory_specs, TINY)
            before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
            tm = timed(["analyze", *many, "-o", str(d / "many-out"), "-q"]) if len(many) < 20000 else float("nan")
            peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
            print(f"\n{a.memory_specs} specs in one call: {tm:.1f} s, peak RSS of the largest child {max(peak, before) / 1024:.0f} MiB")


if __name__ == "__main__":
    main()
