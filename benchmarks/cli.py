"""The whole CLI against a plain loop over the same grasps (issue 16, item 6).

Run:  python benchmarks/cli.py [--specs 300] [--repeat 3]

Writes ``--specs`` explicit 4-point-contact grasp specs (a 6 cm cube, one
contact on each side face at a random height and offset, random friction),
then measures, in one run, as CPU time:

- the plain loop: per grasp, force closure (clarabel's margin program, and its separation
  program for a grasp that is not force closure), ε from
  scipy's ConvexHull of the primitive wrenches, and the min Σfn force SOCP
  (clarabel), in this process, on prebuilt wrench systems, no files;
- ``graspcli analyze`` of all the specs in one call (a fresh process: reading,
  validating, computing, writing every report and summary.csv), whole and per
  grasp after taking off the call's start-up (a call on one spec), and a
  second call in one process, whose first call paid the start-up (the same
  per-grasp cost without the noise of subtracting two start-ups);
- in this process, the pipeline's own stages over the same specs (load,
  compute, serialise, write), in the units the serial run hands the core
  (one ``run_many`` call each), so that the CLI's time can be read against
  the core's.

The ratios are loop / CLI (above 1: the CLI is faster than the loop). Medians
of ``--repeat``; run ``graspcli warmup`` first so that no run compiles.

With ``--against TREE`` (an earlier source tree of graspcli, its kernels
compiled: ``PYTHONPATH=TREE python -m graspcli warmup``) the CLI rows and the
stages are measured for both trees in the same run, alternating, each in its
own process started outside either tree (a process started inside a tree
would import that tree's package whatever PYTHONPATH says).
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from timing import child_cpu  # benchmarks/timing.py, beside this script

ROOT = Path(__file__).resolve().parent.parent

SPEC = """name: {name}
object: {{shape: {{box: [0.06, 0.06, 0.06]}}, mass: 0.3}}
defaults: {{model: point, mu: {mu:.4f}}}
contacts:
  - {{position: [0.03, {a[0]:.4f}, {a[1]:.4f}], normal: [-1, 0, 0]}}
  - {{position: [-0.03, {a[2]:.4f}, {a[3]:.4f}], normal: [1, 0, 0]}}
  - {{position: [{a[4]:.4f}, 0.03, {a[5]:.4f}], normal: [0, -1, 0]}}
  - {{position: [{a[6]:.4f}, -0.03, {a[7]:.4f}], normal: [0, 1, 0]}}
task: {{gravity: [0, 0, -9.81]}}
analysis: {{quality: [epsilon_l1], cone_edges: 8}}
forces: {{objective: min_normal_sum}}
"""


def write_specs(folder: Path, n: int, seed: int = 0) -> list[str]:
    """``n`` spec files in ``folder``; their paths."""
    rng = np.random.default_rng(seed)
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for i in range(n):
        p = folder / f"g{i:04d}.yaml"
        p.write_text(SPEC.format(name=f"g{i:04d}", mu=rng.uniform(0.3, 0.8), a=rng.uniform(-0.025, 0.025, 8)))
        paths.append(str(p))
    return paths


def cli_seconds(args: list[str], tree: Path = ROOT, cwd: Path | None = None) -> float:
    """CPU time [s] of one ``python -m graspcli ARGS`` of source tree ``tree`` (user + system of the child)."""
    seconds, r = child_cpu([sys.executable, "-m", "graspcli", *args], capture_output=True, text=True, cwd=cwd,
                           env={**os.environ, "PYTHONPATH": str(tree)})
    if r.returncode != 0:
        raise SystemExit(r.stderr)
    return seconds


def plain_loop(systems: list) -> float:
    """CPU seconds of the plain loop over ``systems`` (clarabel closure, ConvexHull ε, clarabel SOCP per grasp).

    Closure is the issue's baseline: clarabel's margin program and, for a grasp that is not force
    closure, its separation program (``closure_stack.clarabel_closure``, beside this script); the
    library's ``force_closure`` solves the margin program in the batched kernel instead.
    """
    from closure_stack import clarabel_closure  # benchmarks/closure_stack.py, beside this script
    from graspcli.forces import build_force_program, solve
    from graspcli.quality.wrench_space import hull_epsilon, primitive_wrenches

    t0 = time.process_time()
    for s in systems:
        clarabel_closure(s)
        hull_epsilon(primitive_wrenches(s, 8))
        solve(build_force_program(s, "min_normal_sum"), "clarabel")
    return time.process_time() - t0


def stages(paths: list[str], out: Path) -> dict[str, float]:
    """CPU seconds per pipeline stage over ``paths``, in this process, as the CLI's serial run does them.

    The specs go in units of the serial executor's size; each unit is loaded
    spec by spec, computed in one :func:`graspcli.systems.run_many` call (the
    stacks the batched kernels see), then serialised and written spec by spec.
    """
    from graspcli import pipeline, systems
    from graspcli.batch.executors import SerialExecutor

    options = pipeline.SpecOptions(command="analyze", out_dir=out)
    unit = SerialExecutor.units_per_task
    t = dict.fromkeys(("load", "compute", "serialise", "write"), 0.0)
    for lo in range(0, len(paths), unit):
        group = paths[lo:lo + unit]
        t0 = time.process_time()
        specs = [pipeline.load(p)[0] for p in group]
        t1 = time.process_time()
        results = systems.run_many(specs, command="analyze")
        t2 = time.process_time()
        done = [pipeline.serialise(r, s.name, out, options.formats, "ok") for r, s in zip(results, specs)]
        t3 = time.process_time()
        for p, s, (rows, texts) in zip(group, specs, done):
            pipeline.write(p, s, options, rows, texts, "ok", (), time.perf_counter())
        t4 = time.process_time()
        for k, a, b in (("load", t0, t1), ("compute", t1, t2), ("serialise", t2, t3), ("write", t3, t4)):
            t[k] += b - a
    return t


_STAGES = """
import json, sys
from pathlib import Path
sys.path.insert(0, {bench!r})
import cli
paths = json.loads(sys.argv[1])
cli.stages(paths[:8], Path(sys.argv[2]) / "warm")
print(json.dumps(cli.stages(paths, Path(sys.argv[2]) / "out")))
"""


def stages_of(tree: Path, paths: list[str], out: Path) -> dict[str, float]:
    """:func:`stages` of source tree ``tree``, in a process of its own started in ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    r = subprocess.run([sys.executable, "-c", _STAGES.format(bench=str(Path(__file__).resolve().parent)),
                        json.dumps(paths), str(out)], capture_output=True, text=True, cwd=out,
                       env={**os.environ, "PYTHONPATH": str(tree)})
    if r.returncode != 0:
        raise SystemExit(r.stderr)
    return json.loads(r.stdout.strip().splitlines()[-1])


_WARM = """
import json, sys, time
from graspcli.cli.app import app
paths, out = json.loads(sys.argv[1]), sys.argv[2]
def call(folder):
    try:
        app(["analyze", "-q", *paths, "-o", folder], standalone_mode=False)
    except SystemExit:
        pass
call(out + "/first")
t = time.process_time()
call(out + "/second")
print(time.process_time() - t)
"""


def warm_call_of(tree: Path, paths: list[str], out: Path) -> float:
    """CPU seconds of a second ``graspcli analyze`` of ``paths`` in one process of source tree ``tree``.

    The first call pays the start-up (imports, the kernels' cache loads); the
    second is the per-grasp cost alone, without the noise of subtracting two
    processes' start-ups.
    """
    out.mkdir(parents=True, exist_ok=True)
    r = subprocess.run([sys.executable, "-c", _WARM, json.dumps(paths), str(out)], capture_output=True, text=True,
                       cwd=out, env={**os.environ, "PYTHONPATH": str(tree)})
    if r.returncode != 0:
        raise SystemExit(r.stderr)
    return float(r.stdout.strip().splitlines()[-1])


def _unit() -> int:
    from graspcli.batch.executors import SerialExecutor

    return SerialExecutor.units_per_task


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--specs", type=int, default=300)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--against", type=Path, default=None, metavar="TREE",
                    help="an earlier source tree, measured in the same run")
    a = ap.parse_args()
    if a.against is not None:
        compare(a.specs, a.repeat, a.against.resolve())
        return
    from graspcli import pipeline
    from graspcli.systems.contacts import wrench_system

    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        paths = write_specs(tmp / "specs", a.specs)
        specs = [pipeline.load(p)[0] for p in paths]
        systems_ = [wrench_system(s, s.contacts) for s in specs]
        plain_loop(systems_[:3])  # imports and first solves outside the timing
        cli_seconds(["analyze", "-q", paths[0], "-o", str(tmp / "warm")])
        loop, whole, one, warm, stage = [], [], [], [], []
        for r in range(a.repeat):
            loop.append(plain_loop(systems_))
            whole.append(cli_seconds(["analyze", "-q", *paths, "-o", str(tmp / f"all{r}")]))
            one.append(cli_seconds(["analyze", "-q", paths[0], "-o", str(tmp / f"one{r}")]))
            warm.append(warm_call_of(ROOT, paths, tmp / f"warm{r}"))
            stage.append(stages(paths, tmp / f"stages{r}"))
    n = a.specs
    t_loop, t_whole, t_one = statistics.median(loop), statistics.median(whole), statistics.median(one)
    t_steady = (t_whole - t_one) / max(1, n - 1)
    print(f"{n} explicit 4-point-contact specs (CPU time, median of {a.repeat})")
    print(f"  {'':58s} {'total [s]':>9s} {'ms/grasp':>9s} {'loop/this':>10s}")
    print(f"  {'plain loop (clarabel closure + ConvexHull ε + clarabel SOCP)':58s} {t_loop:9.3f} "
          f"{t_loop / n * 1e3:9.3f} {1.0:10.2f}")
    print(f"  {'graspcli analyze, one call, whole (start-up included)':58s} {t_whole:9.3f} "
          f"{t_whole / n * 1e3:9.3f} {t_loop / t_whole:10.2f}")
    print(f"  {'graspcli analyze, per grasp after start-up (one-spec call off)':58s} {t_whole - t_one:9.3f} "
          f"{t_steady * 1e3:9.3f} {t_loop / n / t_steady:10.2f}")
    print(f"  {'  start-up (one-spec call)':58s} {t_one:9.3f}")
    t_warm = statistics.median(warm)
    print(f"  {'graspcli analyze, a second call in one process':58s} {t_warm:9.3f} "
          f"{t_warm / n * 1e3:9.3f} {t_loop / t_warm:10.2f}")
    print(f"  in-process pipeline stages, units of {_unit()} specs as the serial run (total [s], ms/grasp):")
    for k in stage[0]:
        v = statistics.median(s[k] for s in stage)
        print(f"    {k:56s} {v:9.3f} {v / n * 1e3:9.3f}")
    print("  goal: loop/this ≥ 5 (whole call)")


def compare(n: int, repeat: int, against: Path) -> None:
    """The CLI rows and the stages of this tree and of ``against``, alternating, in one run."""
    from graspcli import pipeline
    from graspcli.systems.contacts import wrench_system

    trees = {"before": against, "now": ROOT}
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        paths = write_specs(tmp / "specs", n)
        specs = [pipeline.load(p)[0] for p in paths]
        systems_ = [wrench_system(s, s.contacts) for s in specs]
        plain_loop(systems_[:3])
        for name, tree in trees.items():
            cli_seconds(["analyze", "-q", paths[0], "-o", str(tmp / f"warm-{name}")], tree, cwd=tmp)
        loop, rows = [], {name: [] for name in trees}
        for r in range(repeat):
            loop.append(plain_loop(systems_))
            for name, tree in trees.items():
                whole = cli_seconds(["analyze", "-q", *paths, "-o", str(tmp / f"{name}{r}")], tree, cwd=tmp)
                one = cli_seconds(["analyze", "-q", paths[0], "-o", str(tmp / f"{name}-one{r}")], tree, cwd=tmp)
                rows[name].append({"whole": whole, "one": one, "warm": warm_call_of(tree, paths, tmp / f"{name}-warm{r}"),
                                   **stages_of(tree, paths, tmp / f"{name}-stages{r}")})
    t_loop = statistics.median(loop) / n
    print(f"{n} explicit 4-point-contact specs (CPU time, median of {repeat}); plain loop {t_loop * 1e3:.3f} ms/grasp")
    keys = ("load", "compute", "serialise", "write")
    print(f"  {'tree':7s} {'ms/grasp after start-up':>24s} {'loop/this':>10s} {'2nd call':>9s} {'loop/this':>10s} "
          f"{'whole [s]':>10s} {'start-up [s]':>13s}  " + "  ".join(f"{k:>9s}" for k in keys) + "  (stages, ms/grasp)")
    for name in trees:
        med = {k: statistics.median(x[k] for x in rows[name]) for k in rows[name][0]}
        steady = (med["whole"] - med["one"]) / max(1, n - 1)
        warm = med["warm"] / n
        print(f"  {name:7s} {steady * 1e3:24.3f} {t_loop / steady:10.2f} {warm * 1e3:9.3f} {t_loop / warm:10.2f} "
              f"{med['whole']:10.3f} {med['one']:13.3f}  " + "  ".join(f"{med[k] / n * 1e3:9.3f}" for k in keys))
    print("  after start-up: (whole call − one-spec call) / (N − 1); 2nd call: a second call in one process, ms/grasp")
    print(f"  before: {against}")


if __name__ == "__main__":
    main()
